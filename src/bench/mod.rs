//! Benchmark sweeps on top of the public renderer API: the paper's Table 1 (`table1`),
//! cost-growth sweeps and their charts (`growth`, `charts`), and the measurements that the
//! frame side will provide (`probes`, extension points that return nothing yet).
//!
//! Every sweep renders each cell for `warmup` + `frames` frames and keeps one `Record`:
//! GPU milliseconds per pass and per frame (median, p5, p95 over the measured frames), the
//! CPU's submit-to-fence wall time of the same frames, and the device.

pub mod charts;
pub mod conditions;
pub mod growth;
pub mod interleave;
pub mod lod;
pub mod models;
pub mod peer;
pub mod probes;
pub mod samples;
pub mod table1;

use crate::error::{Error, Result};
use crate::params::{RenderParams, Technique};
use crate::passes::GpuMesh;
use crate::renderer::{Renderer, RunOptions};
use crate::scene::Mesh;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Median and spread over the measured frames, milliseconds (as `gpu::Stats`; this copy
/// also deserializes, so charts can be drawn from a saved run; runs saved before the
/// interval was kept read it as [median, median]).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Spread {
    /// The median, milliseconds.
    pub median: f64,
    /// The 5th percentile, milliseconds.
    pub p5: f64,
    /// The 95th percentile, milliseconds.
    pub p95: f64,
    /// The median's 95 % confidence interval, milliseconds.
    #[serde(default)]
    pub ci95: [f64; 2],
    /// Outliers by Tukey's fences.
    #[serde(default)]
    pub outliers: crate::stats::Outliers,
}

impl Spread {
    /// The median and percentiles of `values` (milliseconds).
    pub fn of(values: &[f64]) -> Spread {
        crate::gpu::Stats::of(values).into()
    }
}

impl From<crate::gpu::Stats> for Spread {
    fn from(s: crate::gpu::Stats) -> Spread {
        Spread { median: s.median, p5: s.p5, p95: s.p95, ci95: s.ci95, outliers: s.outliers }
    }
}

/// One pass of one cell.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PassRecord {
    /// The pass's timing scope name (e.g. `gbuffer`).
    pub name: String,
    /// GPU time inside the full frame (from the previous pass's end to this pass's end).
    pub ms: Spread,
    /// The pass recorded and timed by itself (extension point: `probes::passes_alone`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alone_ms: Option<Spread>,
    /// Median pass time as a multiple of the cell's floor (present with `floor_ms`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_floor: Option<f64>,
    /// The pass's pipeline statistics in one frame (`bench --stats`): the same every frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counters: Option<crate::gpu::PassCounters>,
}

/// One cell of a sweep: one model, image size, kernel and technique.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    /// The label tables and charts show (the paper's model name for the Table 1 cells).
    pub model: String,
    /// What was loaded: a file path or builtin:NAME.
    pub model_path: String,
    /// Vertices referenced by the index buffer.
    pub vertices: usize,
    /// Triangles drawn.
    pub triangles: usize,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The curvature derivative filter size; None for the original shading, which does
    /// not run the curvature pass.
    pub kernel: Option<u32>,
    /// none, normal, rs or gbs.
    pub technique: String,
    /// The pass layout: staged or fused.
    #[serde(default)]
    pub layout: String,
    /// Frames measured.
    pub frames: usize,
    /// Frames rendered before the measured ones and not measured.
    pub warmup: u32,
    /// GPU ms from the first pass's start to the last pass's end.
    pub frame_ms: Spread,
    /// 1000 / median frame ms.
    pub fps: f64,
    /// Each pass's GPU times, in frame order.
    pub passes: Vec<PassRecord>,
    /// GPU ms per frame from the G-buffer pass's end to the frame's end (every pass after
    /// the G-buffer), median and spread over the same frames: the work a CPU post-process
    /// on a read-back G-buffer would replace (see `peer`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub after_gbuffer_ms: Option<Spread>,
    /// Triangles drawn per second of G-buffer pass: triangles / median gbuffer seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gbuffer_triangles_per_s: Option<f64>,
    /// CPU wall ms per frame from just before the queue submit to the fence wait's return
    /// (`RenderOutput::wall_ms`): what the frame costs the caller, submission and driver
    /// included.
    pub cpu_wall_ms: Spread,
    /// A fullscreen compute pass that reads and writes one image of the G-buffer's size:
    /// the cost below which no full-screen pass can go on this device (extension point:
    /// `probes::floor`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_ms: Option<Spread>,
    /// FPS against the cell it was interleaved with, from the pairs of frames of each
    /// round (bench::interleave): GBS against RS at the same kernel, a comparison
    /// technique against GBS, the original shading against its own second measurement
    /// (an A/A control, which should hold 1). None for a cell measured alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_ratio: Option<PairRatio>,
    /// The GPU's name, as the driver reports it.
    pub device: String,
    /// The driver's own description (for Mesa: its version and LLVM's).
    pub driver: String,
}

