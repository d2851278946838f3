//! The cost-growth charts, drawn with plotters twice: SVG (text left to the viewer's
//! sans-serif) and PNG (plotters' bitmap backend, text by ab_glyph from the DejaVu Sans
//! that the dejavu crate embeds, so no system font is needed; encoded by our own PNG
//! writer).

use super::{LodRecord, Record};
use crate::error::{Error, Result};
use plotters::coord::ranged1d::SegmentValue;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// What a growth chart's x axis counts.
#[derive(Clone, Copy, Debug)]
pub enum Axis {
    /// Triangles drawn (the level-of-detail sweep).
    Triangles,
    /// Pixels in the image, width x height (the image-size sweep).
    Pixels,
    /// The curvature kernel size R (the kernel sweep).
    Kernel,
}

impl Axis {
    fn of(self, r: &Record) -> f64 {
        match self {
            Axis::Triangles => r.triangles as f64,
            Axis::Pixels => r.width as f64 * r.height as f64,
            Axis::Kernel => r.kernel.unwrap_or(0) as f64,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Axis::Triangles => "triangles (levels of detail, meshoptimizer)",
            Axis::Pixels => "pixels (320x240 to 1920x1080)",
            Axis::Kernel => "curvature kernel size R",
        }
    }
}

/// Each series' colour: the frame in black, the passes in a fixed order.
pub(crate) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans is a valid font; should the crate ever ship something else, text would
        // be missing from the PNGs but the charts still drawn.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

pub(crate) fn chart_error(what: &Path, e: impl std::fmt::Debug) -> Error {
    Error::Output(format!("{}: drawing the chart failed: {e:?}", what.display()))
}

/// Draws `$draw(root)` into `$stem`.svg and `$stem`.png and returns both paths: the drawing
/// is generic over the backend, which a closure cannot be, hence a macro. Used by every
/// chart of the benches and of the accuracy harness.
macro_rules! svg_and_png {
    ($stem:expr, $size:expr, |$root:ident| $draw:expr) => {{
        $crate::bench::charts::register_font();
        let (stem, size): (&std::path::Path, (u32, u32)) = ($stem, $size);
        let svg_path = stem.with_extension("svg");
        let png_path = stem.with_extension("png");
        let mut svg = String::new();
        {
            let $root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            $draw.map_err(|e| $crate::bench::charts::chart_error(&svg_path, e))?;
            $root.present().map_err(|e| $crate::bench::charts::chart_error(&svg_path, e))?;
        }
        $crate::bench::write_text(&svg_path, &svg)?;
        let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let $root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
            $draw.map_err(|e| $crate::bench::charts::chart_error(&png_path, e))?;
            $root.present().map_err(|e| $crate::bench::charts::chart_error(&png_path, e))?;
        }
        $crate::bench::charts::write_rgb_png(&png_path, size, &rgb)?;
        vec![png_path, svg_path]
    }};
}
pub(crate) use svg_and_png;

/// The medians of the frame and each pass against `axis`, one line each.
pub fn growth_chart(stem: &Path, records: &[Record], axis: Axis) -> Result<Vec<PathBuf>> {
    Ok(svg_and_png!(stem, (960, 600), |root| draw_growth(&root, records, axis)))
}

/// A horizontal stacked bar per Table 1 cell: its passes' median GPU ms end to end.
pub fn stacked_passes(stem: &Path, records: &[Record]) -> Result<Vec<PathBuf>> {
    Ok(svg_and_png!(stem, (1100, 160 + 22 * records.len() as u32), |root| draw_stacked(&root, records)))
}

/// The series' legend every chart draws: at `position`, on a light box with a black
/// border, in `size`-pixel text.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    size: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", size))
        .draw()
        .map_err(|e| format!("{e:?}"))
}

pub(crate) fn write_rgb_png(path: &Path, (w, h): (u32, u32), rgb: &[u8]) -> Result<()> {
    let rgba: Vec<u8> = rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
    crate::output::write_png(path, w, h, &rgba)
}

fn pass_names(records: &[Record]) -> Vec<String> {
    super::pass_order(records).into_iter().map(String::from).collect()
}

type DrawResult = std::result::Result<(), String>;

/// A line of a growth chart: its name, colour and (x, median ms) points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

