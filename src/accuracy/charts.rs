//! The harness's charts, PNG and SVG (drawn as bench/charts.rs draws: plotters, the
//! embedded DejaVu font for the PNGs): speed against accuracy with the Pareto front,
//! error and sign against n_z and against the distance to the silhouette per estimator,
//! and error against noise per normal setting.

use super::report::{self, median, Config};
use super::sweep::{Part, Row};
use crate::bench::charts::{legend, svg_and_png, COLORS};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

type DrawResult = std::result::Result<(), String>;

/// Every chart into `dir`; returns the paths.
pub fn all(dir: &Path, rows: &[Row]) -> Result<Vec<PathBuf>> {
    let configs = report::configs(rows);
    let mut out = Vec::new();
    if !configs.is_empty() {
        out.extend(svg_and_png!(&dir.join("speed-accuracy"), (1000, 640), |root| draw_speed(&root, &configs)));
    }
    if rows.iter().any(|r| r.part == Part::Main) {
        out.extend(svg_and_png!(&dir.join("error-vs-nz"), (1100, 480), |root| draw_binned(&root, rows, Binned::Nz)));
        out.extend(svg_and_png!(&dir.join("error-vs-distance"), (1100, 480), |root| draw_binned(
            &root,
            rows,
            Binned::Distance
        )));
    }
    if rows.iter().any(|r| r.part == Part::Noise) {
        out.extend(svg_and_png!(&dir.join("error-vs-noise"), (1100, 860), |root| draw_noise(&root, rows)));
    }
    Ok(out)
}

fn estimator_names(rows: &[Row]) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Vec::new();
    for r in rows {
        if !v.contains(&r.estimator) {
            v.push(r.estimator);
        }
    }
    v
}

/// Errors on a log axis: at least 1e-6 (0.0001 %).
fn floor(v: f64) -> f64 {
    v.max(1e-6)
}

fn error_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(floor(v)), hi.max(floor(v))));
    if !lo.is_finite() {
        return 1e-6..1.0;
    }
    (lo / 1.5)..(hi * 1.5).max(lo * 3.0)
}

fn percent(v: &f64) -> String {
    if *v >= 0.1 {
        format!("{:.0} %", v * 100.0)
    } else if *v >= 0.01 {
        format!("{:.1} %", v * 100.0)
    } else if *v >= 1e-4 {
        format!("{:.2} %", v * 100.0)
    } else {
        format!("{:.4} %", v * 100.0)
    }
}

fn draw_speed<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, configs: &[Config]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let x_hi = configs.iter().map(|c| c.descriptor_ms).fold(0.0f64, f64::max) * 1.1;
    let y = error_range(configs.iter().map(|c| c.error));
    let mut chart = ChartBuilder::on(root)
        .caption("Median relative error of k1 + k2 against GPU ms of the descriptor passes", ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_hi.max(1e-3), y.log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc("GPU ms: blur, enhancement and curvature passes (fastest frame over the scenes)")
        .y_desc("median relative error (median over the scenes)")
        .y_label_formatter(&percent)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    let mut names: Vec<&str> = Vec::new();
    for c in configs {
        if !names.contains(&c.estimator) {
            names.push(c.estimator);
        }
    }
    let mut sizes: Vec<(u32, u32)> = configs.iter().map(|c| (c.width, c.height)).collect();
    sizes.sort();
    sizes.dedup();
    for (ei, name) in names.iter().enumerate() {
        let color = COLORS[ei % COLORS.len()];
        for (si, size) in sizes.iter().enumerate() {
            let points: Vec<(f64, f64)> = configs
                .iter()
                .filter(|c| c.estimator == *name && (c.width, c.height) == *size && c.error.is_finite())
                .map(|c| (c.descriptor_ms, floor(c.error)))
                .collect();
            let label = format!("{name} {}x{}", size.0, size.1);
            if si == 0 {
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled())))
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 8, y), 5, color.filled()));
            } else {
                chart
                    .draw_series(points.iter().map(|&p| TriangleMarker::new(p, 7, color.filled())))
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| TriangleMarker::new((x + 8, y), 7, color.filled()));
            }
        }
    }
    for size in &sizes {
        let mut front: Vec<&Config> = configs.iter().filter(|c| c.pareto && (c.width, c.height) == *size).collect();
        front.sort_by(|a, b| a.descriptor_ms.total_cmp(&b.descriptor_ms));
        let line: Vec<(f64, f64)> = front.iter().map(|c| (c.descriptor_ms, floor(c.error))).collect();
        chart.draw_series(LineSeries::new(line, BLACK.stroke_width(1))).map_err(e)?;
        chart
            .draw_series(front.iter().map(|c| {
                Text::new(
                    format!("{} k{} {}", c.estimator, c.kernel, c.normals),
                    (c.descriptor_ms, floor(c.error)),
                    ("sans-serif", 11).into_font().color(&BLACK),
                )
            }))
            .map_err(e)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
    Ok(())
}