/// A cell's FPS over another cell's, from paired frames.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PairRatio {
    /// What the cell is compared with: "rs", "gbs", or "itself" for the A/A control.
    pub against: String,
    /// This cell's FPS over the other's: the median over rounds of the other's frame ms
    /// over this cell's, with its 95 % interval.
    pub fps_ratio: crate::stats::Ratio,
}

/// One cell of the level-of-detail sweep (bench::lod): a model at one size and level of
/// detail.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LodRecord {
    /// The model's label.
    pub model: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// off, auto, auto@Xpx or a budget.
    pub lod: String,
    /// Triangles as loaded.
    pub triangles_full: usize,
    /// Triangles drawn.
    pub triangles: usize,
    /// The error bound given to the simplifier, pixels (auto only).
    pub bound_px: Option<f32>,
    /// The simplifier's error for its result, pixels.
    pub error_px: f32,
    /// Milliseconds the simplification took on the CPU (once per mesh; 0 for off).
    pub simplify_ms: f64,
    /// G-buffer pass GPU ms over the measured frames.
    pub gbuffer_ms: Spread,
    /// Frame GPU ms over the measured frames.
    pub frame_ms: Spread,
    /// Off's G-buffer time over this cell's, from the pairs of each interleaved round (None
    /// for off itself).
    #[serde(default)]
    pub gbuffer_speedup: Option<crate::stats::Ratio>,
    /// Pixels covered in both images.
    pub covered_both: usize,
    /// Pixels covered in one image and not the other, as a fraction of those covered in
    /// either.
    pub coverage_mismatch: f64,
    /// Mean |k_lod - k_full| over the pixels covered in both.
    pub k_mean_abs_diff: f64,
    /// 95th percentile of |k_lod - k_full| over the same pixels.
    pub k_p95_abs_diff: f64,
    /// Among the pixels covered in both with |k_full| > SIGN_THRESHOLD, the fraction
    /// whose sign of k differs.
    pub k_sign_flips: f64,
    /// Among the pixels covered in either, the fraction whose 8-bit colour is within
    /// lod_check::COLOUR_TOLERANCE on every channel (0 in runs saved before it was kept).
    #[serde(default)]
    pub colour_within: f64,
    /// FLIP's mean over the final image against the full mesh's.
    #[serde(default)]
    pub flip_mean: f64,
    /// FLIP's 99th percentile against the full mesh's image.
    #[serde(default)]
    pub flip_p99: f64,
    /// The bound: FLIP's mean of the full mesh's image against itself with the camera moved
    /// by lod_check::REFERENCE_MOVE_PIXELS.
    #[serde(default)]
    pub bound_flip_mean: f64,
    /// The bound's FLIP 99th percentile.
    #[serde(default)]
    pub bound_flip_p99: f64,
    /// The bound's share of k's sign flips.
    #[serde(default)]
    pub bound_sign_flips: f64,
    /// Whether this cell's change is within the bound on all three.
    #[serde(default)]
    pub within_bound: bool,
    /// Levels auto's check rendered (0 for the other cases).
    #[serde(default)]
    pub check_renders: u32,
    /// Seconds auto's choice took (0 for the other cases).
    #[serde(default)]
    pub check_seconds: f64,
}

impl Record {
    /// The pass whose timing scope is `name`, if this cell ran it.
    pub fn pass(&self, name: &str) -> Option<&PassRecord> {
        self.passes.iter().find(|p| p.name == name)
    }
}

