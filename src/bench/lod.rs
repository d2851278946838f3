//! The level-of-detail sweep (`gbshade bench --lod`): real scans at several image sizes,
//! each drawn as loaded (`--lod off`), simplified to the error the image resolves (`auto`,
//! at its bound and at half and twice it) and to a few triangle budgets; per cell the
//! G-buffer and frame GPU times and the curvature's difference from the full mesh's image.

use super::models::ModelSpec;
use super::{charts, progress, write_text, LodRecord, Spread, GBUFFER_PASS};
use crate::error::{Error, Result};
use crate::params::RenderParams;
use crate::renderer::{RenderOutput, Renderer, RunOptions};
use crate::scene;
use crate::scene::lod::{self, Lod};
use crate::scene::Mesh;
use std::path::{Path, PathBuf};

/// The real scans of the sweep: label and path.
pub const MODELS: [(&str, &str); 3] =
    [("Dragon", "models/dragon.glb"), ("Armadillo", "models/armadillo.glb"), ("Elephant", "models/elephant.glb")];

/// |k_full| above which a pixel's curvature sign counts (k = tanh(s_k (k_u + k_v)) is in
/// [-1, 1]; below 0.1 the shading barely changes with it).
pub const SIGN_THRESHOLD: f32 = 0.1;

/// One level of detail of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Case {
    /// The mesh as loaded: the reference.
    Off,
    /// `--lod auto` with its bound at this many pixels (`lod::AUTO_PIXELS` is the default).
    Auto(f32),
    /// `--lod N`.
    Budget(u32),
}

impl Case {
    /// The label the tables and the chart show.
    pub fn label(self) -> String {
        match self {
            Case::Off => "off".into(),
            Case::Auto(p) if p == lod::AUTO_PIXELS => "auto".into(),
            Case::Auto(p) => format!("auto@{p}px"),
            Case::Budget(n) => n.to_string(),
        }
    }
}

/// What the sweep renders.
#[derive(Clone, Debug)]
pub struct LodSweep {
    /// The models.
    pub models: Vec<ModelSpec>,
    /// Image sizes, width x height.
    pub sizes: Vec<(u32, u32)>,
    /// The levels of detail; `Off` is always rendered first, as the reference.
    pub cases: Vec<Case>,
    /// Warm-up and measured frames per cell.
    pub run: RunOptions,
}

impl LodSweep {
    /// The sweep: the three scans at 400x300, 800x600 and 1024x768; auto at 0.25, 0.5 and
    /// 1 px; budgets of 50 000, 10 000 and 2 000 triangles (those below the model's count).
    pub fn new(models: Option<Vec<ModelSpec>>, frames: u32, warmup: u32) -> LodSweep {
        let models = models.unwrap_or_else(|| {
            MODELS.iter().map(|(l, p)| ModelSpec { label: l.to_string(), path: p.to_string() }).collect()
        });
        LodSweep {
            models,
            sizes: vec![(400, 300), (800, 600), (1024, 768)],
            cases: vec![
                Case::Off,
                Case::Auto(0.25),
                Case::Auto(lod::AUTO_PIXELS),
                Case::Auto(1.0),
                Case::Budget(50_000),
                Case::Budget(10_000),
                Case::Budget(2_000),
            ],
            run: RunOptions { warmup, frames, read_buffers: true },
        }
    }

    /// Cells at most (budgets at or above a model's count are skipped).
    pub fn cell_count(&self) -> usize {
        self.models.len() * self.sizes.len() * self.cases.len()
    }
}

/// The curvature difference of `lod` against `full` (same size, same camera framing).
pub struct CurvatureDiff {
    /// Pixels covered in both.
    pub covered_both: usize,
    /// Covered in exactly one, over covered in either.
    pub coverage_mismatch: f64,
    /// Mean |dk| over the pixels covered in both.
    pub mean: f64,
    /// 95th percentile |dk| over the same pixels (nearest rank).
    pub p95: f64,
    /// Fraction of sign flips where |k_full| > SIGN_THRESHOLD.
    pub sign_flips: f64,
}

