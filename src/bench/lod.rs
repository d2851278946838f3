//! The level-of-detail sweep (`gbshade bench --lod`): real scans at the Table 1 sizes,
//! each drawn as loaded (`--lod off`), under `--lod auto` (checked against the image bound,
//! lod_check), as auto's unchecked candidate (the simplifier at half a pixel) and at a
//! triangle budget; per cell the triangles kept, the G-buffer and frame GPU times and what
//! changed in the image against the full mesh's (k's sign flips, the colour within 2/255).

use super::models::ModelSpec;
use super::{charts, progress, write_text, LodRecord, Spread, GBUFFER_PASS};
use crate::error::{Error, Result};
use crate::lod_check::{self, image_diff, AUTO_BOUND, COLOUR_TOLERANCE, SIGN_THRESHOLD};
use crate::params::RenderParams;
use crate::renderer::{RenderOutput, Renderer, RunOptions};
use crate::scene;
use crate::scene::lod::{self, Lod};
use crate::scene::Mesh;
use std::path::{Path, PathBuf};

/// The real scans of the sweep: label and path (the three scans, then the Table 1
/// stand-ins tools/fetch-models writes).
pub const MODELS: [(&str, &str); 6] = [
    ("Dragon", "models/dragon.glb"),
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
    /// `--lod auto`: the candidate checked by rendering against `AUTO_BOUND` (lod_check).
    Auto,
    /// Auto's candidate unchecked: the simplifier at this many pixels of error
    /// (`lod::AUTO_PIXELS` is auto's).
    Unchecked(f32),
    /// `--lod N`.
    Budget(u32),
}

impl Case {
    /// The label the tables and the chart show.
    pub fn label(self) -> String {
        match self {
            Case::Off => "off".into(),
            Case::Auto => "auto".into(),
            Case::Unchecked(p) => format!("unchecked@{p}px"),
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
    /// The sweep: the scans and stand-ins of `MODELS` at 800x600 and 1024x768; auto,
    /// auto's unchecked candidate and a budget of 50 000 triangles (where below the
    /// model's count).
    pub fn new(models: Option<Vec<ModelSpec>>, frames: u32, warmup: u32) -> LodSweep {
        let models = models.unwrap_or_else(|| {
            MODELS.iter().map(|(l, p)| ModelSpec { label: l.to_string(), path: p.to_string() }).collect()
        });
        LodSweep {
            models,
            sizes: vec![(800, 600), (1024, 768)],
            cases: vec![Case::Off, Case::Auto, Case::Unchecked(lod::AUTO_PIXELS), Case::Budget(50_000)],
            run: RunOptions { warmup, frames, read_buffers: true, stats: false },
        }
    }

    /// Cells at most (budgets at or above a model's count are skipped).
    pub fn cell_count(&self) -> usize {
        self.models.len() * self.sizes.len() * self.cases.len()
    }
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
            renderer.check_memory(&full, &params, false, &limits)?;
            let full_gpu = renderer.upload(&full)?;
            bar.set_message(format!("{} {width}x{height} off", spec.label));
            let reference = renderer.render(&full_gpu, &params, &sweep.run)?;
            drop(full_gpu);
            for case in &sweep.cases {
                let (mesh, report, simplify_ms) = match *case {
                    Case::Off => (None, None, 0.0),
                    Case::Auto => {
                        let t = std::time::Instant::now();
                        let (mesh, report) =
                            lod_check::auto(renderer, &full, std::slice::from_ref(&params), &limits, &AUTO_BOUND)?;
                        (Some(mesh), Some(report), t.elapsed().as_secs_f64() * 1e3)
                    }
                    Case::Unchecked(pixels) => {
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
                let diff = image_diff(&reference, out_ref)?;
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
                    colour_within: diff.colour_within,
                    check_renders: report.as_ref().and_then(|r| r.check).map(|c| c.candidates).unwrap_or(0),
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
         k_mean_abs_diff,k_p95_abs_diff,k_sign_flips,colour_within,check_renders\n",
    );
    for r in records {
        out += &format!(
            "{},{},{},{},{},{},{},{:.3},{:.1},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{},{:.5},{:.5},{:.5},{:.5},{:.5},{}\n",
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
            r.colour_within,
            r.check_renders,
        );
    }
    out
}

/// The markdown summary: one table row per cell, the triangles kept, the time saved
/// against off and what changed in the image.
pub fn markdown(records: &[LodRecord], device: &str, run: &RunOptions) -> String {
    let mut md = format!(
        "# Level of detail: triangles kept, time saved, what changed in the image\n\n`gbshade bench --lod` on \
         {device}: GBS, Blinn-Phong, default parameters (kernel 5, perspective), {} measured frames after {} warm-up \
         frames per cell, GPU medians. The image differences are against the same model drawn as loaded (`--lod \
         off`) at the same size: the share of the pixels covered in both with |k_full| > {SIGN_THRESHOLD} whose \
         sign of k flips, the share of the pixels covered in either whose 8-bit colour is within \
         {COLOUR_TOLERANCE}/255 on every channel, and mean |k_lod - k_full|. `auto` is checked by rendering \
         against the bound (flips <= {:.1} %, colour within on >= {:.1} %; check renders counts the candidates it \
         rendered); unchecked@{} px is its first candidate as the simplifier gives it.\n\n\
         | model | size | lod | triangles | kept | G-buffer ms | G-buffer vs off | frame ms | frame vs off | sign \
         flips | colour within 2/255 | mean dk | check renders |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        run.frames,
        run.warmup,
        AUTO_BOUND.max_sign_flips * 100.0,
        AUTO_BOUND.min_colour_within * 100.0,
        lod::AUTO_PIXELS
    );
    for r in records {
        let off =
            records.iter().find(|o| o.model == r.model && o.width == r.width && o.height == r.height && o.lod == "off");
        let ratio = |o: f64, x: f64| format!("{:.2}x", o / x.max(1e-9));
        let g = off.map(|o| ratio(o.gbuffer_ms.median, r.gbuffer_ms.median)).unwrap_or_default();
        let f = off.map(|o| ratio(o.frame_ms.median, r.frame_ms.median)).unwrap_or_default();
        md += &format!(
            "| {} | {}x{} | {} | {} | {:.0} % | {:.2} | {g} | {:.2} | {f} | {:.2} % | {:.2} % | {:.4} | {} |\n",
            r.model,
            r.width,
            r.height,
            r.lod,
            r.triangles,
            100.0 * r.triangles as f64 / r.triangles_full.max(1) as f64,
            r.gbuffer_ms.median,
            r.frame_ms.median,
            r.k_sign_flips * 100.0,
            r.colour_within * 100.0,
            r.k_mean_abs_diff,
            r.check_renders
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
        "auto_pixels": lod::AUTO_PIXELS,
        "normal_tolerance": lod::NORMAL_TOLERANCE,
        "sign_threshold": SIGN_THRESHOLD,
        "colour_tolerance": COLOUR_TOLERANCE,
        "max_sign_flips": AUTO_BOUND.max_sign_flips,
        "min_colour_within": AUTO_BOUND.min_colour_within,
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