/// The G-buffer pass's timing scope.
pub const GBUFFER_PASS: &str = "gbuffer";

/// The name `--technique` takes.
pub fn technique_name(t: Technique) -> &'static str {
    match t {
        Technique::None => "none",
        Technique::Normal => "normal",
        Technique::Rs => "rs",
        Technique::Gbs => "gbs",
        Technique::LightWarping => "light-warping",
        Technique::Exaggerated => "exaggerated",
        Technique::UnsharpRadiance => "unsharp-radiance",
        Technique::Gradient => "gradient",
    }
}

/// How many distinct vertices the index buffer uses (a simplified mesh keeps the unused
/// ones in its vertex buffer).
pub fn used_vertices(mesh: &Mesh) -> usize {
    let mut seen = vec![false; mesh.positions.len()];
    mesh.indices.iter().filter(|&&i| !std::mem::replace(&mut seen[i as usize], true)).count()
}

/// A model loaded and uploaded, with the label and counts the records carry.
pub struct LoadedModel {
    /// The label tables and charts show.
    pub label: String,
    /// What was loaded: a file path or builtin:NAME.
    pub path: String,
    /// Vertices referenced by the index buffer.
    pub vertices: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// The mesh uploaded for drawing.
    pub gpu: GpuMesh,
}

impl LoadedModel {
    /// Uploads `mesh` and counts its used vertices and triangles; `label` and `path` as above.
    pub fn upload(renderer: &Renderer, label: &str, path: &str, mesh: &Mesh) -> Result<LoadedModel> {
        Ok(LoadedModel {
            label: label.to_string(),
            path: path.to_string(),
            vertices: used_vertices(mesh),
            triangles: mesh.triangle_count(),
            gpu: renderer.upload(mesh)?,
        })
    }
}

/// Renders one cell and gathers its record, with the frame side's extra measurements
/// where `probes` provides them.
pub fn measure(
    renderer: &mut Renderer,
    model: &LoadedModel,
    params: &RenderParams,
    run: &RunOptions,
) -> Result<Record> {
    let out = renderer.render(&model.gpu, params, run)?;
    record_of(renderer, model, params, run, &out)
}

/// Measures `cells` (each a model and its parameters) together in interleaved rounds
/// (bench::interleave) and gathers a record of each, the probes measured per cell after
/// the rounds with `run`'s frames; also the run itself (for ratios from its pairs) and its
/// conditions.
pub fn measure_interleaved(
    renderer: &mut Renderer,
    cells: &[(&LoadedModel, RenderParams)],
    settings: &interleave::Settings,
    run: &RunOptions,
) -> Result<(Vec<Record>, interleave::Run, conditions::Conditions)> {
    let each: Vec<(&GpuMesh, &RenderParams)> = cells.iter().map(|(m, p)| (&m.gpu, p)).collect();
    let began = conditions::Conditions::begin(renderer.gpu());
    let (measured, prepared) = interleave::measure(renderer, &each, run.stats, settings, |_, _| {})?;
    let conditions = began.end(measured.seconds, measured.drift());
    let outputs: Vec<_> = (0..cells.len())
        .map(|i| prepared.output(i, measured.frames[i].clone(), measured.wall_ms[i].clone()))
        .collect::<Result<_>>()?;
    // The slots' targets go before the probes make their own.
    drop(prepared);
    let records = cells
        .iter()
        .zip(&outputs)
        .map(|((model, params), out)| record_of(renderer, model, params, run, out))
        .collect::<Result<_>>()?;
    Ok((records, measured, conditions))
}

