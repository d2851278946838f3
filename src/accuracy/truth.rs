//! Per-pixel ground truth: the camera's ray through each pixel centre (the renderer's own
//! camera and pixel-centre convention, `Camera::pixel_ray`) meets the analytic surface;
//! there the implicit function's gradient and Hessian give the principal curvatures, their
//! sum, the view-space normal and, under an orthographic camera, the Hessian of the
//! view-space height field z(x, y) that the depth-slope estimators measure. A distance
//! transform of the coverage gives each pixel's distance to the silhouette.
//!
//! Curvature convention (SPEC section 2): view-centred, convex toward the camera negative.
//! With the outward gradient g of F and the shape operator S = P Hess(F) P / |g| on the
//! tangent plane (P = I - n n^T), whose eigenvalues are +1/R on a sphere, the principal
//! curvatures are the eigenvalues of -S, and their sum is -(tr Hess F - n^T Hess F n) / |g|
//! (Goldman 2005, "Curvature formulas for implicit curves and surfaces").

use super::scenes::Surface;
use crate::scene::{Camera, Projection};
use glam::{DMat3, DVec3};

/// The truth of one image.
#[derive(Clone, Debug, Default)]
pub struct Truth {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The analytic surface is hit, front facing, inside its domain.
    pub covered: Vec<bool>,
    /// The view-space unit normal's z.
    pub nz: Vec<f32>,
    /// Linear depth (view units in front of the eye).
    pub depth: Vec<f32>,
    /// Principal curvatures k1 <= k2 per view unit (convex negative).
    pub k1: Vec<f32>,
    /// The larger principal curvature.
    pub k2: Vec<f32>,
    /// Eigenvalues (ascending) of the Hessian of the view-space height field z(x, y) per
    /// view unit, under an orthographic camera (NaN under perspective).
    pub depth_hessian: Vec<[f32; 2]>,
    /// Euclidean distance in pixels to the nearest pixel not covered (pixels outside the
    /// image count as not covered).
    pub distance: Vec<f32>,
}

impl Truth {
    /// k1 + k2 at pixel `i` (row-major index).
    pub fn sum(&self, i: usize) -> f32 {
        self.k1[i] + self.k2[i]
    }
}

/// What the surface is at one point, seen from a view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointTruth {
    /// View-space unit normal.
    pub normal: DVec3,
    /// Principal curvatures, ascending, convex negative.
    pub k: [f64; 2],
    /// Eigenvalues (ascending) of the Hessian of the view-space height field z(x, y).
    pub depth_hessian: [f64; 2],
}

/// Eigenvalues (ascending) of the symmetric 2x2 matrix [[a, b], [b, d]].
pub fn eigen2(a: f64, b: f64, d: f64) -> [f64; 2] {
    let m = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    [m - r, m + r]
}

/// The truth at a surface point `p` (model coordinates) seen through `rotation` (the
/// view matrix's rotation, model to view).
pub fn at_point(surface: &Surface, p: DVec3, rotation: DMat3) -> PointTruth {
    let f = surface.implicit(p);
    let g = rotation * f.gradient;
    let h = rotation * f.hessian * rotation.transpose();
    let len = g.length();
    let n = g / len;
    let (t1, t2) = n.any_orthonormal_pair();
    let s = |a: DVec3, b: DVec3| a.dot(h * b) / len;
    let [s1, s2] = eigen2(s(t1, t1), s(t1, t2), s(t2, t2));
    // The curvatures are the eigenvalues of -S: the largest of S gives the smallest.
    let k = [-s2, -s1];
    // z = z(x, y) on F(x, y, z) = 0: z_i = -g_i / g_z and
    // z_ij = -(H_ij + H_iz z_j + H_jz z_i + H_zz z_i z_j) / g_z.
    let zi = [-g.x / g.z, -g.y / g.z];
    let hm = |i: usize, j: usize| h.col(j)[i];
    let zij = |i: usize, j: usize| -(hm(i, j) + hm(i, 2) * zi[j] + hm(j, 2) * zi[i] + hm(2, 2) * zi[i] * zi[j]) / g.z;
    PointTruth { normal: n, k, depth_hessian: eigen2(zij(0, 0), zij(0, 1), zij(1, 1)) }
}

