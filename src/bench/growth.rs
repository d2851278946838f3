//! Cost-growth sweeps: how the frame and each pass grow with the triangle count (one model
//! at several levels of detail, simplified with meshoptimizer), with the pixel count, and
//! with the curvature kernel size; Geometry-based Shading, Blinn-Phong, one light.

use super::models::ModelSpec;
use super::{charts, interleave, measure_interleaved, progress, records_csv, write_text, LoadedModel, Record};
use crate::error::{Error, Result};
use crate::params::{Limits, RenderParams, Technique};
use crate::renderer::{Renderer, RunOptions};
use crate::scene;
use crate::scene::Mesh;
use std::path::{Path, PathBuf};

/// The image sizes of the pixel-count sweep.
pub const SIZES: [(u32, u32); 5] = [(320, 240), (640, 480), (800, 600), (1024, 768), (1920, 1080)];

/// What a growth sweep renders.
#[derive(Clone, Debug)]
pub struct GrowthSweep {
    /// No progress bar (`gbshade -q bench`).
    pub quiet: bool,
    /// The model whose levels of detail make the triangle-count sweep.
    pub lod_model: ModelSpec,
    /// Each level's share of the model's triangles (1 = the model itself).
    pub lod_fractions: Vec<f32>,
    /// The model of the pixel-count and kernel sweeps.
    pub model: ModelSpec,
    /// The image size of the triangle-count and kernel sweeps.
    pub size: (u32, u32),
    /// The image sizes of the pixel-count sweep, width x height in pixels.
    pub sizes: Vec<(u32, u32)>,
    /// The curvature kernel sizes of the kernel sweep.
    pub kernels: Vec<u32>,
    /// The shading technique of every cell.
    pub technique: Technique,
    /// Warm-up and measured frames per cell, for the probes measured per cell.
    pub run: RunOptions,
    /// How each sweep's interleaved cells are measured.
    pub settings: interleave::Settings,
}

impl GrowthSweep {
    /// The full sweep: the Armadillo stand-in (345 944 triangles) down to 1/32 in six levels;
    /// the real elephant at five sizes and at every kernel from 3 to 15.
    pub fn full(models: Option<&[ModelSpec]>, frames: u32, warmup: u32) -> GrowthSweep {
        let default = super::models::default_models();
        let (lod_model, model) = match models {
            Some([only]) => (only.clone(), only.clone()),
            Some([first, second, ..]) => (first.clone(), second.clone()),
            _ => (default[1].clone(), default[0].clone()),
        };
        GrowthSweep {
            quiet: false,
            lod_model,
            lod_fractions: vec![1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125],
            model,
            size: (800, 600),
            sizes: SIZES.to_vec(),
            kernels: vec![3, 5, 7, 9, 11, 13, 15],
            technique: Technique::Gbs,
            run: RunOptions { warmup, frames, read_buffers: false, stats: false },
            settings: interleave::Settings { warmup, frames, ..Default::default() },
        }
    }

    /// The reduced sweep: the real elephant for all three, five levels of detail, kernels
    /// 3, 7, 11, 15.
    pub fn quick(models: Option<&[ModelSpec]>, frames: u32, warmup: u32) -> GrowthSweep {
        let elephant = super::models::default_models()[0].clone();
        let (lod_model, model) = match models {
            Some([only]) => (only.clone(), only.clone()),
            Some([first, second, ..]) => (first.clone(), second.clone()),
            _ => (elephant.clone(), elephant),
        };
        GrowthSweep {
            quiet: false,
            lod_model,
            model,
            lod_fractions: vec![1.0, 0.5, 0.25, 0.125, 0.0625],
            kernels: vec![3, 7, 11, 15],
            ..GrowthSweep::full(None, frames, warmup)
        }
    }

    fn params(&self, (width, height): (u32, u32), kernel: Option<u32>) -> RenderParams {
        let mut params =
            super::paper_estimator(RenderParams { width, height, technique: self.technique, ..Default::default() });
        if let Some(k) = kernel {
            params.enhancement.kernel = k;
        }
        params
    }

    /// How many cells the three sweeps render together (one record each).
    pub fn cell_count(&self) -> usize {
        self.lod_fractions.len() + self.sizes.len() + self.kernels.len()
    }
}

/// The three sweeps' records.
#[derive(Clone, Debug, Default)]
pub struct GrowthResults {
    /// The triangle-count sweep's records, one per level of detail.
    pub triangles: Vec<Record>,
    /// The pixel-count sweep's records, one per image size.
    pub pixels: Vec<Record>,
    /// The kernel sweep's records, one per kernel size.
    pub kernels: Vec<Record>,
}

/// `mesh` simplified to about `fraction` of its triangles by the `--lod` simplifier
/// (`scene::lod::simplify` with a triangle budget and any error, so the count is what
/// decides): the kept vertices with their loaded normals, the unused ones dropped, the
/// triangles in the loader's vertex-cache order, so the levels differ from the model in
/// their triangle count only.
pub fn simplify(mesh: &Mesh, fraction: f32) -> Mesh {
    if fraction >= 1.0 {
        return mesh.clone();
    }
    let target = ((mesh.triangle_count() as f32 * fraction) as usize).max(1);
    scene::lod::simplify(mesh, Some(target), None).mesh
}

