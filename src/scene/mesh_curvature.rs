//! The mesh's own curvature (`--estimator mesh`): k1 + k2 at every vertex from the
//! cotangent Laplacian of the positions (Meyer et al. 2003, with their mixed Voronoi area), in
//! the paper's sign (negative convex), per world unit. The G-buffer interpolates it over
//! each triangle; the mesh_curvature pass averages it over the kernel's footprint on
//! screen and converts it to per pixel like the screen-space estimators.
//!
//! Vertices that share a position (seams where normals or attributes split) are welded for
//! the computation, so a seam is not a boundary. Vertices on a boundary edge (open meshes)
//! get no curvature of their own: the Laplacian there is not the mean curvature. They, and
//! vertices whose triangles have no area, take the mean of their neighbours' values.

use super::camera::{Camera, CameraParams};
use super::mesh::{BoundingSphere, Mesh};
use glam::{DVec3, Vec3};
use std::collections::HashMap;

/// k1 + k2 per vertex of `mesh` (one value per position), negative where convex.
pub fn mean_curvature_sum(mesh: &Mesh) -> Vec<f32> {
    let (weld, welded) = weld(&mesh.positions);
    let positions: Vec<DVec3> = {
        let mut p = vec![DVec3::ZERO; welded];
        for (i, &w) in weld.iter().enumerate() {
            p[w] = mesh.positions[i].as_dvec3();
        }
        p
    };
    // Sum of (cot alpha + cot beta)(x_j - x_i) per welded vertex, its barycentric area,
    // its area-weighted normal, and each edge's triangle count (boundary edges have one).
    let mut laplacian = vec![DVec3::ZERO; welded];
    let mut area = vec![0.0f64; welded];
    let mut edges: Vec<u64> = Vec::with_capacity(mesh.indices.len());
    let mut triangles: Vec<[usize; 3]> = Vec::with_capacity(mesh.indices.len() / 3);
    for tri in mesh.indices.chunks_exact(3) {
        let v = [weld[tri[0] as usize], weld[tri[1] as usize], weld[tri[2] as usize]];
        if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
            continue;
        }
        let p = v.map(|i| positions[i]);
        let double_area = (p[1] - p[0]).cross(p[2] - p[0]).length();
        if double_area <= 0.0 || !double_area.is_finite() {
            continue;
        }
        let cot = [0, 1, 2].map(|a| {
            // The angle at a faces edge (b, c): cot = (u . w) / |u x w|.
            let (u, w) = (p[(a + 1) % 3] - p[a], p[(a + 2) % 3] - p[a]);
            u.dot(w) / double_area
        });
        let obtuse = cot.iter().position(|&c| c < 0.0);
        for corner in 0..3 {
            let (a, b, c) = (corner, (corner + 1) % 3, (corner + 2) % 3);
            laplacian[v[b]] += cot[a] * (p[c] - p[b]);
            laplacian[v[c]] += cot[a] * (p[b] - p[c]);
            // Meyer et al.'s mixed area: the Voronoi cell's share where the triangle is not
            // obtuse, else half the triangle at the obtuse corner and a quarter elsewhere.
            area[v[a]] += match obtuse {
                None => ((p[b] - p[a]).length_squared() * cot[c] + (p[c] - p[a]).length_squared() * cot[b]) / 8.0,
                Some(o) if o == a => double_area / 4.0,
                Some(_) => double_area / 8.0,
            };
            edges.push(((v[b].min(v[c]) as u64) << 32) | v[b].max(v[c]) as u64);
        }
        triangles.push(v);
    }
    // An edge of other than two triangles is on a boundary (or non-manifold).
    edges.sort_unstable();
    let mut on_boundary = vec![false; welded];
    for run in edges.chunk_by(|a, b| a == b) {
        if run.len() != 2 {
            on_boundary[(run[0] >> 32) as usize] = true;
            on_boundary[(run[0] & 0xffff_ffff) as usize] = true;
        }
    }
    // The vertex normals (welded: their mean) give the sign: Laplacian . n = k1 + k2 with
    // outward normals, -2 / R on a sphere.
    let mut normal = vec![DVec3::ZERO; welded];
    for (i, &w) in weld.iter().enumerate() {
        normal[w] += mesh.normals[i].as_dvec3();
    }
    let mut sum: Vec<Option<f64>> = (0..welded)
        .map(|i| {
            let n = normal[i].normalize_or_zero();
            let known = !on_boundary[i] && area[i] > 0.0 && n != DVec3::ZERO;
            known.then(|| laplacian[i].dot(n) / (2.0 * area[i]))
        })
        .collect();
    // Vertices without a value take their neighbours' mean (a few sweeps reach into
    // boundary strips); any left (isolated) are 0.
    for _ in 0..4 {
        if sum.iter().all(Option::is_some) {
            break;
        }
        // (total, count) of the known neighbours of each vertex without a value.
        let mut gathered = vec![(0.0f64, 0u32); welded];
        for t in &triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0]), (t[1], t[0]), (t[2], t[1]), (t[0], t[2])] {
                if let (None, Some(k)) = (sum[a], sum[b]) {
                    gathered[a].0 += k;
                    gathered[a].1 += 1;
                }
            }
        }
        for (i, &(total, count)) in gathered.iter().enumerate() {
            if sum[i].is_none() && count > 0 {
                sum[i] = Some(total / count as f64);
            }
        }
    }
    weld.iter().map(|&w| sum[w].unwrap_or(0.0) as f32).collect()
}