/// A bin's centre, median error and right-sign fraction.
type BinPoint = (f64, f64, f64);

#[derive(Clone, Copy)]
enum Binned {
    Nz,
    Distance,
}

/// The main sweep's rows the binned charts use: the largest size, the reference kernel,
/// n' = n.
fn binned_rows<'a>(rows: &'a [Row], estimator: &str) -> Vec<&'a Row> {
    report::reference_rows(rows).into_iter().filter(|r| r.estimator == estimator).collect()
}

fn draw_binned<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[Row], what: Binned) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let names = estimator_names(rows);
    // (name, [(x, error, sign)]) with x the bin's centre (the last distance bin drawn at 40).
    let series: Vec<(&str, Vec<BinPoint>)> = names
        .iter()
        .map(|name| {
            let picked = binned_rows(rows, name);
            let pooled = report::pooled_bins(&picked, |r| match what {
                Binned::Nz => &r.evaluation.by_nz,
                Binned::Distance => &r.evaluation.by_distance,
            });
            let points = pooled
                .into_iter()
                .filter(|b| b.4 > 0)
                .map(|(lo, hi, err, sign, _, _)| {
                    let x = if hi.is_infinite() { 40.0 } else { 0.5 * (lo + hi.min(1.0e9)) };
                    let x = match what {
                        Binned::Nz => x.clamp(-0.05, 1.0),
                        Binned::Distance => x,
                    };
                    (x, err, sign)
                })
                .collect();
            (*name, points)
        })
        .collect();
    let (x_range, x_desc, title) = match what {
        Binned::Nz => (-0.05..1.0, "n_z of the view-space normal (bin centres)", "against n_z"),
        Binned::Distance => (
            0.0..42.0,
            "distance to the silhouette, px (bin centres; last bin 32+)",
            "against distance to the silhouette",
        ),
    };
    let panels = root.split_evenly((1, 2));
    let y = error_range(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)));
    let mut chart = ChartBuilder::on(&panels[0])
        .caption(format!("Median relative error of k1 + k2 {title}"), ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range.clone(), y.log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(x_desc)
        .y_label_formatter(&percent)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    for (i, (name, points)) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let line: Vec<(f64, f64)> = points.iter().filter(|p| p.1.is_finite()).map(|p| (p.0, floor(p.1))).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
            .map_err(e)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(e)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
    let mut chart = ChartBuilder::on(&panels[1])
        .caption(format!("Fraction with the right sign {title}"), ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range, 0.0..1.02)
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(x_desc)
        .y_label_formatter(&|v| format!("{:.0} %", v * 100.0))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    for (i, (_, points)) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let line: Vec<(f64, f64)> = points.iter().filter(|p| p.2.is_finite()).map(|p| (p.0, p.2)).collect();
        chart.draw_series(LineSeries::new(line.clone(), color.stroke_width(2))).map_err(e)?;
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(e)?;
    }
    Ok(())
}

fn draw_noise<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[Row]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let noise: Vec<&Row> = rows.iter().filter(|r| r.part == Part::Noise).collect();
    let names = estimator_names(rows);
    let names: Vec<&str> = names.into_iter().filter(|n| noise.iter().any(|r| r.estimator == *n)).collect();
    let columns = names.len().clamp(1, 2);
    let panels = root.split_evenly((names.len().div_ceil(columns).max(1), columns));
    let mut amplitudes: Vec<f64> = noise.iter().map(|r| r.noise).collect();
    amplitudes.sort_by(f64::total_cmp);
    amplitudes.dedup();
    let mut settings: Vec<String> = Vec::new();
    for r in &noise {
        if !settings.contains(&r.normals.label()) {
            settings.push(r.normals.label());
        }
    }
    // x: the amplitude's index (0 first), labelled with the amplitude.
    let x_hi = amplitudes.len().saturating_sub(1).max(1) as f64;
    let y = error_range(noise.iter().map(|r| r.evaluation.sum.median));
    for (panel, name) in panels.iter().zip(&names) {
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{name}: error against noise (sphere, torus; kernel 5)"), ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.2..x_hi + 0.2, y.clone().log_scale())
            .map_err(e)?;
        let labels = amplitudes.clone();
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .x_labels(amplitudes.len() + 1)
            .x_label_formatter(&|v| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    format!("{}", labels[i as usize])
                } else {
                    String::new()
                }
            })
            .x_desc("displacement amplitude (fraction of the feature size)")
            .y_desc("median relative error (median of the scenes)")
            .y_label_formatter(&percent)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        for (si, setting) in settings.iter().enumerate() {
            let color = COLORS[si % COLORS.len()];
            let line = noise_line(&amplitudes, |a| {
                noise
                    .iter()
                    .filter(|r| r.estimator == *name && r.noise == a && r.normals.label() == *setting)
                    .map(|r| r.evaluation.sum.median)
                    .collect()
            });
            if line.is_empty() {
                continue; // this estimator was not measured with this setting: no line, no legend
            }
            chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
                .map_err(e)?
                .label(setting.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(e)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
    }
    Ok(())
}