/// The first front-facing point where the ray `origin + t dir` (model coordinates, t > 0)
/// meets the surface inside its domain, or None (background, or a hit on a part the
/// analytic surface does not describe, such as a cylinder's cap).
pub fn intersect(surface: &Surface, origin: DVec3, dir: DVec3) -> Option<DVec3> {
    let (centre, radius) = surface.bound();
    // Clip the ray to the bounding sphere (a little larger, for rounding).
    let radius = radius * 1.001;
    let oc = origin - centre;
    let b = oc.dot(dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc <= 0.0 {
        return None;
    }
    let (mut t, t_end) = ((-b - disc.sqrt()).max(0.0), -b + disc.sqrt());
    let max_step = surface.feature_size() * 0.25;
    let min_step = surface.feature_size() * 1e-4;
    let value = |t: f64| surface.implicit(origin + dir * t);
    let mut here = value(t);
    while t < t_end {
        // Half the first-order distance |F| / |grad F|, within [min_step, max_step].
        let step = (0.5 * here.value.abs() / here.gradient.length().max(1e-12)).clamp(min_step, max_step);
        let t_next = (t + step).min(t_end);
        let next = value(t_next);
        if next.value.signum() != here.value.signum() || next.value == 0.0 {
            let (mut lo, mut hi) = (t, t_next);
            let sign_lo = here.value.signum();
            // From a bracket of at most max_step to below 1e-12 of it.
            for _ in 0..42 {
                let mid = 0.5 * (lo + hi);
                if value(mid).value.signum() == sign_lo {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let p = origin + dir * (0.5 * (lo + hi));
            let front = surface.implicit(p).gradient.dot(dir) < 0.0;
            return (front && surface.in_domain(p)).then_some(p);
        }
        t = t_next;
        here = next;
    }
    None
}

/// The truth of every pixel of a `width` x `height` image of `surface` through `camera`.
pub fn image(surface: &Surface, camera: &Camera, width: u32, height: u32) -> Truth {
    let n = (width * height) as usize;
    let mut truth = Truth {
        width,
        height,
        covered: vec![false; n],
        nz: vec![0.0; n],
        depth: vec![0.0; n],
        k1: vec![0.0; n],
        k2: vec![0.0; n],
        depth_hessian: vec![[f32::NAN; 2]; n],
        distance: vec![0.0; n],
    };
    let view = camera.view.as_dmat4();
    let to_model = view.inverse();
    let rotation = DMat3::from_mat4(view);
    let ortho = camera.projection == Projection::Ortho;
    // One pixel, where covered: (n_z, depth, k1, k2, depth Hessian).
    type Hit = (f32, f32, f32, f32, [f32; 2]);
    let pixel = |i: u32, j: u32| -> Option<Hit> {
        let (o, d) = camera.pixel_ray(i as f64 + 0.5, j as f64 + 0.5, width, height);
        let origin = to_model.transform_point3(o);
        let dir = to_model.transform_vector3(d).normalize();
        let p = intersect(surface, origin, dir)?;
        let at = at_point(surface, p, rotation);
        let dh = if ortho { at.depth_hessian.map(|v| v as f32) } else { [f32::NAN; 2] };
        Some((at.normal.z as f32, -view.transform_point3(p).z as f32, at.k[0] as f32, at.k[1] as f32, dh))
    };
    // Rows split between (at most) two threads: the machines this runs on are shared.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(2) as u32;
    let rows_per = height.div_ceil(threads);
    let results: Vec<Vec<Option<Hit>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let pixel = &pixel;
                scope.spawn(move || {
                    let rows = t * rows_per..((t + 1) * rows_per).min(height);
                    rows.flat_map(|j| (0..width).map(move |i| pixel(i, j))).collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("the truth threads do not panic")).collect()
    });
    for (k, result) in results.into_iter().flatten().enumerate() {
        if let Some((nz, depth, k1, k2, dh)) = result {
            truth.covered[k] = true;
            truth.nz[k] = nz;
            truth.depth[k] = depth;
            truth.k1[k] = k1;
            truth.k2[k] = k2;
            truth.depth_hessian[k] = dh;
        }
    }
    truth.distance = distance_to_uncovered(&truth.covered, width, height);
    truth
}

/// Exact Euclidean distance (pixels) from each pixel to the nearest pixel where `covered`
/// is false, the image's outside counting as not covered; 0 on uncovered pixels.
/// Felzenszwalb and Huttenlocher's separable squared distance transform.
pub fn distance_to_uncovered(covered: &[bool], width: u32, height: u32) -> Vec<f32> {
    let (w, h) = (width as usize, height as usize);
    // Padded by one pixel of "uncovered" on every side.
    let (pw, ph) = (w + 2, h + 2);
    // Far above any squared distance in an image, small enough that sums keep precision.
    let big = 1e12f64;
    let mut grid = vec![big; pw * ph];
    for y in 0..ph {
        for x in 0..pw {
            let inside = x >= 1 && y >= 1 && x <= w && y <= h && covered[(y - 1) * w + (x - 1)];
            if !inside {
                grid[y * pw + x] = 0.0;
            }
        }
    }
    let mut line = vec![0.0; pw.max(ph)];
    let mut out = vec![0.0; pw.max(ph)];
    for x in 0..pw {
        for y in 0..ph {
            line[y] = grid[y * pw + x];
        }
        squared_1d(&line[..ph], &mut out[..ph]);
        for y in 0..ph {
            grid[y * pw + x] = out[y];
        }
    }
    for y in 0..ph {
        line[..pw].copy_from_slice(&grid[y * pw..(y + 1) * pw]);
        squared_1d(&line[..pw], &mut out[..pw]);
        grid[y * pw..(y + 1) * pw].copy_from_slice(&out[..pw]);
    }
    let mut distance = vec![0.0f32; w * h];
    for y in 0..h {
        for x in 0..w {
            distance[y * w + x] = grid[(y + 1) * pw + x + 1].sqrt() as f32;
        }
    }
    distance
}

/// The 1D squared distance transform of `f` (the lower envelope of parabolas).
fn squared_1d(f: &[f64], d: &mut [f64]) {
    let n = f.len();
    let mut v = vec![0usize; n];
    let mut z = vec![0.0f64; n + 1];
    let mut k = 0usize;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    let sq = |q: usize| (q * q) as f64;
    let cross = |q: usize, p: usize| ((f[q] + sq(q)) - (f[p] + sq(p))) / (2.0 * (q as f64 - p as f64));
    for q in 1..n {
        let mut s = cross(q, v[k]);
        while s <= z[k] {
            k -= 1;
            s = cross(q, v[k]);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *out = (q as f64 - p as f64).powi(2) + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::super::scenes;
    use super::*;
    use crate::scene::{BoundingSphere, CameraParams};

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn known_curvatures_of_the_sphere_cylinder_and_torus() {
        let id = DMat3::IDENTITY;
        let s = at_point(&Surface::Sphere { r: 2.0 }, DVec3::new(0.0, 0.0, 2.0), id);
        assert!(close(s.k[0], -0.5, 1e-12) && close(s.k[1], -0.5, 1e-12), "{s:?}");
        assert!(close(s.depth_hessian[0], -0.5, 1e-12) && close(s.depth_hessian[1], -0.5, 1e-12));
        // Off centre, the depth Hessian's eigenvalues are -R^2/h^3 and -1/h (SPEC section 2).
        let (x, r) = (1.2f64, 2.0f64);
        let h = (r * r - x * x).sqrt();
        let s = at_point(&Surface::Sphere { r }, DVec3::new(x, 0.0, h), id);
        assert!(close(s.depth_hessian[0], -r * r / h.powi(3), 1e-12) && close(s.depth_hessian[1], -1.0 / h, 1e-12));
        assert!(close(s.k[0], -0.5, 1e-12) && close(s.k[1], -0.5, 1e-12));
        let c = at_point(&Surface::Cylinder { r: 0.5, height: 3.0 }, DVec3::new(0.3, 0.2, 0.4), id);
        assert!(close(c.k[0], -2.0, 1e-12) && c.k[1].abs() < 1e-12, "{c:?}");
        let (major, minor) = (1.0, 0.4);
        let torus = Surface::Torus { major, minor };
        let outer = at_point(&torus, DVec3::new(major + minor, 0.0, 0.0), id);
        assert!(close(outer.k[0], -1.0 / minor, 1e-9) && close(outer.k[1], -1.0 / (major + minor), 1e-9));
        let inner = at_point(&torus, DVec3::new(major - minor, 0.0, 0.0), id);
        assert!(close(inner.k[0], -1.0 / minor, 1e-9) && close(inner.k[1], 1.0 / (major - minor), 1e-9), "{inner:?}");
        let top = at_point(&torus, DVec3::new(0.0, major, minor), id);
        assert!(close(top.k[0], -1.0 / minor, 1e-9) && top.k[1].abs() < 1e-9, "{top:?}");
    }

    #[test]
    fn sums_match_goldmans_mean_curvature_formula() {
        // Goldman's H = (g^T Hess g - |g|^2 tr Hess) / (2 |g|^3) is -1/R on a sphere with
        // the outward gradient: the same sign as ours, so k1 + k2 = 2 H.
        for scene in scenes::all() {
            let s = scene.surface;
            let (_, r) = s.bound();
            for dir in [DVec3::new(0.2, 0.3, 1.0), DVec3::new(-0.5, 0.1, 0.6)] {
                let Some(p) = intersect(&s, dir.normalize() * r * 3.0, -dir.normalize()) else { continue };
                let f = s.implicit(p);
                let g = f.gradient;
                let goldman = (g.dot(f.hessian * g)
                    - g.length_squared() * (f.hessian.col(0).x + f.hessian.col(1).y + f.hessian.col(2).z))
                    / (2.0 * g.length().powi(3));
                let t = at_point(&s, p, DMat3::IDENTITY);
                assert!(
                    close(t.k[0] + t.k[1], 2.0 * goldman, 1e-9),
                    "{}: {} vs {}",
                    scene.name,
                    t.k[0] + t.k[1],
                    2.0 * goldman
                );
            }
        }
    }

    /// The ray caster, the depth Hessian formula and the curvature sum against finite
    /// differences of the ray-cast depth and normal field of the same surface, under an
    /// orthographic camera from an oblique view.
    #[test]
    fn depth_hessian_and_curvature_sum_match_finite_differences_of_the_ray_cast_surface() {
        for scene in scenes::all() {
            let s = scene.surface;
            let (_, r) = s.bound();
            let bounds = BoundingSphere::new([0.0; 3], r as f32);
            let params = CameraParams { projection: Projection::Ortho, yaw: 20.0, pitch: 15.0, ..Default::default() };
            let (w, h) = (200, 200);
            let camera = Camera::framing(&bounds, &params, w, h);
            let view = camera.view.as_dmat4();
            let to_model = view.inverse();
            let rotation = DMat3::from_mat4(view);
            // Depth z(x, y) and normal at view (x, y) from a ray along -z.
            let cast = |x: f64, y: f64| {
                let origin = to_model.transform_point3(DVec3::new(x, y, 0.0));
                let dir = to_model.transform_vector3(DVec3::NEG_Z).normalize();
                intersect(&s, origin, dir).map(|p| (view.transform_point3(p).z, at_point(&s, p, rotation).normal))
            };
            let mut checked = 0;
            for (px, py) in [(100.5, 100.5), (80.5, 120.5), (120.5, 70.5), (60.5, 60.5)] {
                let (o, _) = camera.pixel_ray(px, py, w, h);
                let Some((z0, n0)) = cast(o.x, o.y) else { continue };
                if n0.z < 0.4 {
                    continue;
                }
                let e = 1e-4 * r;
                let mut z = [[0.0; 3]; 3];
                let mut n = [[DVec3::ZERO; 3]; 3];
                let mut ok = true;
                for (a, dx) in [-e, 0.0, e].into_iter().enumerate() {
                    for (b, dy) in [-e, 0.0, e].into_iter().enumerate() {
                        match cast(o.x + dx, o.y + dy) {
                            Some((zz, nn))
                                if s.in_domain(to_model.transform_point3(DVec3::new(o.x + dx, o.y + dy, zz))) =>
                            {
                                z[a][b] = zz;
                                n[a][b] = nn;
                            }
                            _ => ok = false,
                        }
                    }
                }
                if !ok {
                    continue;
                }
                let zxx = (z[2][1] - 2.0 * z[1][1] + z[0][1]) / (e * e);
                let zyy = (z[1][2] - 2.0 * z[1][1] + z[1][0]) / (e * e);
                let zxy = (z[2][2] - z[2][0] - z[0][2] + z[0][0]) / (4.0 * e * e);
                let fd = eigen2(zxx, zxy, zyy);
                let p = to_model.transform_point3(DVec3::new(o.x, o.y, z0));
                let t = at_point(&s, p, rotation);
                let scale = t.depth_hessian[0].abs().max(t.depth_hessian[1].abs());
                for k in 0..2 {
                    assert!(
                        (fd[k] - t.depth_hessian[k]).abs() < 1e-3 * scale,
                        "{}: depth Hessian {fd:?} vs {:?}",
                        scene.name,
                        t.depth_hessian
                    );
                }
                // Orthographic: k1 + k2 = -div(n_xy) over view (x, y).
                let div = (n[2][1].x - n[0][1].x) / (2.0 * e) + (n[1][2].y - n[1][0].y) / (2.0 * e);
                let sum = t.k[0] + t.k[1];
                assert!(
                    (-div - sum).abs() < 1e-4 * t.k[0].abs().max(t.k[1].abs()),
                    "{}: -div n = {} vs {sum}",
                    scene.name,
                    -div
                );
                checked += 1;
            }
            assert!(checked >= 2, "{}: only {checked} points", scene.name);
        }
    }

    #[test]
    fn orthographic_sphere_image_covers_the_disc_with_radial_normals() {
        let s = Surface::Sphere { r: 1.0 };
        let bounds = BoundingSphere::new([0.0; 3], 1.0);
        let params = CameraParams { projection: Projection::Ortho, ..Default::default() };
        let camera = Camera::framing(&bounds, &params, 64, 48);
        let t = image(&s, &camera, 64, 48);
        let px = camera.view_units_per_pixel.unwrap() as f64;
        for j in 0..48 {
            for i in 0..64 {
                let (x, y) = ((i as f64 + 0.5 - 32.0) * px, (24.0 - j as f64 - 0.5) * px);
                let k = (j * 64 + i) as usize;
                let inside = x * x + y * y < 1.0;
                assert_eq!(t.covered[k], inside, "pixel ({i}, {j})");
                if inside {
                    assert!((t.nz[k] as f64 - (1.0 - x * x - y * y).sqrt()).abs() < 1e-5);
                    assert!((t.sum(k) + 2.0).abs() < 1e-5);
                    // Rows grow downward: the top rows see +y.
                    if j < 24 {
                        assert!(y > 0.0);
                    }
                }
            }
        }
        // The centre is about one radius (in pixels) from the silhouette.
        let centre = t.distance[(24 * 64 + 32) as usize] as f64;
        assert!((centre - 1.0 / px).abs() < 1.5, "{centre} vs {}", 1.0 / px);
    }

    #[test]
    fn distance_transform_is_exact_on_a_small_mask() {
        // A 7 x 5 block of coverage inside a 9 x 7 image.
        let (w, h) = (9u32, 7u32);
        let covered: Vec<bool> = (0..w * h).map(|k| (1..8).contains(&(k % w)) && (1..6).contains(&(k / w))).collect();
        let d = distance_to_uncovered(&covered, w, h);
        for k in 0..(w * h) as usize {
            let (x, y) = ((k as u32 % w) as f32, (k as u32 / w) as f32);
            let brute = if covered[k] {
                (-1..=w as i32)
                    .flat_map(|xx| (-1..=h as i32).map(move |yy| (xx, yy)))
                    .filter(|&(xx, yy)| {
                        xx < 0
                            || yy < 0
                            || xx >= w as i32
                            || yy >= h as i32
                            || !covered[(yy as u32 * w + xx as u32) as usize]
                    })
                    .map(|(xx, yy)| ((xx as f32 - x).powi(2) + (yy as f32 - y).powi(2)).sqrt())
                    .fold(f32::INFINITY, f32::min)
            } else {
                0.0
            };
            assert!((d[k] - brute).abs() < 1e-5, "pixel {k}: {} vs {brute}", d[k]);
        }
    }
}