/// `values` (one per vertex of `mesh`) smoothed over about `radius` world units along the
/// surface: repeated averaging with the edge neighbours (seams welded), a random walk
/// whose spread after t sweeps is about the mean edge length times sqrt(t / 2), so
/// t = 2 (radius / mean edge)^2 sweeps (at most `MAX_SWEEPS`). The ground truth of the
/// real-scan comparison (accuracy::scans): the mesh's curvature at the scale a kernel's
/// footprint sees.
pub fn smooth_over(mesh: &Mesh, values: &[f32], radius: f32) -> Vec<f32> {
    let (weld, welded) = weld(&mesh.positions);
    let mut value = vec![0.0f64; welded];
    let mut count = vec![0u32; welded];
    for (i, &w) in weld.iter().enumerate() {
        value[w] += values[i] as f64;
        count[w] += 1;
    }
    for (v, &c) in value.iter_mut().zip(&count) {
        *v /= c.max(1) as f64;
    }
    let mut edges: Vec<(usize, usize)> = Vec::with_capacity(mesh.indices.len());
    let mut length = 0.0f64;
    for tri in mesh.indices.chunks_exact(3) {
        for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
            let (wa, wb) = (weld[a as usize], weld[b as usize]);
            if wa != wb {
                edges.push((wa.min(wb), wa.max(wb)));
                length += (mesh.positions[a as usize] - mesh.positions[b as usize]).length() as f64;
            }
        }
    }
    if edges.is_empty() {
        return values.to_vec();
    }
    let mean_edge = length / edges.len() as f64;
    edges.sort_unstable();
    edges.dedup();
    let sweeps = (2.0 * (radius as f64 / mean_edge).powi(2)).ceil().clamp(0.0, MAX_SWEEPS as f64) as usize;
    let neighbours = Neighbours::of(welded, &edges);
    let mut next = vec![0.0f64; welded];
    for _ in 0..sweeps {
        for (v, out) in next.iter_mut().enumerate() {
            let around = neighbours.of_vertex(v);
            // The vertex itself, then its neighbours in ascending order, over 1 + degree.
            let sum = around.iter().fold(value[v], |s, &u| s + value[u as usize]);
            *out = sum / (1 + around.len()) as f64;
        }
        std::mem::swap(&mut value, &mut next);
    }
    weld.iter().map(|&w| value[w] as f32).collect()
}

/// Each welded vertex's neighbours along the mesh's edges, ascending, in one array
/// (compressed rows): a sweep of `smooth_over` reads them in order, with no per-sweep
/// allocation, and sums each vertex's neighbours in the order an edge list sorted by
/// (lower, higher) index adds them, so the result is that of summing over the edges.
struct Neighbours {
    start: Vec<u32>,
    list: Vec<u32>,
}

