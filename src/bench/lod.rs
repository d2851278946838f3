//! The level-of-detail sweep (`gbshade bench --lod`): real scans at the Table 1 sizes,
//! each drawn as loaded (`--lod off`), under `--lod auto` (held to the quarter-pixel bound,
//! lod_check) and at fixed shares of its triangles; per cell the triangles kept, what
//! changed in the final image against the full mesh's (FLIP's mean and 99th percentile,
//! k's sign flips) beside what a quarter-pixel camera move changes (the bound), and the
//! G-buffer and frame GPU times, every cell of a model and size measured in one
//! interleaved run (bench::interleave) with the G-buffer's speed-up over `off` from its
//! pairs.

use super::interleave::{self, Settings};
use super::models::ModelSpec;
use super::{charts, progress, write_text, LodRecord, Spread, GBUFFER_PASS};
use crate::error::{Error, Result};
use crate::lod_check::{self, image_diff, COLOUR_TOLERANCE, REFERENCE_MOVE_PIXELS, SIGN_THRESHOLD};
use crate::params::RenderParams;
use crate::renderer::{Renderer, RunOptions};
use crate::scene;
use crate::scene::lod::Lod;
use crate::scene::Mesh;
use crate::stats::Ratio;
use std::path::{Path, PathBuf};

/// The models of the sweep: label and path (the built-in relief, the scans, then the
/// Table 1 stand-ins tools/fetch-models writes).
pub const MODELS: [(&str, &str); 8] = [
    ("Relief", "builtin:relief"),
    ("Dragon", "models/dragon.glb"),
    ("Bunny", "models/bunny.glb"),
    ("Armadillo", "models/armadillo.glb"),
    ("Elephant", "models/elephant.glb"),
    ("Armadillo-T1", "models/table1-armadillo.glb"),
    ("Bimba", "models/table1-bimba.glb"),
    ("Vase-lion", "models/table1-vase-lion.glb"),
];

/// One level of detail of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Case {
    /// The mesh as loaded: the reference.
    Off,
    /// `--lod auto`: the coarsest level within the quarter-pixel bound (lod_check).
    Auto,
    /// The simplifier at this share of the loaded triangles, unchecked.
    Share(f64),
}

impl Case {
    /// The label the tables and the chart show.
    pub fn label(self) -> String {
        match self {
            Case::Off => "off".into(),
            Case::Auto => "auto".into(),
            Case::Share(s) => format!("{:.0}%", s * 100.0),
        }
    }
}

/// What the sweep renders.
#[derive(Clone, Debug)]
pub struct LodSweep {
    /// No progress bar (`gbshade -q bench`).
    pub quiet: bool,
    /// The models.
    pub models: Vec<ModelSpec>,
    /// Image sizes, width x height.
    pub sizes: Vec<(u32, u32)>,
    /// The levels of detail; `Off` is always rendered first, as the reference.
    pub cases: Vec<Case>,
    /// Warm-up and measured rounds per model and size (each round renders every case).
    pub run: RunOptions,
}

impl LodSweep {
    /// The sweep: the scans and stand-ins of `MODELS` at 800x600 and 1024x768; off, auto,
    /// and 75, 50 and 25 % of the triangles.
    pub fn new(models: Option<Vec<ModelSpec>>, frames: u32, warmup: u32) -> LodSweep {
        let models = models.unwrap_or_else(|| {
            MODELS.iter().map(|(l, p)| ModelSpec { label: l.to_string(), path: p.to_string() }).collect()
        });
        LodSweep {
            quiet: false,
            models,
            sizes: vec![(800, 600), (1024, 768)],
            cases: vec![Case::Off, Case::Auto, Case::Share(0.75), Case::Share(0.5), Case::Share(0.25)],
            run: RunOptions { warmup, frames, read_buffers: true, stats: false },
        }
    }

    /// Cells at most.
    pub fn cell_count(&self) -> usize {
        self.models.len() * self.sizes.len() * self.cases.len()
    }
}

/// The G-buffer pass's ms of each of `frames`.
fn gbuffer_of(frames: &[crate::gpu::timing::FrameTimes]) -> Vec<f64> {
    frames.iter().map(|f| f.passes.iter().find(|p| p.name == GBUFFER_PASS).map(|p| p.ms).unwrap_or(f64::NAN)).collect()
}

