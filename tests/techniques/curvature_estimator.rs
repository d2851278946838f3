//! The curvature pass computes what it claims: the Hessian of the view-space depth field
//! h(x, y) (D = grad h), per pixel. Orthographic cameras of pixel size s convert it to view
//! units (divide by s). Compared against closed forms on a sphere, a cylinder and a torus,
//! viewed along -z, on the unenhanced normals (n' = n).
//!
//! Meshes are tessellated finely (sub-pixel triangles) so the interpolated normals' ripple
//! (see gbuffer_sphere.rs for the bound) stays well below the tolerances.

use crate::common;

use gbshade::scene::builtin;
use glam::Vec2;

const SIZE: u32 = 256;
const TORUS_SIZE: u32 = 512;

/// Eigenvalues (ascending) of the Hessian of h = sqrt(R^2 - x^2 - y^2): the radial one
/// -R^2 / h^3 and the tangential one -1 / h.
fn sphere_eigenvalues(r: f32, xy: Vec2) -> (f32, f32) {
    let h = (r * r - xy.length_squared()).sqrt();
    (-r * r / h.powi(3), -1.0 / h)
}

#[test]
fn sphere_principal_curvatures_match_the_depth_hessian_at_kernels_3_5_7() {
    let mut renderer = common::renderer();
    let mesh = builtin::sphere(1.0, 1024, 512);
    for kernel in [3, 5, 7] {
        let out = common::render(&mut renderer, &mesh, &common::estimator_params(SIZE, SIZE, kernel));
        let s = out.camera.view_units_per_pixel.unwrap();
        let (mut worst, mut checked) = (0.0f32, 0);
        for j in 0..SIZE {
            for i in 0..SIZE {
                let xy = common::ortho_pixel_xy(&out, i, j);
                let [k, k_u, k_v, w] = common::curvature_at(&out, i, j);
                let r2 = xy.length_squared();
                if r2 >= 1.0 {
                    continue;
                }
                let nz = (1.0 - r2).sqrt();
                // Every covered pixel at least r pixels inside the silhouette is convex.
                if (1.0 - r2.sqrt()) / s > kernel as f32 {
                    assert!(k < 0.0 && k_u + k_v < 0.0, "kernel {kernel}, pixel ({i}, {j}): k = {k}, not convex");
                }
                if nz < 0.5 {
                    continue;
                }
                assert_eq!(w, 1.0, "no discontinuity inside the disc");
                let (a, b) = sphere_eigenvalues(1.0, xy);
                let (e_u, e_v) = (k_u / s, k_v / s);
                let error = ((e_u - a) / a).abs().max(((e_v - b) / b).abs());
                assert!(
                    error < 0.02,
                    "kernel {kernel}, pixel ({i}, {j}): (k_u, k_v) = ({e_u}, {e_v}) per unit, analytic ({a}, {b})"
                );
                worst = worst.max(error);
                checked += 1;
            }
        }
        assert!(checked > 25_000, "only {checked} pixels");
        eprintln!("sphere, kernel {kernel}: worst relative error {:.3} % over {checked} pixels", worst * 100.0);
    }
    common::finish(renderer);
}