/// One line of the noise chart: (the amplitude's index, the median error) for each of
/// `amplitudes` that has a measurement (`errors_at` gives the scenes' median errors there).
/// An amplitude without one gets no point: the median of nothing is NaN, which the log
/// axis's floor would otherwise turn into a point at the bottom of the plot.
fn noise_line(amplitudes: &[f64], errors_at: impl Fn(f64) -> Vec<f64>) -> Vec<(f64, f64)> {
    amplitudes
        .iter()
        .enumerate()
        .filter_map(|(i, &a)| {
            let errors: Vec<f64> = errors_at(a).into_iter().filter(|v| v.is_finite()).collect();
            let m = median(errors);
            m.is_finite().then(|| (i as f64, floor(m)))
        })
        .collect()
}

/// The real scans' sign agreement (accuracy::scans) into `dir`/scans.{png,svg}: one line
/// per estimator across the pixel classes, the models' pixels pooled.
pub fn scans(dir: &Path, rows: &[super::scans::Agreement]) -> Result<Vec<PathBuf>> {
    Ok(svg_and_png!(&dir.join("scans"), (900, 480), |root| draw_scans(&root, rows)))
}

fn draw_scans<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[super::scans::Agreement]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    use super::scans::BINS;
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.estimator.as_str()) {
            names.push(&r.estimator);
        }
    }
    let pooled = |name: &str, b: usize| -> Option<f64> {
        let (n, right) = rows
            .iter()
            .filter(|r| r.estimator == name)
            .fold((0, 0), |(n, right), r| (n + r.bins[b].0, right + r.bins[b].1));
        (n > 0).then(|| 100.0 * right as f64 / n as f64)
    };
    let lowest = names.iter().flat_map(|n| (0..BINS.len()).filter_map(move |b| pooled(n, b))).fold(100.0, f64::min);
    let y_low = ((lowest - 5.0) / 5.0).floor().max(0.0) * 5.0;
    let models: Vec<&str> = rows.iter().map(|r| r.model.as_str()).fold(Vec::new(), |mut v, m| {
        if !v.contains(&m) {
            v.push(m);
        }
        v
    });
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Sign of k1 + k2 against the mesh's curvature ({})", models.join(", ")), ("sans-serif", 17))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(-0.3f64..(BINS.len() as f64 - 0.7), y_low..100.5)
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_labels(BINS.len())
        .x_label_formatter(&|x| BINS.get(x.round() as usize).map(|s| s.to_string()).unwrap_or_default())
        .y_desc("pixels with the right sign, %")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    for (i, name) in names.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let points: Vec<(f64, f64)> = (0..BINS.len()).filter_map(|b| pooled(name, b).map(|v| (b as f64, v))).collect();
        chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
            .map_err(e)?
            .label(name.to_string())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(e)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft, 13)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_lines_have_points_only_where_measured() {
        let amplitudes = [0.0, 0.05, 0.1, 0.2];
        // Measured at 0 and 0.2 only (0.1's one value is NaN: no pixels evaluated).
        let line = noise_line(&amplitudes, |a| match a {
            0.0 => vec![0.02, 0.04, 0.03],
            0.1 => vec![f64::NAN],
            0.2 => vec![0.5],
            _ => vec![],
        });
        assert_eq!(line, vec![(0.0, 0.03), (3.0, 0.5)]);
        // Nothing measured: no points at all (not a line along the floor).
        assert!(noise_line(&amplitudes, |_| vec![]).is_empty());
        // A measured error of 0 is still drawn, at the log axis's floor.
        assert_eq!(noise_line(&[0.0], |_| vec![0.0]), vec![(0.0, 1e-6)]);
    }
}