/// Runs the three sweeps with one progress bar.
pub fn run(renderer: &mut Renderer, sweep: &GrowthSweep) -> Result<GrowthResults> {
    super::models::check_models(&[sweep.lod_model.clone(), sweep.model.clone()])?;
    let bar = progress(sweep.cell_count(), "growth", sweep.quiet);
    let limits = Limits::default();
    let mut results = GrowthResults::default();

    bar.set_message(format!("loading {}", sweep.lod_model.path));
    let full = scene::load_model_with_limits(&sweep.lod_model.path, &limits)?;
    let mut levels = Vec::new();
    for &fraction in &sweep.lod_fractions {
        let mesh = simplify(&full, fraction);
        if mesh.validate().is_err() || mesh.triangle_count() == 0 {
            return Err(Error::model(
                &sweep.lod_model.path,
                format!("simplifying to {fraction} of it left no usable mesh"),
            ));
        }
        let label = format!("{} LOD {}", sweep.lod_model.label, mesh.triangle_count());
        bar.set_message(format!("{label}: {} triangles", mesh.triangle_count()));
        renderer.check_memory(&mesh, &sweep.params(sweep.size, None), false, &limits)?;
        levels.push(LoadedModel::upload(renderer, &sweep.lod_model.label, &sweep.lod_model.path, &mesh)?);
    }
    drop(full);
    // Each sweep's cells measured together in interleaved rounds, so that a change in the
    // machine's speed does not bend a curve.
    let cells: Vec<_> = levels.iter().map(|m| (m, sweep.params(sweep.size, None))).collect();
    bar.set_message(format!("{}: {} levels interleaved", sweep.lod_model.label, cells.len()));
    results.triangles = measure_interleaved(renderer, &cells, &sweep.settings, &sweep.run)?.0;
    bar.inc(cells.len() as u64);
    drop(levels);

    bar.set_message(format!("loading {}", sweep.model.path));
    let mesh = scene::load_model_with_limits(&sweep.model.path, &limits)?;
    let largest = sweep.sizes.iter().fold(sweep.size, |(w, h), &(sw, sh)| (w.max(sw), h.max(sh)));
    renderer.check_memory(&mesh, &sweep.params(largest, None), false, &limits)?;
    let model = LoadedModel::upload(renderer, &sweep.model.label, &sweep.model.path, &mesh)?;
    let cells: Vec<_> = sweep.sizes.iter().map(|&size| (&model, sweep.params(size, None))).collect();
    bar.set_message(format!("{}: {} sizes interleaved", sweep.model.label, cells.len()));
    results.pixels = measure_interleaved(renderer, &cells, &sweep.settings, &sweep.run)?.0;
    bar.inc(cells.len() as u64);
    let cells: Vec<_> = sweep.kernels.iter().map(|&k| (&model, sweep.params(sweep.size, Some(k)))).collect();
    bar.set_message(format!("{}: {} kernels interleaved", sweep.model.label, cells.len()));
    results.kernels = measure_interleaved(renderer, &cells, &sweep.settings, &sweep.run)?.0;
    bar.inc(cells.len() as u64);
    bar.finish_and_clear();
    Ok(results)
}

/// Writes each sweep's CSV and its chart (PNG and SVG), and the stacked per-pass chart of
/// the Table 1 cells when `table1` has records; returns the paths written.
pub fn write(dir: &Path, results: &GrowthResults, table1: Option<&[Record]>) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let sweeps: [(&str, &[Record], charts::Axis); 3] = [
        ("growth-triangles", &results.triangles, charts::Axis::Triangles),
        ("growth-pixels", &results.pixels, charts::Axis::Pixels),
        ("growth-kernel", &results.kernels, charts::Axis::Kernel),
    ];
    for (stem, records, axis) in sweeps {
        if records.is_empty() {
            continue;
        }
        let csv = dir.join(format!("{stem}.csv"));
        write_text(&csv, &records_csv(records))?;
        written.push(csv);
        written.extend(charts::growth_chart(&dir.join(stem), records, axis)?);
    }
    if let Some(records) = table1.filter(|r| !r.is_empty()) {
        let csv = dir.join("table1-passes.csv");
        write_text(&csv, &records_csv(records))?;
        written.push(csv);
        written.extend(charts::stacked_passes(&dir.join("table1-passes"), records)?);
    }
    Ok(written)
}

/// Reads the records of a saved table1.json (for the stacked chart of an earlier run).
pub fn read_table1(path: &Path) -> Result<Vec<Record>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    #[derive(serde::Deserialize)]
    struct Saved {
        records: Vec<Record>,
    }
    let saved: Saved = serde_json::from_str(&text)
        .map_err(|e| Error::Output(format!("{}: not a table1.json of gbshade bench: {e}", path.display())))?;
    Ok(saved.records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simplification_keeps_a_valid_mesh_near_the_target() {
        let mesh = scene::builtin::by_name("sphere").expect("builtin sphere");
        let half = simplify(&mesh, 0.5);
        half.validate().expect("a valid mesh");
        let ratio = half.triangle_count() as f64 / mesh.triangle_count() as f64;
        assert!((0.3..=0.55).contains(&ratio), "kept {ratio} of the triangles");
        assert!(half.positions.len() < mesh.positions.len(), "unused vertices dropped");
    }
}
