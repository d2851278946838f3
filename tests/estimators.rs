//! The estimators that claim the surface's curvature (not the depth Hessian) measure it:
//! `divergence` under an orthographic camera (where -div(n_xy) = k1 + k2 exactly), and
//! `shape-operator` under perspective (positions and normals, no depth slope). The truth is
//! the closed form of k1 + k2 (paper's sign: negative convex) of a sphere and a torus, per
//! view unit; each estimator's per-pixel k_u + k_v is divided by the pixel size at the
//! pixel's depth. Medians over interior pixels (the whole r + 1 neighbourhood covered).
//!
//! Mutations these catch: a dropped pixel-size factor or the perspective depth in it, a
//! flipped sign of the divergence or of the shape operator's eigenvalues, positions without
//! the perspective depth scale. (S = A^-1 B instead of B A^-1 is not caught, and need not
//! be: the two are similar matrices, with the same eigenvalues.)

mod common;

use gbshade::params::{Estimator, RenderParams};
use gbshade::scene::{builtin, Camera, Projection};
use gbshade::RenderOutput;
use glam::Vec3;

/// The whole (2r + 3)^2 neighbourhood of (i, j) is covered.
fn interior(out: &RenderOutput, i: u32, j: u32, r: i64) -> bool {
    let g = out.normal_depth.as_ref().unwrap();
    let (w, h) = (out.width as i64, out.height as i64);
    for dj in -r - 1..=r + 1 {
        for di in -r - 1..=r + 1 {
            let (x, y) = (i as i64 + di, j as i64 + dj);
            if x < 0 || y < 0 || x >= w || y >= h || g[4 * (y * w + x) as usize + 3] <= 0.0 {
                return false;
            }
        }
    }
    true
}

/// World position seen at pixel (i, j).
fn world_position(out: &RenderOutput, camera: &Camera, i: u32, j: u32) -> Vec3 {
    let (_, depth) = common::gbuffer_at(out, i, j);
    let p = camera.view_position(i, j, out.width, out.height, depth);
    camera.view.inverse().transform_point3(p)
}

/// Median relative error of the estimate of k1 + k2 per view unit against `truth(world
/// position)`, and how many interior pixels it is over.
fn median_error(out: &RenderOutput, kernel: u32, truth: impl Fn(Vec3) -> f32) -> (f32, usize) {
    let camera = out.camera;
    let mut errors = Vec::new();
    for j in 0..out.height {
        for i in 0..out.width {
            if !interior(out, i, j, kernel as i64 / 2) {
                continue;
            }
            let (_, depth) = common::gbuffer_at(out, i, j);
            let [_, k_u, k_v, _] = common::curvature_at(out, i, j);
            let estimate = (k_u + k_v) / camera.pixel_size(depth, out.height);
            let t = truth(world_position(out, &camera, i, j));
            errors.push(((estimate - t) / t).abs());
        }
    }
    errors.sort_by(f32::total_cmp);
    (errors[errors.len() / 2], errors.len())
}

fn params(estimator: Estimator, projection: Projection, kernel: u32) -> RenderParams {
    let mut params = common::estimator_params(800, 600, kernel);
    params.enhancement.estimator = estimator;
    params.camera.projection = projection;
    params
}

/// k1 + k2 of the torus of radii 1 and 0.4 around z, negative where convex: 1/r for the
/// tube and cos v / rho around the axis, with rho the distance from the axis.
fn torus_sum(p: Vec3) -> f32 {
    let rho = p.truncate().length();
    let cos_v = (rho - 1.0) / 0.4;
    -(1.0 / 0.4 + cos_v / rho)
}

#[test]
fn divergence_is_the_mean_curvature_under_an_orthographic_camera() {
    let mut renderer = common::renderer();
    let cases = [
        ("sphere", builtin::sphere(1.0, 1024, 512), Box::new(|_: Vec3| -2.0f32) as Box<dyn Fn(Vec3) -> f32>),
        ("torus", builtin::torus(1.0, 0.4, 1024, 512), Box::new(torus_sum)),
    ];
    for (name, mesh, truth) in cases {
        let out = common::render(&mut renderer, &mesh, &params(Estimator::Divergence, Projection::Ortho, 3));
        let (median, pixels) = median_error(&out, 3, truth);
        eprintln!("divergence, ortho {name}, kernel 3: median relative error {:.3} % over {pixels} px", median * 100.0);
        assert!(pixels > 50_000, "{name}: only {pixels} interior pixels");
        assert!(median < 0.01, "{name}: median relative error {median}");
    }
    common::finish(renderer);
}

#[test]
fn shape_operator_is_the_mean_curvature_under_perspective() {
    let mut renderer = common::renderer();
    let cases = [
        ("sphere", builtin::sphere(1.0, 1024, 512), Box::new(|_: Vec3| -2.0f32) as Box<dyn Fn(Vec3) -> f32>),
        ("torus", builtin::torus(1.0, 0.4, 1024, 512), Box::new(torus_sum)),
    ];
    for (name, mesh, truth) in cases {
        for kernel in [3, 7] {
            let p = params(Estimator::ShapeOperator, Projection::Perspective, kernel);
            let out = common::render(&mut renderer, &mesh, &p);
            let (median, pixels) = median_error(&out, kernel, &truth);
            eprintln!(
                "shape-operator, perspective {name}, kernel {kernel}: median relative error {:.3} % over {pixels} px",
                median * 100.0
            );
            assert!(pixels > 50_000, "{name}: only {pixels} interior pixels");
            assert!(median < 0.02, "{name}, kernel {kernel}: median relative error {median}");
        }
    }
    common::finish(renderer);
}
