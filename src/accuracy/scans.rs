//! Real scans against the mesh's own curvature (`gbshade accuracy --scans`): the sign of
//! each estimator's k1 + k2 on every covered pixel against the sign of the surface there,
//! binned by n_z and by the distance to the nearest silhouette or depth jump.
//!
//! The ground truth: the mesh's k1 + k2 per vertex (cotangent Laplacian,
//! scene::mesh_curvature), smoothed along the surface over the kernel's footprint in world
//! units (half the kernel plus half a pixel, times the orthographic pixel size), drawn
//! through the G-buffer's curvature channel so it is interpolated over each triangle and
//! seen at exactly the pixels the estimators see. Pixels count where |truth| is in the
//! upper half of the covered pixels' (where the surface has a sign worth getting right).
//! The `mesh` estimator starts from the same per-vertex curvature (smoothed over half the
//! footprint, the other half averaged on screen), so its agreement measures that
//! difference, not an independent estimate: it is the paper's "conventional" curvature.

use super::truth::distance_to_uncovered;
use crate::error::Result;
use crate::params::{value_name, Estimator, RenderParams};
use crate::renderer::{Renderer, RunOptions};
use crate::scene::{self, mesh_curvature, Limits, Projection};

/// The scans compared by default, each a label and a path (tools/fetch-models).
pub const SCANS: &[(&str, &str)] =
    &[("dragon", "models/dragon.glb"), ("armadillo", "models/armadillo.glb"), ("elephant", "models/elephant.glb")];

/// The pixel classes agreement is counted in.
pub const BINS: [&str; 5] = ["interior", "n_z 0.1-0.3", "n_z < 0.1", "<= 2 px", "2-8 px"];

/// The interior: n_z at least this and farther than `INTERIOR_PX` from an edge.
const INTERIOR_NZ: f32 = 0.3;
const INTERIOR_PX: f32 = 8.0;

/// One model x estimator: pixels and right signs per bin (in `BINS` order).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Agreement {
    /// The model's label.
    pub model: String,
    /// Triangles drawn.
    pub triangles: usize,
    /// The estimator's command-line name.
    pub estimator: String,
    /// (pixels, pixels with the right sign) per bin.
    pub bins: Vec<(usize, usize)>,
}

impl Agreement {
    /// The share with the right sign in bin `b`, if it has pixels.
    pub fn share(&self, b: usize) -> Option<f64> {
        let (n, right) = self.bins[b];
        (n > 0).then(|| right as f64 / n as f64)
    }
}

/// The bin indices pixel with normal z `nz` at `distance` px from an edge falls in.
fn bins_of(nz: f32, distance: f32) -> impl Iterator<Item = usize> {
    let interior = nz >= INTERIOR_NZ && distance > INTERIOR_PX;
    [interior, (0.1..INTERIOR_NZ).contains(&nz), nz < 0.1, distance <= 2.0, distance > 2.0 && distance <= INTERIOR_PX]
        .into_iter()
        .enumerate()
        .filter_map(|(b, yes)| yes.then_some(b))
}