fn draw_growth<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, records: &[Record], axis: Axis) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let mut points: Vec<&Record> = records.iter().collect();
    points.sort_by(|a, b| axis.of(a).total_cmp(&axis.of(b)));
    let (x_lo, x_hi) = (axis.of(points[0]), axis.of(points[points.len() - 1]));
    let pad = ((x_hi - x_lo) * 0.04).max(0.5);
    let y_hi = points.iter().map(|r| r.frame_ms.p95.max(r.frame_ms.median)).fold(0.0f64, f64::max) * 1.08;
    let first = points[0];
    let title = format!(
        "GPU ms vs {}: {} {}, {}",
        match axis {
            Axis::Triangles => "triangle count",
            Axis::Pixels => "pixel count",
            Axis::Kernel => "kernel size",
        },
        first.model,
        first.technique.to_uppercase(),
        match axis {
            Axis::Pixels => first.kernel.map(|k| format!("k={k}")).unwrap_or_default(),
            Axis::Kernel => format!("{}x{}", first.width, first.height),
            Axis::Triangles => format!("{}x{}, k={}", first.width, first.height, first.kernel.unwrap_or(0)),
        }
    );
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x_lo - pad)..(x_hi + pad), 0.0..y_hi.max(1e-3))
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_labels(if matches!(axis, Axis::Kernel) { (x_hi - x_lo) as usize + 3 } else { 10 })
        .x_desc(axis.label())
        .y_desc("GPU ms (median; frame: p5 to p95, thick: the median's 95 % CI)")
        .x_label_formatter(&|v| match axis {
            // Only odd sizes exist; the ticks between them stay unlabelled.
            Axis::Kernel if (v - v.round()).abs() < 1e-6 && v.round() as i64 % 2 == 1 => format!("{v:.0}"),
            Axis::Kernel => String::new(),
            _ if *v >= 1e6 => format!("{:.2}M", v / 1e6),
            _ => format!("{:.0}k", v / 1e3),
        })
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    let mut series: Vec<Series> =
        vec![("frame".to_string(), BLACK, points.iter().map(|r| (axis.of(r), r.frame_ms.median)).collect())];
    for (i, name) in pass_names(records).iter().enumerate() {
        let line: Vec<(f64, f64)> =
            points.iter().filter_map(|r| r.pass(name).map(|p| (axis.of(r), p.ms.median))).collect();
        series.push((name.clone(), COLORS[i % COLORS.len()], line));
    }
    for (name, color, line) in series {
        let width = if name == "frame" { 3 } else { 2 };
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(width)))
            .map_err(e)?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(e)?;
    }
    // The frame's spread: a thin vertical bar from p5 to p95 at each point, and the
    // median's 95 % interval as a thick one over it.
    chart
        .draw_series(points.iter().map(|r| {
            let x = axis.of(r);
            PathElement::new(vec![(x, r.frame_ms.p5), (x, r.frame_ms.p95)], BLACK.stroke_width(1))
        }))
        .map_err(e)?;
    chart
        .draw_series(points.iter().map(|r| {
            let x = axis.of(r);
            PathElement::new(vec![(x, r.frame_ms.ci95[0]), (x, r.frame_ms.ci95[1])], BLACK.stroke_width(4))
        }))
        .map_err(e)?;
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
    Ok(())
}

fn draw_stacked<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, records: &[Record]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let names = pass_names(records);
    let labels: Vec<String> = records
        .iter()
        .map(|r| {
            let k = r.kernel.map(|k| format!(" k={k}")).unwrap_or_default();
            format!("{} {}x{} {}{k}", r.model, r.width, r.height, r.technique)
        })
        .collect();
    let x_hi = records
        .iter()
        .map(|r| r.passes.iter().map(|p| p.ms.median).sum::<f64>().max(r.frame_ms.median))
        .fold(0.0f64, f64::max)
        * 1.3; // room on the right for the legend
    let n = records.len() as u32;
    // Segment 0 is drawn at the bottom: the first cell goes to the top, as in a table.
    let row = |i: usize| n - 1 - i as u32;
    let device = records.first().map(|r| r.device.clone()).unwrap_or_default();
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Per-pass GPU ms of each Table 1 cell (median), {device}"), ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(250)
        .build_cartesian_2d(0.0..x_hi.max(1e-3), (0..n).into_segmented())
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .y_labels(n as usize)
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) if *i < n => labels[(n - 1 - i) as usize].clone(),
            _ => String::new(),
        })
        .x_desc("GPU ms")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    for (pi, name) in names.iter().enumerate() {
        let color = COLORS[pi % COLORS.len()];
        let bars: Vec<Rectangle<(f64, SegmentValue<u32>)>> = records
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                let start: f64 = r.passes.iter().take_while(|p| &p.name != name).map(|p| p.ms.median).sum();
                let p = r.pass(name)?;
                let i = row(i);
                Some(Rectangle::new(
                    [(start, SegmentValue::Exact(i)), (start + p.ms.median, SegmentValue::Exact(i + 1))],
                    color.filled(),
                ))
            })
            .collect();
        chart
            .draw_series(bars)
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled()));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
    Ok(())
}

/// The level-of-detail chart: frame GPU ms against the mean curvature difference from the
/// full mesh, one point per (model, size, level of detail); colour by model, marker by
/// size, each point labelled with its level, the points of one model and size joined in
/// order of triangle count.
pub fn lod_chart(stem: &Path, records: &[LodRecord]) -> Result<Vec<PathBuf>> {
    Ok(svg_and_png!(stem, (1100, 700), |root| draw_lod(&root, records)))
}