/// The record of one cell from its measured frames `out` (rendered alone, or one variant
/// of an interleaved run), with the probes' measurements made now (`run`'s frames each).
pub fn record_of(
    renderer: &mut Renderer,
    model: &LoadedModel,
    params: &RenderParams,
    run: &RunOptions,
    out: &crate::renderer::RenderOutput,
) -> Result<Record> {
    let floor_ms = probes::floor(renderer, params.width, params.height, run)?;
    let alone = probes::passes_alone(renderer, &model.gpu, params, run)?;
    let passes = out
        .timings
        .passes
        .iter()
        .map(|(name, stats)| PassRecord {
            name: name.clone(),
            ms: (*stats).into(),
            alone_ms: alone.as_ref().and_then(|a| a.iter().find(|(n, _)| n == name).map(|(_, s)| *s)),
            x_floor: floor_ms.filter(|f| f.median > 0.0).map(|f| stats.median / f.median),
            counters: out.timings.counters.iter().find(|(n, _)| n == name).map(|(_, c)| *c),
        })
        .collect();
    let uses_kernel = out.plan.curvature;
    // Per frame, not the difference of two medians (medians do not subtract): the passes
    // tile the frame, so the frame minus its G-buffer pass is everything after it.
    let after: Vec<f64> = out
        .frame_times
        .iter()
        .filter_map(|f| f.passes.iter().find(|p| p.name == GBUFFER_PASS).map(|g| f.frame_ms - g.ms))
        .collect();
    let gbuffer = out.timings.passes.iter().find(|(n, _)| n == GBUFFER_PASS).map(|(_, s)| s.median);
    Ok(Record {
        model: model.label.clone(),
        model_path: model.path.clone(),
        vertices: model.vertices,
        triangles: model.triangles,
        width: params.width,
        height: params.height,
        kernel: uses_kernel.then_some(params.enhancement.kernel),
        technique: technique_name(params.technique).to_string(),
        layout: format!("{:?}", params.passes).to_lowercase(),
        frames: out.timings.frames,
        warmup: run.warmup,
        frame_ms: out.timings.frame.into(),
        fps: 1000.0 / out.timings.frame.median.max(1e-9),
        passes,
        after_gbuffer_ms: (!after.is_empty()).then(|| Spread::of(&after)),
        gbuffer_triangles_per_s: gbuffer.filter(|&ms| ms > 0.0).map(|ms| model.triangles as f64 / (ms * 1e-3)),
        cpu_wall_ms: Spread::of(&out.wall_ms),
        floor_ms,
        pair_ratio: None,
        device: renderer.device_name().to_string(),
        driver: renderer.gpu().properties.driver.clone(),
    })
}