impl Neighbours {
    /// From the mesh's distinct edges (a < b), sorted.
    fn of(vertices: usize, edges: &[(usize, usize)]) -> Self {
        let mut start = vec![0u32; vertices + 1];
        for &(a, b) in edges {
            start[a + 1] += 1;
            start[b + 1] += 1;
        }
        for v in 0..vertices {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; edges.len() * 2];
        // In sorted order, vertex v first meets the edges (a, v) with a < v, a ascending,
        // then its own (v, b), b ascending: its row comes out ascending.
        for &(a, b) in edges {
            list[fill[a] as usize] = b as u32;
            fill[a] += 1;
            list[fill[b] as usize] = a as u32;
            fill[b] += 1;
        }
        Neighbours { start, list }
    }

    fn of_vertex(&self, v: usize) -> &[u32] {
        &self.list[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// The radius the mesh's curvature is smoothed over for a render of a mesh with `bounds`
/// by `camera` at `width` x `height`, in world units at the depth of the model's centre:
/// `share` of the derivative kernel's footprint of (kernel / 2 + 1/2) pixels (the
/// estimator decides the share: params::Estimator::mesh_smoothing_share).
pub fn smoothing_radius(
    bounds: &BoundingSphere,
    camera: &CameraParams,
    width: u32,
    height: u32,
    kernel: u32,
    share: f32,
) -> f32 {
    let camera = Camera::framing(bounds, camera, width, height);
    let depth = -camera.view.transform_point3(Vec3::from(bounds.center)).z;
    share * (kernel as f32 / 2.0 + 0.5) * camera.pixel_size(depth, height)
}

/// The most averaging sweeps `smooth_over` runs.
pub const MAX_SWEEPS: usize = 400;

/// Each vertex's index among the distinct positions, and how many there are. Positions
/// closer than a millionth of the bounding box's diagonal are one (a grid of that cell
/// size: procedural seams such as sin(2 pi) != sin(0) differ in their last bits).
fn weld(positions: &[Vec3]) -> (Vec<usize>, usize) {
    let (lo, hi) =
        positions.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let cell = ((hi - lo).length() as f64 * 1e-6).max(f64::MIN_POSITIVE);
    let mut first: HashMap<[i64; 3], usize> = HashMap::with_capacity(positions.len());
    let map = positions
        .iter()
        .map(|p| {
            let key = ((p.as_dvec3() - lo.as_dvec3()) / cell).round().to_array().map(|c| c as i64);
            let next = first.len();
            *first.entry(key).or_insert(next)
        })
        .collect();
    (map, first.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builtin;

    fn median(mut v: Vec<f32>) -> f32 {
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    }

    #[test]
    fn a_sphere_has_minus_two_over_r_everywhere() {
        let mesh = builtin::sphere(2.0, 128, 64);
        let sums = mean_curvature_sum(&mesh);
        let worst = sums.iter().map(|k| (k + 1.0).abs()).fold(0.0f32, f32::max);
        // The poles' fans and the seam are welded; every vertex within 1 % of -2 / R.
        assert!(worst < 0.01, "worst |k1 + k2 + 1| = {worst}");
    }

    #[test]
    fn a_torus_matches_its_closed_form_and_changes_sign_inside() {
        let (major, minor) = (1.0f32, 0.4f32);
        let mesh = builtin::torus(major, minor, 256, 128);
        let sums = mean_curvature_sum(&mesh);
        let errors: Vec<f32> = mesh
            .positions
            .iter()
            .zip(&sums)
            .map(|(p, &k)| {
                let rho = p.truncate().length();
                let truth = -(1.0 / minor + (rho - major) / minor / rho);
                ((k - truth) / truth).abs()
            })
            .collect();
        assert!(median(errors) < 0.01);
        // The inner equator is a saddle with k1 + k2 = -(1/r - 1/(R - r)) = -0.833 < 0, the
        // outer one convex at -(1/r + 1/(R + r)) = -3.21.
        let at = |rho: f32| {
            let i = mesh.positions.iter().position(|p| (p.truncate().length() - rho).abs() < 1e-3 && p.z.abs() < 1e-3);
            sums[i.expect("a vertex on the equator")]
        };
        assert!((at(major - minor) + 0.8333).abs() < 0.02, "{}", at(major - minor));
        assert!((at(major + minor) + 3.2143).abs() < 0.03, "{}", at(major + minor));
    }

    /// A deterministic number in [-1, 1) for the grid point (a, b) and a salt.
    fn jitter(a: i64, b: i64, salt: u64) -> f64 {
        let mut x =
            (a as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (b as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F) ^ salt;
        x ^= x >> 31;
        x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x ^= x >> 29;
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// The builtin torus with every grid vertex moved along the surface by up to `amount`
    /// of a cell in each parameter (seam copies alike, since the move depends on the grid
    /// point): the triangles are no longer symmetric, so the two angles facing an edge
    /// differ (cot alpha != cot beta), which the regular grid hides.
    fn irregular_torus(major: f64, minor: f64, segments: u32, tube: u32, amount: f64) -> Mesh {
        let mut mesh = builtin::torus(major as f32, minor as f32, segments, tube);
        let cell = (std::f64::consts::TAU / segments as f64, std::f64::consts::TAU / tube as f64);
        for (p, n) in mesh.positions.iter_mut().zip(&mut mesh.normals) {
            let q = p.as_dvec3();
            let rho = q.truncate().length();
            let (phi, theta) = (q.y.atan2(q.x), q.z.atan2(rho - major));
            let (a, b) = ((phi / cell.0).round() as i64, (theta / cell.1).round() as i64);
            let (a, b) = (a.rem_euclid(segments as i64), b.rem_euclid(tube as i64));
            let phi = phi + amount * cell.0 * jitter(a, b, 1);
            let theta = theta + amount * cell.1 * jitter(a, b, 2);
            let ring = DVec3::new(phi.cos(), phi.sin(), 0.0);
            let normal = ring * theta.cos() + DVec3::Z * theta.sin();
            *p = (ring * major + normal * minor).as_vec3();
            *n = normal.as_vec3();
        }
        mesh
    }

    #[test]
    fn an_irregular_torus_needs_both_cotangents_of_each_edge() {
        // Each edge's weight is cot alpha + cot beta, one angle from each of its two
        // triangles; on the regular grid the two are nearly equal, so one of them counted
        // twice passes there. Here they differ. The cotangent formula itself is less exact
        // on an irregular mesh, so the jitter is small (a twentieth of a cell). Measured
        // (printed): median relative error 0.71 %, p95 2.25 %; with one directed
        // cotangent per edge (2 cot alpha) 2.5 % and 18.6 %.
        let (major, minor) = (1.0, 0.4);
        let mesh = irregular_torus(major, minor, 192, 96, 0.05);
        let sums = mean_curvature_sum(&mesh);
        let errors: Vec<f32> = mesh
            .positions
            .iter()
            .zip(&sums)
            .map(|(p, &k)| {
                let rho = p.truncate().length() as f64;
                let truth = -(1.0 / minor + (rho - major) / minor / rho);
                ((k as f64 - truth) / truth).abs() as f32
            })
            .collect();
        let mut sorted = errors.clone();
        sorted.sort_by(f32::total_cmp);
        let (median_error, p95) = (median(errors), sorted[sorted.len() * 95 / 100]);
        eprintln!(
            "irregular torus: relative error of k1 + k2: median {:.3} %, p95 {:.3} %",
            median_error * 100.0,
            p95 * 100.0
        );
        assert!(median_error < 0.012 && p95 < 0.04, "median relative error {median_error}, p95 {p95}");
    }

    #[test]
    fn a_plane_is_flat_and_its_boundary_takes_its_neighbours_value() {
        let mesh = builtin::plane(1.0, 16);
        let sums = mean_curvature_sum(&mesh);
        assert!(sums.iter().all(|k| k.abs() < 1e-5), "{sums:?}");
    }

    #[test]
    fn smoothing_keeps_a_constant_and_spreads_a_spike_about_the_radius() {
        let mesh = builtin::plane(1.0, 64);
        let constant = smooth_over(&mesh, &vec![3.0; mesh.positions.len()], 0.2);
        assert!(constant.iter().all(|v| (v - 3.0).abs() < 1e-5));
        let centre = mesh.positions.iter().position(|p| p.truncate().length() < 1e-4).unwrap();
        let mut spike = vec![0.0; mesh.positions.len()];
        spike[centre] = 1.0;
        let spread = smooth_over(&mesh, &spike, 0.1);
        let total: f32 = spread.iter().sum();
        // The mass stays (up to the welded seams) and spreads to about the radius: half of
        // it within 0.15 of the centre, little beyond 0.3.
        let within = |r: f32| -> f32 {
            mesh.positions.iter().zip(&spread).filter(|(p, _)| p.truncate().length() < r).map(|(_, v)| v).sum()
        };
        assert!(within(0.15) > 0.5 * total && within(0.3) > 0.95 * total, "{} {}", within(0.15), within(0.3));
        assert!(spread[centre] < 0.2, "{}", spread[centre]);
    }

    #[test]
    fn smoothing_over_compressed_rows_equals_summing_over_the_edge_list_bit_for_bit() {
        // smooth_over's sweeps read each vertex's neighbours from compressed rows; before,
        // each sweep summed over the sorted edge list (kept here as the reference). The
        // rows must give the same sums, so the real-scan ground truth (accuracy::scans) is
        // unchanged to the bit. Caught (each run): the vertex's own value left out of its
        // sum, a degree off by one (every vertex differs). Not caught, and harmless: a row
        // summed in another order (the f64 sums then differ in bits the f32 result drops).
        fn by_edges(mesh: &Mesh, values: &[f32], radius: f32) -> Vec<f32> {
            let (weld, welded) = weld(&mesh.positions);
            let (mut value, mut count) = (vec![0.0f64; welded], vec![0u32; welded]);
            for (i, &w) in weld.iter().enumerate() {
                value[w] += values[i] as f64;
                count[w] += 1;
            }
            for (v, &c) in value.iter_mut().zip(&count) {
                *v /= c.max(1) as f64;
            }
            let (mut edges, mut length) = (Vec::new(), 0.0f64);
            for tri in mesh.indices.chunks_exact(3) {
                for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                    let (wa, wb) = (weld[a as usize], weld[b as usize]);
                    if wa != wb {
                        edges.push((wa.min(wb), wa.max(wb)));
                        length += (mesh.positions[a as usize] - mesh.positions[b as usize]).length() as f64;
                    }
                }
            }
            let mean_edge = length / edges.len() as f64;
            edges.sort_unstable();
            edges.dedup();
            let sweeps = (2.0 * (radius as f64 / mean_edge).powi(2)).ceil().clamp(0.0, MAX_SWEEPS as f64) as usize;
            for _ in 0..sweeps {
                let mut sum = value.clone();
                let mut n = vec![1.0f64; welded];
                for &(a, b) in &edges {
                    sum[a] += value[b];
                    sum[b] += value[a];
                    n[a] += 1.0;
                    n[b] += 1.0;
                }
                for ((v, s), n) in value.iter_mut().zip(&sum).zip(&n) {
                    *v = s / n;
                }
            }
            weld.iter().map(|&w| value[w] as f32).collect()
        }
        // A torus has seams to weld; the irregular one has uneven degrees.
        for mesh in [builtin::torus(1.0, 0.4, 48, 24), irregular_torus(1.0, 0.4, 40, 20, 0.05)] {
            // Values without the torus's symmetry, so that the order of a sum shows in its bits.
            let values: Vec<f32> = (0..mesh.positions.len() as u32)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 8) as f32 / 16_777_216.0)
                .collect();
            for radius in [0.05, 0.3] {
                let (rows, edges) = (smooth_over(&mesh, &values, radius), by_edges(&mesh, &values, radius));
                let differ = rows.iter().zip(&edges).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
                assert_eq!(differ, 0, "radius {radius}: {differ} of {} vertices differ", rows.len());
            }
        }
    }

    #[test]
    fn flipped_normals_flip_the_sign() {
        let mut mesh = builtin::sphere(1.0, 64, 32);
        for n in &mut mesh.normals {
            *n = -*n;
        }
        let sums = mean_curvature_sum(&mesh);
        assert!(sums.iter().all(|&k| (k - 2.0).abs() < 0.02));
    }
}