/// Runs the sweep with one progress bar.
pub fn run(renderer: &mut Renderer, sweep: &LodSweep) -> Result<Vec<LodRecord>> {
    super::models::check_models(&sweep.models)?;
    let bar = progress(sweep.cell_count(), "lod", sweep.quiet);
    let limits = crate::params::Limits::default();
    let mut records = Vec::new();
    for spec in &sweep.models {
        bar.set_message(format!("loading {}", spec.path));
        let full = scene::load_model_with_limits(&spec.path, &limits)?;
        let bounds = full.bounds();
        for &(width, height) in &sweep.sizes {
            let params = super::paper_estimator(RenderParams { width, height, lod: Lod::Off, ..Default::default() });
            renderer.check_memory(&full, &params, true, &limits)?;
            bar.set_message(format!("{} {width}x{height}: the full mesh and its quarter-pixel move", spec.label));
            let full_gpu = renderer.upload(&full)?;
            let reference = lod_check::reference(renderer, &full_gpu, &bounds, &params)?;
            drop(full_gpu);
            // Every case's mesh, and what it changes in the image.
            let mut meshes: Vec<(Case, Mesh, Option<scene::lod::LodReport>, f64)> = Vec::new();
            for case in &sweep.cases {
                bar.set_message(format!("{} {width}x{height} {}", spec.label, case.label()));
                let t = std::time::Instant::now();
                let (mesh, report) = match *case {
                    Case::Off => (full.clone(), None),
                    Case::Auto => {
                        let (m, r) = lod_check::auto(renderer, &full, std::slice::from_ref(&params), &limits)?;
                        (m, Some(r))
                    }
                    Case::Share(share) => (lod_check::level(&full, share).mesh, None),
                };
                meshes.push((*case, mesh, report, t.elapsed().as_secs_f64() * 1e3));
            }
            let uploaded: Vec<_> = meshes.iter().map(|(_, m, _, _)| renderer.upload(m)).collect::<Result<_>>()?;
            let cells: Vec<_> = uploaded.iter().map(|g| (g, &params)).collect();
            let settings = Settings {
                warmup: sweep.run.warmup,
                frames: sweep.run.frames.max(1),
                epochs: interleave::DEFAULT_EPOCHS.min(sweep.run.frames.max(1)),
                ..Settings::default()
            };
            bar.set_message(format!("{} {width}x{height}: timing {} cells interleaved", spec.label, cells.len()));
            let (timed, _prepared) = interleave::measure(renderer, &cells, false, &settings, |_, _| {})?;
            let off_gbuffer = gbuffer_of(&timed.frames[0]);
            for (v, (case, mesh, report, ms)) in meshes.iter().enumerate() {
                let image = match case {
                    // The interleaved frame reads no buffers back: the image to compare is
                    // rendered once more, with them.
                    Case::Off => None,
                    _ => Some(renderer.render(&uploaded[v], &params, &lod_check::CHECK_RUN)?),
                };
                let diff = match &image {
                    Some(out) => image_diff(&reference.image, out)?,
                    None => image_diff(&reference.image, &reference.image)?,
                };
                let gbuffer = gbuffer_of(&timed.frames[v]);
                let b = reference.bound;
                records.push(LodRecord {
                    model: spec.label.clone(),
                    width,
                    height,
                    lod: case.label(),
                    triangles_full: full.triangle_count(),
                    triangles: mesh.triangle_count(),
                    bound_px: report.as_ref().and_then(|r| r.bound_pixels),
                    error_px: report.as_ref().map(|r| r.error_pixels).unwrap_or(0.0),
                    simplify_ms: *ms,
                    gbuffer_ms: Spread::of(&gbuffer),
                    frame_ms: Spread::of(&timed.frame_ms(v)),
                    gbuffer_speedup: (v > 0).then(|| {
                        // off's G-buffer over this one's, pair by pair.
                        Ratio::of_pairs_over_epochs(&gbuffer, &off_gbuffer, &timed.epoch_ends)
                    }),
                    covered_both: diff.covered_both,
                    coverage_mismatch: diff.coverage_mismatch,
                    k_mean_abs_diff: diff.mean,
                    k_p95_abs_diff: diff.p95,
                    k_sign_flips: diff.sign_flips,
                    colour_within: diff.colour_within,
                    flip_mean: diff.flip.mean,
                    flip_p99: diff.flip.p99,
                    bound_flip_mean: b.flip.mean,
                    bound_flip_p99: b.flip.p99,
                    bound_sign_flips: b.sign_flips,
                    within_bound: diff.within(&b),
                    check_renders: report.as_ref().and_then(|r| r.check).map(|c| c.candidates).unwrap_or(0),
                    check_seconds: report.as_ref().and_then(|r| r.check).map(|c| c.seconds).unwrap_or(0.0),
                });
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    Ok(records)
}

/// The records as CSV.
pub fn csv(records: &[LodRecord]) -> String {
    let mut out = String::from(
        "model,width,height,lod,triangles_full,triangles,simplify_ms,gbuffer_ms_median,gbuffer_ms_ci_low,\
         gbuffer_ms_ci_high,frame_ms_median,frame_ms_ci_low,frame_ms_ci_high,gbuffer_speedup,gbuffer_speedup_ci_low,\
         gbuffer_speedup_ci_high,flip_mean,flip_p99,k_sign_flips,bound_flip_mean,bound_flip_p99,bound_sign_flips,\
         within_bound,covered_both,coverage_mismatch,k_mean_abs_diff,k_p95_abs_diff,colour_within,check_renders,\
         check_seconds\n",
    );
    for r in records {
        let (s, lo, hi) = match &r.gbuffer_speedup {
            Some(x) => (
                format!("{:.4}", x.ratio.estimate),
                format!("{:.4}", x.ratio.ci95[0]),
                format!("{:.4}", x.ratio.ci95[1]),
            ),
            None => ("1".into(), "1".into(), "1".into()),
        };
        out += &format!(
            "{},{},{},{},{},{},{:.1},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{s},{lo},{hi},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{},{},{:.5},{:.5},{:.5},{:.5},{},{:.2}\n",
            r.model,
            r.width,
            r.height,
            r.lod,
            r.triangles_full,
            r.triangles,
            r.simplify_ms,
            r.gbuffer_ms.median,
            r.gbuffer_ms.ci95[0],
            r.gbuffer_ms.ci95[1],
            r.frame_ms.median,
            r.frame_ms.ci95[0],
            r.frame_ms.ci95[1],
            r.flip_mean,
            r.flip_p99,
            r.k_sign_flips,
            r.bound_flip_mean,
            r.bound_flip_p99,
            r.bound_sign_flips,
            r.within_bound,
            r.covered_both,
            r.coverage_mismatch,
            r.k_mean_abs_diff,
            r.k_p95_abs_diff,
            r.colour_within,
            r.check_renders,
            r.check_seconds,
        );
    }
    out
}

/// The markdown summary: one table row per cell, the triangles kept, the G-buffer's
/// speed-up over off and what changed in the image beside the quarter-pixel bound.
pub fn markdown(records: &[LodRecord], device: &str, run: &RunOptions) -> String {
    let mut md = format!(
        "# Level of detail: triangles kept, G-buffer time saved, what changed in the image\n\n`gbshade bench --lod` \
         on {device}: GBS, Blinn-Phong, default parameters (kernel 5, perspective). Each model and size's cells are \
         timed in one interleaved run ({} measured rounds after {} warm-up rounds; GPU medians with their 95 % \
         intervals); the G-buffer speed-up is off's G-buffer time over the cell's, from the pairs of each round. The \
         image differences are against the same model drawn as loaded (`--lod off`) at the same size: NVIDIA FLIP's \
         mean over the image and its 99th percentile, and the share of the pixels covered in both with |k_full| > \
         {SIGN_THRESHOLD} whose sign of k flips. The bound is what moving the full mesh's camera by \
         {REFERENCE_MOVE_PIXELS} px changes (same measures); `auto` is the coarsest level within it (check renders: \
         levels it rendered; seconds: what choosing took).\n\n\
         | model | size | lod | triangles | kept | G-buffer ms | G-buffer speed-up | frame ms | FLIP mean / p99 | \
         bound (1/4 px move) | k sign flips (bound) | within | check renders, s |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n",
        run.frames, run.warmup,
    );
    for r in records {
        let speedup = match &r.gbuffer_speedup {
            Some(x) => format!("{:.2}x [{:.2}, {:.2}]", x.ratio.estimate, x.ratio.ci95[0], x.ratio.ci95[1]),
            None => "1".into(),
        };
        md += &format!(
            "| {} | {}x{} | {} | {} | {:.0} % | {:.2} [{:.2}, {:.2}] | {speedup} | {:.1} | {:.4} / {:.3} | {:.4} / {:.3} \
             | {:.2} % ({:.2} %) | {} | {}, {:.1} |\n",
            r.model,
            r.width,
            r.height,
            r.lod,
            r.triangles,
            100.0 * r.triangles as f64 / r.triangles_full.max(1) as f64,
            r.gbuffer_ms.median,
            r.gbuffer_ms.ci95[0],
            r.gbuffer_ms.ci95[1],
            r.frame_ms.median,
            r.flip_mean,
            r.flip_p99,
            r.bound_flip_mean,
            r.bound_flip_p99,
            r.k_sign_flips * 100.0,
            r.bound_sign_flips * 100.0,
            if r.within_bound { "yes" } else { "no" },
            r.check_renders,
            r.check_seconds,
        );
    }
    md
}

/// Writes lod.csv, lod.json, lod.md and the chart (lod.png, lod.svg) into `dir`.
pub fn write(
    dir: &Path,
    records: &[LodRecord],
    conditions: &super::conditions::Conditions,
    run: &RunOptions,
) -> Result<Vec<PathBuf>> {
    let device = &conditions.device;
    let csv_path = dir.join("lod.csv");
    write_text(&csv_path, &csv(records))?;
    let json_path = dir.join("lod.json");
    let json = serde_json::json!({
        "device": device,
        "frames": run.frames,
        "warmup": run.warmup,
        "reference_move_pixels": REFERENCE_MOVE_PIXELS,
        "levels": lod_check::LEVELS,
        "normal_tolerance": scene::lod::NORMAL_TOLERANCE,
        "sign_threshold": SIGN_THRESHOLD,
        "colour_tolerance": COLOUR_TOLERANCE,
        "conditions": conditions,
        "records": records,
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| Error::Output(format!("lod.json: {e}")))?;
    write_text(&json_path, &text)?;
    let md_path = dir.join("lod.md");
    write_text(&md_path, &markdown(records, device, run))?;
    let mut written = vec![csv_path, json_path, md_path];
    written.extend(charts::lod_chart(&dir.join("lod"), records)?);
    Ok(written)
}