/// Compares the curvature images of two renders of one view (both read back).
pub fn curvature_diff(full: &RenderOutput, lod: &RenderOutput) -> Result<CurvatureDiff> {
    let missing = || Error::Output("the LOD comparison needs the G-buffer and curvature read back".into());
    let (gf, gl) = (full.normal_depth.as_ref().ok_or_else(missing)?, lod.normal_depth.as_ref().ok_or_else(missing)?);
    let (kf, kl) = (full.curvature.as_ref().ok_or_else(missing)?, lod.curvature.as_ref().ok_or_else(missing)?);
    if gf.len() != gl.len() || kf.len() != kl.len() {
        return Err(Error::Output("the LOD comparison needs two images of one size".into()));
    }
    let (mut diffs, mut either, mut one, mut signed, mut flips) = (Vec::new(), 0usize, 0usize, 0usize, 0usize);
    for p in 0..gf.len() / 4 {
        let (cf, cl) = (gf[4 * p + 3] > 0.0, gl[4 * p + 3] > 0.0);
        either += (cf || cl) as usize;
        one += (cf != cl) as usize;
        if cf && cl {
            let (a, b) = (kf[4 * p], kl[4 * p]);
            diffs.push((a - b).abs() as f64);
            if a.abs() > SIGN_THRESHOLD {
                signed += 1;
                flips += (a.signum() != b.signum()) as usize;
            }
        }
    }
    let n = diffs.len();
    let mean = if n > 0 { diffs.iter().sum::<f64>() / n as f64 } else { 0.0 };
    diffs.sort_by(f64::total_cmp);
    let p95 = if n > 0 { diffs[((n as f64 * 0.95).ceil() as usize).clamp(1, n) - 1] } else { 0.0 };
    Ok(CurvatureDiff {
        covered_both: n,
        coverage_mismatch: if either > 0 { one as f64 / either as f64 } else { 0.0 },
        mean,
        p95,
        sign_flips: if signed > 0 { flips as f64 / signed as f64 } else { 0.0 },
    })
}

fn gbuffer_ms(out: &RenderOutput) -> Spread {
    let g: Vec<f64> =
        out.frame_times.iter().filter_map(|f| f.passes.iter().find(|p| p.name == GBUFFER_PASS).map(|p| p.ms)).collect();
    Spread::of(&g)
}