/// Compares every estimator on each of `scans` (label, path) at `width` x `height`,
/// orthographic, kernel `kernel`, the other parameters at their defaults (normal mode
/// smooth). `step` is told what is being done. With `export`, each scan is also written
/// there as LABEL-curvature.ply with its per-vertex k1 + k2 (unsmoothed) as `quality`.
pub fn run(
    renderer: &mut Renderer,
    scans: &[(String, String)],
    (width, height, kernel): (u32, u32, u32),
    export: Option<&std::path::Path>,
    mut step: impl FnMut(&str),
) -> Result<Vec<Agreement>> {
    let mut rows = Vec::new();
    for (label, path) in scans {
        step(&format!("{label}: load and curvature"));
        let mesh = scene::load_model_with_limits(path, &Limits::default())?;
        let mut base = RenderParams { width, height, ..Default::default() };
        base.camera.projection = Projection::Ortho;
        base.enhancement.kernel = kernel;
        let camera = scene::Camera::framing(&mesh.bounds(), &base.camera, width, height);
        let pixel = camera.view_units_per_pixel.expect("orthographic");
        let raw = mesh_curvature::mean_curvature_sum(&mesh);
        if let Some(dir) = export {
            scene::ply::write_with_quality(&dir.join(format!("{label}-curvature.ply")), &mesh, &raw)?;
        }
        let footprint = (kernel as f32 / 2.0 + 0.5) * pixel;
        let truth_per_vertex = mesh_curvature::smooth_over(&mesh, &raw, footprint);
        let gpu_mesh = renderer.upload(&mesh)?;

        // The truth, through the G-buffer's curvature channel.
        renderer.set_mesh_curvature(&gpu_mesh, &truth_per_vertex)?;
        let mut truth_params = base.clone();
        truth_params.enhancement.estimator = Estimator::Mesh;
        let read = RunOptions { read_buffers: true, ..Default::default() };
        let out = renderer.render(&gpu_mesh, &truth_params, &read)?;
        let truth = out.mesh_curvature.expect("the mesh estimator reads its channel back");
        let g = out.normal_depth.expect("read back");
        let pixels = (width * height) as usize;
        // Edges: uncovered pixels and depth jumps (the estimators' discontinuity test).
        let threshold = base.enhancement.depth_threshold;
        let depth = |i: usize| g[4 * i + 3];
        let smooth: Vec<bool> = (0..pixels)
            .map(|i| {
                let (x, y) = (i % width as usize, i / width as usize);
                let z = depth(i);
                z > 0.0
                    && [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)].iter().all(|&(dx, dy)| {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        if nx < 0 || ny < 0 || nx >= width as i64 || ny >= height as i64 {
                            return true;
                        }
                        let t = depth(ny as usize * width as usize + nx as usize);
                        t > 0.0 && (t - z).abs() <= threshold * z
                    })
            })
            .collect();
        let distance = distance_to_uncovered(&smooth, width, height);
        let mut magnitudes: Vec<f32> = (0..pixels).filter(|&i| depth(i) > 0.0).map(|i| truth[i].abs()).collect();
        magnitudes.sort_by(f32::total_cmp);
        let median = magnitudes.get(magnitudes.len() / 2).copied().unwrap_or(0.0);

        gpu_mesh.forget_curvature(); // the truth's values, not the estimator's
        for estimator in Estimator::ALL {
            step(&format!("{label}: {}", value_name(estimator)));
            let mut params = base.clone();
            params.enhancement.estimator = estimator;
            let out = renderer.render(&gpu_mesh, &params, &read)?;
            let k = out.curvature.expect("the curvature pass ran");
            let mut bins = vec![(0usize, 0usize); BINS.len()];
            for i in 0..pixels {
                if depth(i) <= 0.0 || truth[i].abs() <= median {
                    continue;
                }
                let right = (k[4 * i + 1] + k[4 * i + 2]) * truth[i] > 0.0;
                for b in bins_of(g[4 * i + 2], distance[i]) {
                    bins[b].0 += 1;
                    bins[b].1 += usize::from(right);
                }
            }
            rows.push(Agreement {
                model: label.clone(),
                triangles: mesh.triangle_count(),
                estimator: value_name(estimator),
                bins,
            });
        }
    }
    Ok(rows)
}

/// The agreement as a markdown table: one row per model and estimator.
pub fn markdown(rows: &[Agreement]) -> String {
    let mut out = String::from("| model | estimator |");
    for b in BINS {
        out += &format!(" {b} |");
    }
    out += "\n|---|---|";
    out += &"---|".repeat(BINS.len());
    out += "\n";
    for r in rows {
        out += &format!("| {} ({} tri) | {} |", r.model, r.triangles, r.estimator);
        for b in 0..BINS.len() {
            out += &match r.share(b) {
                Some(s) => format!(" {:.1} % ({}) |", 100.0 * s, r.bins[b].0),
                None => " - |".to_string(),
            };
        }
        out += "\n";
    }
    out
}

/// The agreement as CSV: model, triangles, estimator, bin, pixels, right, share.
pub fn csv(rows: &[Agreement]) -> String {
    let mut out = String::from("model,triangles,estimator,bin,pixels,right,share\n");
    for r in rows {
        for (b, bin) in BINS.iter().enumerate() {
            let (n, right) = r.bins[b];
            let share = r.share(b).map(|s| format!("{s:.4}")).unwrap_or_default();
            out += &format!("{},{},{},{bin},{n},{right},{share}\n", r.model, r.triangles, r.estimator);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_follow_the_thresholds() {
        assert_eq!(bins_of(0.9, 20.0).collect::<Vec<_>>(), vec![0]);
        assert_eq!(bins_of(0.2, 20.0).collect::<Vec<_>>(), vec![1]);
        assert_eq!(bins_of(0.05, 1.0).collect::<Vec<_>>(), vec![2, 3]);
        assert_eq!(bins_of(0.9, 5.0).collect::<Vec<_>>(), vec![4]);
    }
}