/// A progress bar on stderr, hidden when `quiet`; indicatif draws nothing when stderr is
/// not a terminal.
pub fn progress(total: usize, what: &str, quiet: bool) -> ProgressBar {
    let target = if quiet { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() };
    let bar = ProgressBar::with_draw_target(Some(total as u64), target);
    let style = ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {elapsed_precise} (eta {eta}) {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(what.to_string());
    bar
}

/// Writes `text` to `path` through a temporary file, so a failed run never leaves half a file.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Every pass name in the records, in frame order: those of the cell with the most passes
/// (the frame records them in order), then any others as first seen.
pub fn pass_order(records: &[Record]) -> Vec<&str> {
    let mut names: Vec<&str> = Vec::new();
    let longest = records.iter().max_by_key(|r| r.passes.len());
    for p in longest.into_iter().flat_map(|r| &r.passes).chain(records.iter().flat_map(|r| &r.passes)) {
        if !names.contains(&p.name.as_str()) {
            names.push(&p.name);
        }
    }
    names
}

/// The flat CSV of records: fixed columns, then each pass's median, p5, p95 and the
/// median's 95 % interval (and alone,
/// x-floor and, under `--stats`, the counters' columns `PASS_ia_vertices` ...
/// `PASS_cs_invocations` only when some record has them), passes in first-seen order; a
/// cell that lacks a pass leaves its columns empty.
pub fn records_csv(records: &[Record]) -> String {
    let pass_names = pass_order(records);
    let has_floor = records.iter().any(|r| r.floor_ms.is_some());
    let has_alone = records.iter().any(|r| r.passes.iter().any(|p| p.alone_ms.is_some()));
    let has_counters = records.iter().any(|r| r.passes.iter().any(|p| p.counters.is_some()));
    let counter_columns = crate::gpu::PassCounters::COLUMNS;
    let mut header: Vec<String> = [
        "model",
        "model_path",
        "vertices",
        "triangles",
        "width",
        "height",
        "kernel",
        "technique",
        "frames",
        "warmup",
        "frame_ms_median",
        "frame_ms_p5",
        "frame_ms_p95",
        "frame_ms_ci95_low",
        "frame_ms_ci95_high",
        "frame_outliers",
        "fps",
        "pair_ratio_against",
        "pair_fps_ratio",
        "pair_fps_ratio_ci95_low",
        "pair_fps_ratio_ci95_high",
        "pair_fps_ratio_resolved",
        "cpu_wall_ms_median",
        "cpu_wall_ms_p5",
        "cpu_wall_ms_p95",
        "after_gbuffer_ms_median",
        "gbuffer_triangles_per_s",
    ]
    .map(String::from)
    .to_vec();
    if has_floor {
        header.extend(["floor_ms_median", "floor_ms_p5", "floor_ms_p95"].map(String::from));
    }
    for name in &pass_names {
        for stat in ["median", "p5", "p95", "ci95_low", "ci95_high"] {
            header.push(format!("{name}_ms_{stat}"));
        }
        if has_alone {
            header.push(format!("{name}_alone_ms_median"));
        }
        if has_floor {
            header.push(format!("{name}_x_floor"));
        }
        if has_counters {
            header.extend(counter_columns.iter().map(|c| format!("{name}_{c}")));
        }
    }
    let mut out = header.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",") + "\n";
    let spread = |s: &Spread| vec![fmt(s.median), fmt(s.p5), fmt(s.p95), fmt(s.ci95[0]), fmt(s.ci95[1])];
    for r in records {
        let mut row = vec![
            csv_field(&r.model),
            csv_field(&r.model_path),
            r.vertices.to_string(),
            r.triangles.to_string(),
            r.width.to_string(),
            r.height.to_string(),
            r.kernel.map(|k| k.to_string()).unwrap_or_default(),
            r.technique.clone(),
            r.frames.to_string(),
            r.warmup.to_string(),
        ];
        row.extend(spread(&r.frame_ms));
        row.push(r.frame_ms.outliers.total().to_string());
        row.push(format!("{:.2}", r.fps));
        match &r.pair_ratio {
            Some(p) => row.extend([
                p.against.clone(),
                format!("{:.4}", p.fps_ratio.ratio.estimate),
                format!("{:.4}", p.fps_ratio.ratio.ci95[0]),
                format!("{:.4}", p.fps_ratio.ratio.ci95[1]),
                p.fps_ratio.resolved.to_string(),
            ]),
            None => row.extend(vec![String::new(); 5]),
        }
        row.extend(spread(&r.cpu_wall_ms)[..3].iter().cloned());
        row.push(r.after_gbuffer_ms.map(|s| fmt(s.median)).unwrap_or_default());
        row.push(r.gbuffer_triangles_per_s.map(|t| format!("{t:.0}")).unwrap_or_default());
        if has_floor {
            row.extend(r.floor_ms.as_ref().map(|f| spread(f)[..3].to_vec()).unwrap_or_else(|| vec![String::new(); 3]));
        }
        for name in &pass_names {
            let p = r.pass(name);
            row.extend(p.map(|p| spread(&p.ms)).unwrap_or_else(|| vec![String::new(); 5]));
            if has_alone {
                row.push(p.and_then(|p| p.alone_ms).map(|s| fmt(s.median)).unwrap_or_default());
            }
            if has_floor {
                row.push(p.and_then(|p| p.x_floor).map(|x| format!("{x:.3}")).unwrap_or_default());
            }
            if has_counters {
                let values = p.and_then(|p| p.counters).map(|c| c.values().map(|v| v.to_string()));
                row.extend(values.unwrap_or_default());
            }
        }
        out += &(row.join(",") + "\n");
    }
    out
}

fn fmt(ms: f64) -> String {
    format!("{ms:.4}")
}

/// A CSV field, quoted when it holds a comma, a quote or a newline.
pub(crate) fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The benches time the paper's technique: its curvature estimator (Algorithm 1's Hessian),
/// whatever the renderer's default, so that Table 1 and the growth and level-of-detail
/// sweeps stay comparable with the paper and with each other.
pub fn paper_estimator(mut params: RenderParams) -> RenderParams {
    params.enhancement.estimator = crate::params::Estimator::Hessian;
    params
}
