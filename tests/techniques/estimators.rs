//! The estimators that claim the surface's curvature (not the depth Hessian) measure it:
//! `divergence` under an orthographic camera (where -div(n_xy) = k1 + k2 exactly), and
//! `shape-operator` under perspective (positions and normals, no depth slope). The truth is
//! the closed form of k1 + k2 (paper's sign: negative convex) of a sphere and a torus, per
//! view unit; each estimator's per-pixel k_u + k_v is divided by the pixel size at the
//! pixel's depth. Medians over interior pixels (the whole r + 1 neighbourhood covered).
//!
//! The mesh estimator (the mesh's own curvature through the G-buffer) is held to the same
//! closed forms, and up to the silhouette, where the depth slope's Hessian loses the sign.
//!
//! Mutations these catch: a dropped pixel-size factor or the perspective depth in it, a
//! flipped sign of the divergence or of the shape operator's eigenvalues, positions without
//! the perspective depth scale. (S = A^-1 B instead of B A^-1 is not caught, and need not
//! be: the two are similar matrices, with the same eigenvalues.) And where the estimators
//! are meant to differ from the interior, at the rim (each tried): divergence held to
//! --nz-min like the slope estimators (`differentiable` without its divergence exemption:
//! every pixel with n_z < nz-min gets k = 0, sign right on 0 %); blend's attenuation mixed
//! the wrong way (`mix(h.k.w, 1.0, b)`: k off by 0.13 where the mesh's curvature takes
//! over). tests/accuracy.rs holds shape-operator's k_u and k_v each.

use crate::common;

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