#[test]
fn cylinder_has_one_flat_direction_along_its_axis() {
    let mut renderer = common::renderer();
    let mesh = builtin::cylinder(1.0, 3.0, 2048);
    // The cylinder's bounding sphere (radius 1.8) makes pixels larger than the sphere's;
    // a larger image keeps the filter's footprint, relative to the radius, comparable.
    let size = 384;
    let out = common::render(&mut renderer, &mesh, &common::estimator_params(size, size, 5));
    let s = out.camera.view_units_per_pixel.unwrap();
    let (mut worst_curved, mut worst_flat, mut worst_angle, mut checked) = (0.0f32, 0.0f32, 0.0f32, 0);
    for j in 0..size {
        for i in 0..size {
            let xy = common::ortho_pixel_xy(&out, i, j);
            let [_, k_u, k_v, w] = common::curvature_at(&out, i, j);
            // Inside the side wall, away from its ends, with n_z >= 0.5.
            if xy.x.abs() > 0.866 || xy.y.abs() > 1.5 - 8.0 * s || w < 1.0 {
                continue;
            }
            let h = (1.0 - xy.x * xy.x).sqrt();
            let across = -1.0 / h.powi(3); // h_xx of h = sqrt(1 - x^2); h_yy = 0
            let (e_u, e_v) = (k_u / s, k_v / s);
            worst_curved = worst_curved.max(((e_u - across) / across).abs());
            worst_flat = worst_flat.max((e_v / across).abs());
            // k_u runs across the axis, so the flat direction (perpendicular) runs along y.
            let u = common::direction_at(&out, i, j);
            worst_angle = worst_angle.max(u.x.abs().min(1.0).acos().to_degrees());
            checked += 1;
        }
    }
    eprintln!(
        "cylinder: curved {:.3} %, flat {:.4} of the curved, direction {:.3} degrees, {checked} pixels",
        worst_curved * 100.0,
        worst_flat,
        worst_angle
    );
    assert!(checked > 15_000, "only {checked} pixels");
    assert!(worst_curved < 0.02, "curved eigenvalue off by {worst_curved}");
    assert!(worst_flat < 0.01, "flat eigenvalue is {worst_flat} of the curved one");
    assert!(worst_angle < 1.0, "principal direction off the axis by {worst_angle} degrees");
    common::finish(renderer);
}

#[test]
fn torus_is_convex_outside_and_a_saddle_inside() {
    let (major, minor) = (1.0f32, 0.4f32);
    let mut renderer = common::renderer();
    let mesh = builtin::torus(major, minor, 2048, 512);
    let size = TORUS_SIZE;
    let out = common::render(&mut renderer, &mesh, &common::estimator_params(size, size, 5));
    let s = out.camera.view_units_per_pixel.unwrap();
    let (mut convex, mut saddle, mut worst) = (0, 0, 0.0f32);
    for j in 0..size {
        for i in 0..size {
            let xy = common::ortho_pixel_xy(&out, i, j);
            let rho = xy.length();
            let t = rho - major;
            let h2 = minor * minor - t * t;
            if h2 <= 0.0 {
                continue;
            }
            let h = h2.sqrt();
            if h / minor < 0.5 {
                continue; // n_z >= 0.5 only
            }
            // h = sqrt(r^2 - (rho - R)^2): radial h_rr = -r^2 / h^3, tangential h_r / rho.
            let radial = -minor * minor / h.powi(3);
            let tangential = -t / (h * rho);
            let (a, b) = if radial < tangential { (radial, tangential) } else { (tangential, radial) };
            let [_, k_u, k_v, _] = common::curvature_at(&out, i, j);
            let (e_u, e_v) = (k_u / s, k_v / s);
            // Tolerance: 3 % of the larger eigenvalue's magnitude for both. The filter's
            // truncation error grows with (footprint / tube radius)^2, and the tube
            // (radius 0.4) bends 2.5 times faster than the unit sphere; measured 2.1 %.
            let scale = a.abs().max(b.abs());
            let error = ((e_u - a).abs().max((e_v - b).abs())) / scale;
            assert!(error < 0.03, "pixel ({i}, {j}) at rho {rho}: ({e_u}, {e_v}), analytic ({a}, {b})");
            worst = worst.max(error);
            // The classification, where the closed form is clear of zero by the tolerance.
            if b < -0.02 * scale {
                assert!(e_u < 0.0 && e_v < 0.0, "pixel ({i}, {j}) should be convex");
                convex += 1;
            } else if b > 0.02 * scale {
                assert!(e_u < 0.0 && e_v > 0.0, "pixel ({i}, {j}) should be a saddle");
                saddle += 1;
            }
        }
    }
    eprintln!(
        "torus: worst error {:.3} % of the larger eigenvalue; {convex} convex, {saddle} saddle pixels",
        worst * 100.0
    );
    assert!(convex > 5000 && saddle > 3000, "{convex} convex, {saddle} saddle");
    common::finish(renderer);
}