/// Runs the sweep with one progress bar.
pub fn run(renderer: &mut Renderer, sweep: &LodSweep) -> Result<Vec<LodRecord>> {
    super::models::check_models(&sweep.models)?;
    let bar = progress(sweep.cell_count(), "lod");
    let limits = crate::params::Limits::default();
    let mut records = Vec::new();
    for spec in &sweep.models {
        bar.set_message(format!("loading {}", spec.path));
        let full = scene::load_model_with_limits(&spec.path, &limits)?;
        // Budgets do not depend on the view: simplified once per model.
        let mut budgets: Vec<(u32, Mesh, lod::LodReport, f64)> = Vec::new();
        for case in &sweep.cases {
            if let Case::Budget(n) = *case {
                if (n as usize) < full.triangle_count() {
                    let t = std::time::Instant::now();
                    // A budget the simplifier cannot reach on this mesh is left out.
                    if let Ok((mesh, report)) = lod::apply(&full, Lod::Triangles(n), &[]) {
                        budgets.push((n, mesh, report, t.elapsed().as_secs_f64() * 1e3));
                    }
                }
            }
        }
        for &(width, height) in &sweep.sizes {
            let params = super::paper_estimator(RenderParams { width, height, lod: Lod::Off, ..Default::default() });
            renderer.check_memory(&full, width, height, &limits)?;
            let full_gpu = renderer.upload(&full)?;
            bar.set_message(format!("{} {width}x{height} off", spec.label));
            let reference = renderer.render(&full_gpu, &params, &sweep.run)?;
            drop(full_gpu);
            for case in &sweep.cases {
                let (mesh, report, simplify_ms) = match *case {
                    Case::Off => (None, None, 0.0),
                    Case::Auto(pixels) => {
                        let t = std::time::Instant::now();
                        let (mesh, report) = lod::apply_with_pixels(&full, Lod::Auto, &[params.lod_view()], pixels)?;
                        (Some(mesh), Some(report), t.elapsed().as_secs_f64() * 1e3)
                    }
                    Case::Budget(n) => match budgets.iter().find(|b| b.0 == n) {
                        Some((_, mesh, report, ms)) => (Some(mesh.clone()), Some(report.clone()), *ms),
                        None => {
                            bar.inc(1);
                            continue;
                        }
                    },
                };
                bar.set_message(format!("{} {width}x{height} {}", spec.label, case.label()));
                let out = match &mesh {
                    None => None,
                    Some(m) => {
                        let gpu = renderer.upload(m)?;
                        Some(renderer.render(&gpu, &params, &sweep.run)?)
                    }
                };
                let out_ref = out.as_ref().unwrap_or(&reference);
                let diff = curvature_diff(&reference, out_ref)?;
                records.push(LodRecord {
                    model: spec.label.clone(),
                    width,
                    height,
                    lod: case.label(),
                    triangles_full: full.triangle_count(),
                    triangles: mesh.as_ref().map(Mesh::triangle_count).unwrap_or(full.triangle_count()),
                    bound_px: report.as_ref().and_then(|r| r.bound_pixels),
                    error_px: report.as_ref().map(|r| r.error_pixels).unwrap_or(0.0),
                    simplify_ms,
                    gbuffer_ms: gbuffer_ms(out_ref),
                    frame_ms: out_ref.timings.frame.into(),
                    covered_both: diff.covered_both,
                    coverage_mismatch: diff.coverage_mismatch,
                    k_mean_abs_diff: diff.mean,
                    k_p95_abs_diff: diff.p95,
                    k_sign_flips: diff.sign_flips,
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
        "model,width,height,lod,triangles_full,triangles,bound_px,error_px,simplify_ms,gbuffer_ms_median,\
         gbuffer_ms_p5,gbuffer_ms_p95,frame_ms_median,frame_ms_p5,frame_ms_p95,covered_both,coverage_mismatch,\
         k_mean_abs_diff,k_p95_abs_diff,k_sign_flips\n",
    );
    for r in records {
        out += &format!(
            "{},{},{},{},{},{},{},{:.3},{:.1},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{},{:.5},{:.5},{:.5},{:.5}\n",
            r.model,
            r.width,
            r.height,
            r.lod,
            r.triangles_full,
            r.triangles,
            r.bound_px.map(|b| b.to_string()).unwrap_or_default(),
            r.error_px,
            r.simplify_ms,
            r.gbuffer_ms.median,
            r.gbuffer_ms.p5,
            r.gbuffer_ms.p95,
            r.frame_ms.median,
            r.frame_ms.p5,
            r.frame_ms.p95,
            r.covered_both,
            r.coverage_mismatch,
            r.k_mean_abs_diff,
            r.k_p95_abs_diff,
            r.k_sign_flips,
        );
    }
    out
}

/// The markdown summary: one table row per cell, speed-ups against off.
pub fn markdown(records: &[LodRecord], device: &str, run: &RunOptions) -> String {
    let mut md = format!(
        "# Level of detail: speed against curvature accuracy\n\n`gbshade bench --lod` on {device}: GBS, Blinn-Phong, \
         default parameters (kernel 5, perspective, fused passes), {} measured frames after {} warm-up frames per \
         cell, GPU medians. The curvature difference is against the same model drawn as loaded (`--lod off`) at the \
         same size: |k_lod - k_full| over the pixels covered in both (k in [-1, 1]), and the share of pixels with \
         |k_full| > {SIGN_THRESHOLD} whose sign of k flips. `auto` bounds the simplifier's error at {} px; \
         auto@X px at X.\n\n\
         | model | size | lod | triangles | G-buffer ms | frame ms | frame vs off | mean dk | p95 dk | sign flips | \
         coverage mismatch |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        run.frames,
        run.warmup,
        lod::AUTO_PIXELS
    );
    for r in records {
        let off = records
            .iter()
            .find(|o| o.model == r.model && o.width == r.width && o.height == r.height && o.lod == "off")
            .map(|o| o.frame_ms.median);
        let speed = off.map(|o| format!("{:.2}x", o / r.frame_ms.median.max(1e-9))).unwrap_or_default();
        md += &format!(
            "| {} | {}x{} | {} | {} | {:.2} | {:.2} | {speed} | {:.4} | {:.4} | {:.2} % | {:.2} % |\n",
            r.model,
            r.width,
            r.height,
            r.lod,
            r.triangles,
            r.gbuffer_ms.median,
            r.frame_ms.median,
            r.k_mean_abs_diff,
            r.k_p95_abs_diff,
            r.k_sign_flips * 100.0,
            r.coverage_mismatch * 100.0
        );
    }
    md
}

/// Writes lod.csv, lod.json, lod.md and the chart (lod.png, lod.svg) into `dir`.
pub fn write(dir: &Path, records: &[LodRecord], device: &str, run: &RunOptions) -> Result<Vec<PathBuf>> {
    let csv_path = dir.join("lod.csv");
    write_text(&csv_path, &csv(records))?;
    let json_path = dir.join("lod.json");
    let json = serde_json::json!({
        "device": device,
        "frames": run.frames,
        "warmup": run.warmup,
        "auto_pixels": lod::AUTO_PIXELS,
        "normal_tolerance": lod::NORMAL_TOLERANCE,
        "sign_threshold": SIGN_THRESHOLD,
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