/// Sign agreement with `truth` on covered pixels within `band` pixels of a silhouette
/// (some pixel of the (2 band + 1)^2 neighbourhood uncovered), and how many.
fn rim_sign_agreement(out: &RenderOutput, band: i64, truth: impl Fn(Vec3) -> f32) -> (f32, usize) {
    let camera = out.camera;
    let (mut right, mut count) = (0usize, 0usize);
    for j in 0..out.height {
        for i in 0..out.width {
            let (_, depth) = common::gbuffer_at(out, i, j);
            if depth <= 0.0 || interior(out, i, j, band - 1) {
                continue;
            }
            let [_, k_u, k_v, _] = common::curvature_at(out, i, j);
            let t = truth(world_position(out, &camera, i, j));
            count += 1;
            right += usize::from((k_u + k_v) * t > 0.0);
        }
    }
    (right as f32 / count.max(1) as f32, count)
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

#[test]
fn the_mesh_estimator_is_the_mean_curvature_up_to_the_silhouette() {
    let mut renderer = common::renderer();
    let cases = [
        ("sphere", builtin::sphere(1.0, 512, 256), Box::new(|_: Vec3| -2.0f32) as Box<dyn Fn(Vec3) -> f32>),
        ("torus", builtin::torus(1.0, 0.4, 512, 256), Box::new(torus_sum)),
    ];
    for (name, mesh, truth) in cases {
        for projection in [Projection::Ortho, Projection::Perspective] {
            let out = common::render(&mut renderer, &mesh, &params(Estimator::Mesh, projection, 5));
            let (median, pixels) = median_error(&out, 5, &truth);
            let (rim, rim_pixels) = rim_sign_agreement(&out, 2, &truth);
            eprintln!(
                "mesh, {projection:?} {name}, kernel 5: median relative error {:.3} % over {pixels} px; sign right on {:.2} % of {rim_pixels} px within 2 px of a silhouette",
                median * 100.0,
                rim * 100.0
            );
            assert!(median < 0.01, "{name}, {projection:?}: median relative error {median}");
            assert!(rim > 0.999, "{name}, {projection:?}: sign right on {rim} of the rim");
            // The G-buffer's channel is read back: the interpolated per-vertex value.
            let raw = out.mesh_curvature.as_ref().expect("the mesh's curvature read back");
            let (i, j) = (out.width / 2, out.height / 2);
            let centre = raw[(j * out.width + i) as usize];
            if name == "sphere" {
                assert!((centre + 2.0).abs() < 0.02, "{name}: {centre}");
            }
        }
    }
    common::finish(renderer);
}

#[test]
fn near_the_silhouette_the_position_and_mesh_estimators_keep_the_sign_the_depth_slope_loses() {
    // A torus seen from 60 degrees above its plane (orthographic, kernel 5), pixels within
    // 2 px of a silhouette, against the sign of k1 + k2. Measured: hessian 93.3 %,
    // divergence 99.1 %, shape-operator and mesh 100 %.
    let mut renderer = common::renderer();
    let mesh = builtin::torus(1.0, 0.4, 512, 256);
    let mut shares = Vec::new();
    for estimator in [Estimator::Hessian, Estimator::ShapeOperator, Estimator::Mesh] {
        let mut p = params(estimator, Projection::Ortho, 5);
        p.camera.pitch = 60.0;
        let out = common::render(&mut renderer, &mesh, &p);
        let (rim, pixels) = rim_sign_agreement(&out, 2, torus_sum);
        eprintln!("{estimator:?}: sign right on {:.2} % of {pixels} px within 2 px of a silhouette", rim * 100.0);
        assert!(pixels > 3000, "{estimator:?}: {pixels} rim pixels");
        shares.push(rim);
    }
    assert!(shares[0] < 0.97 && shares[1] > 0.999 && shares[2] > 0.999, "{shares:?}");
    common::finish(renderer);
}

#[test]
fn blend_is_the_hessian_facing_the_camera_and_the_mesh_at_the_rim() {
    // The tilted torus again: where n'_z >= 0.5 and the filter stays on the surface (w = 1)
    // blend's k_u and k_v are hessian's exactly; within 2 px of a silhouette its sign is
    // right where hessian's is not (measured 100 % against hessian's 93.3 %).
    let mut renderer = common::renderer();
    let mesh = builtin::torus(1.0, 0.4, 512, 256);
    let render = |renderer: &mut gbshade::Renderer, estimator| {
        let mut p = params(estimator, Projection::Ortho, 5);
        p.camera.pitch = 60.0;
        common::render(renderer, &mesh, &p)
    };
    let (hessian, blend) = (render(&mut renderer, Estimator::Hessian), render(&mut renderer, Estimator::Blend));
    let mut facing = 0;
    for j in 0..blend.height {
        for i in 0..blend.width {
            let (n, depth) = common::gbuffer_at(&blend, i, j);
            let [_, hu, hv, w] = common::curvature_at(&hessian, i, j);
            if depth > 0.0 && n.z >= 0.5 && w == 1.0 {
                let [_, bu, bv, _] = common::curvature_at(&blend, i, j);
                assert_eq!((bu, bv), (hu, hv), "pixel ({i}, {j})");
                facing += 1;
            }
        }
    }
    assert!(facing > 50_000, "{facing} facing pixels");
    let (rim, _) = rim_sign_agreement(&blend, 2, torus_sum);
    let (rim_hessian, _) = rim_sign_agreement(&hessian, 2, torus_sum);
    eprintln!("rim sign: blend {:.2} %, hessian {:.2} %", rim * 100.0, rim_hessian * 100.0);
    assert!(rim > 0.995 && rim_hessian < 0.97, "{rim} {rim_hessian}");
    assert!(blend.mesh_curvature.is_some(), "blend reads the mesh's curvature back");
    common::finish(renderer);
}

/// GLSL's smoothstep.
fn smoothstep(lo: f32, hi: f32, x: f32) -> f32 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[test]
fn divergence_keeps_the_grazing_pixels_the_slope_estimators_leave_out() {
    // -div(n_xy) divides by nothing, so --nz-min does not apply to it: pixels with
    // n_z < nz-min (and their taps) count, and give k1 + k2 = -2 on an orthographic unit
    // sphere up to the silhouette. At the default nz-min (0.05) those pixels (584 at
    // 800x600) are the silhouette's last one or two, where the background cuts the
    // footprint: there the sign is asserted (the cut filter moves the value). At nz-min 0.5
    // (its largest value) the band is about 30 px wide (58 432 px, 54 080 of them interior):
    // there the median relative error too. Measured (printed): sign right on 100 % of both
    // bands; median relative error 0.007 % over the wide band's interior.
    let mut renderer = common::renderer();
    let mesh = builtin::sphere(1.0, 1024, 512);
    for nz_min in [RenderParams::default().enhancement.nz_min, 0.5] {
        let mut p = params(Estimator::Divergence, Projection::Ortho, 3);
        p.enhancement.nz_min = nz_min;
        let out = common::render(&mut renderer, &mesh, &p);
        let (mut grazing, mut right, mut errors) = (0usize, 0usize, Vec::new());
        for j in 0..out.height {
            for i in 0..out.width {
                let (n, depth) = common::gbuffer_at(&out, i, j);
                if depth <= 0.0 || n.z >= nz_min {
                    continue;
                }
                let [_, k_u, k_v, _] = common::curvature_at(&out, i, j);
                let estimate = (k_u + k_v) / out.camera.pixel_size(depth, out.height);
                grazing += 1;
                right += usize::from(estimate < 0.0);
                if interior(&out, i, j, 1) {
                    errors.push(((estimate + 2.0) / 2.0).abs());
                }
            }
        }
        errors.sort_by(f32::total_cmp);
        let median = errors.get(errors.len() / 2).copied().unwrap_or(f32::NAN);
        let share = right as f32 / grazing.max(1) as f32;
        eprintln!(
            "divergence, nz-min {nz_min}: {grazing} px with n_z < nz-min, sign right on {:.2} %; median relative error {:.3} % over {} interior ones",
            share * 100.0,
            median * 100.0,
            errors.len()
        );
        assert!(grazing > 400, "nz-min {nz_min}: only {grazing} grazing pixels");
        assert!(share > 0.99, "nz-min {nz_min}: sign right on {share} of the pixels with n_z < nz-min");
        if nz_min >= 0.5 {
            assert!(errors.len() > 30_000, "{} interior grazing pixels", errors.len());
            assert!(median < 0.01, "nz-min {nz_min}: median relative error {median}");
        }
    }
    common::finish(renderer);
}

#[test]
fn blend_takes_the_meshs_curvature_unattenuated_where_the_hessian_fails() {
    // The tilted torus, every covered pixel: blend's weight toward the Hessian is b =
    // smoothstep(0.3, 0.5, n'_z) smoothstep(0.6, 1, w), and k = tanh(s_k (k_u + k_v)) times
    // mix(1, w, b): the Hessian's attenuation where the Hessian is used, none where the
    // mesh's curvature (which has no filter to cut) takes over. Where b = 0, k_u + k_v is
    // the mesh's k1 + k2 per pixel. Tolerances: float32 rounding of tanh and of the mix
    // (measured worst differences are printed, about 1e-6).
    let mut renderer = common::renderer();
    let mesh = builtin::torus(1.0, 0.4, 512, 256);
    let mut p = params(Estimator::Blend, Projection::Ortho, 5);
    p.camera.pitch = 60.0;
    let s_k = p.enhancement.curvature_scale;
    let out = common::render(&mut renderer, &mesh, &p);
    let mesh_sum = out.mesh_curvature.as_ref().expect("blend reads the mesh's curvature back");
    let (mut worst_k, mut worst_sum, mut mesh_only, mut mesh_only_cut) = (0f32, 0f32, 0usize, 0usize);
    for j in 0..out.height {
        for i in 0..out.width {
            let (n, depth) = common::gbuffer_at(&out, i, j);
            if depth <= 0.0 {
                continue;
            }
            let [k, k_u, k_v, w] = common::curvature_at(&out, i, j);
            let b = smoothstep(0.3, 0.5, n.z) * smoothstep(0.6, 1.0, w);
            let expected = (s_k * (k_u + k_v)).clamp(-10.0, 10.0).tanh() * (1.0 + (w - 1.0) * b);
            worst_k = worst_k.max((k - expected).abs());
            if b == 0.0 {
                let size = out.camera.pixel_size(depth, out.height);
                let m = mesh_sum[(j * out.width + i) as usize] * size;
                worst_sum = worst_sum.max((k_u + k_v - m).abs() / m.abs().max(1e-3));
                mesh_only += 1;
                if w < 0.6 && (s_k * (k_u + k_v)).abs() > 0.05 {
                    // Here an attenuated k would be at most 0.6 of the unattenuated one.
                    mesh_only_cut += 1;
                }
            }
        }
    }
    eprintln!(
        "blend: {mesh_only} px take the mesh's curvature ({mesh_only_cut} of them with w < 0.6); worst |k - expected| {worst_k:.2e}, worst relative |k_u + k_v - mesh| {worst_sum:.2e}"
    );
    assert!(mesh_only > 3000 && mesh_only_cut > 500, "{mesh_only} mesh pixels, {mesh_only_cut} with w < 0.6");
    assert!(worst_k < 1e-5, "k differs from tanh(s_k (k_u + k_v)) mix(1, w, b) by {worst_k}");
    assert!(worst_sum < 1e-4, "k_u + k_v differs from the mesh's curvature by {worst_sum} (relative)");
    common::finish(renderer);
}