fn draw_lod<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, records: &[LodRecord]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    // FLIP's mean over the bound's (the quarter-pixel camera move's): at most 1 holds it.
    let relative = |r: &LodRecord| if r.bound_flip_mean > 0.0 { r.flip_mean / r.bound_flip_mean } else { 0.0 };
    let x_hi = records.iter().map(|r| r.gbuffer_ms.median).fold(0.0f64, f64::max) * 1.08;
    let y_hi = records.iter().map(relative).fold(1.2f64, f64::max) * 1.1;
    let mut models: Vec<&str> = Vec::new();
    let mut sizes: Vec<(u32, u32)> = Vec::new();
    for r in records {
        if !models.contains(&r.model.as_str()) {
            models.push(&r.model);
        }
        if !sizes.contains(&(r.width, r.height)) {
            sizes.push((r.width, r.height));
        }
    }
    let device = "GPU";
    let mut chart = ChartBuilder::on(root)
        .caption(
            "Level of detail: G-buffer time against FLIP from the full mesh, over a 1/4 px camera move's (GBS, k=5)",
            ("sans-serif", 20),
        )
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..x_hi.max(1e-3), 0.0..y_hi.max(1e-3))
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(format!("G-buffer {device} ms (median)"))
        .y_desc("FLIP mean / the 1/4 px move's (1: the bound)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for (mi, model) in models.iter().enumerate() {
        let color = COLORS[mi % COLORS.len()];
        for (si, &(w, h)) in sizes.iter().enumerate() {
            let mut pts: Vec<&LodRecord> =
                records.iter().filter(|r| r.model == *model && (r.width, r.height) == (w, h)).collect();
            // Joined from the fewest triangles to the most (the full mesh).
            pts.sort_by_key(|r| r.triangles);
            let line: Vec<(f64, f64)> = pts.iter().map(|r| (r.gbuffer_ms.median, relative(r))).collect();
            let series = chart.draw_series(LineSeries::new(line.clone(), color.mix(0.5).stroke_width(1))).map_err(e)?;
            if si == 0 {
                series.label(model.to_string()).legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
            }
            for (r, &p) in pts.iter().zip(&line) {
                let style = color.filled();
                match si % 3 {
                    0 => chart.draw_series(std::iter::once(Circle::new(p, 5, style))).map_err(e)?,
                    1 => chart.draw_series(std::iter::once(TriangleMarker::new(p, 6, style))).map_err(e)?,
                    _ => chart.draw_series(std::iter::once(Cross::new(p, 5, color.stroke_width(2)))).map_err(e)?,
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        r.lod.clone(),
                        (p.0, p.1),
                        ("sans-serif", 11).into_font().color(&BLACK.mix(0.7)),
                    )))
                    .map_err(e)?;
            }
        }
    }
    // The bound.
    chart
        .draw_series(LineSeries::new([(0.0, 1.0), (x_hi, 1.0)], RGBColor(200, 40, 40).stroke_width(1)))
        .map_err(e)?
        .label("the bound: a 1/4 px camera move")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RGBColor(200, 40, 40)));
    // The marker key: one entry per size, in grey.
    for (si, &(w, h)) in sizes.iter().enumerate() {
        let grey = RGBColor(90, 90, 90);
        let label = format!("{w}x{h}");
        let series = chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>()).map_err(e)?;
        match si % 3 {
            0 => series.label(label).legend(move |(x, y)| Circle::new((x + 10, y), 5, grey.filled())),
            1 => series.label(label).legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, grey.filled())),
            _ => series.label(label).legend(move |(x, y)| Cross::new((x + 10, y), 5, grey.stroke_width(2))),
        };
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
    Ok(())
}

/// A line chart for the figures (the paper's Fig. 6): each series a curve of (x, y) points,
/// written as PNG at `size`.
pub struct Curves<'a> {
    /// The title above the plot.
    pub title: &'a str,
    /// The x axis's name.
    pub x_desc: &'a str,
    /// The y axis's name.
    pub y_desc: &'a str,
    /// The x range shown.
    pub x: std::ops::Range<f64>,
    /// The y range shown.
    pub y: std::ops::Range<f64>,
    /// (legend, points) per curve.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// Draws `curves` into an RGB buffer of `size` (for montages or `write_curves`).
pub fn draw_curves_rgb(curves: &Curves, size: (u32, u32)) -> Result<Vec<u8>> {
    register_font();
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_curves(&root, curves).map_err(|e| Error::Output(format!("drawing {:?} failed: {e}", curves.title)))?;
        root.present().map_err(|e| Error::Output(format!("drawing {:?} failed: {e:?}", curves.title)))?;
    }
    Ok(rgb)
}

fn draw_curves<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, curves: &Curves) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(root)
        .caption(curves.title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(curves.x.clone(), curves.y.clone())
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(curves.x_desc)
        .y_desc(curves.y_desc)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for (i, (name, line)) in curves.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
    Ok(())
}
