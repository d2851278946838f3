//! Geometry-based Shading end to end: the colour of every covered pixel against a CPU
//! evaluation of SPEC eq. 12 with Theta (sections 5 and 6), from the normal and the k the
//! GPU read back, and k itself against tanh(s_k (k_u + k_v)) * w from the read-back k_u,
//! k_v and w (section 4).
//!
//! The scene: an orthographic height field with two bumps (convex, k < 0), a dimple and
//! a shallow bowl (concave, k > 0), so both signs of P occur; the bowl keeps k_u + k_v
//! clear of zero out to the square's border, where taps fall on background and w < 1.
//! `--normal-mode none`, so n' = n is the G-buffer normal. Two coloured lights, and the
//! diffuse and specular lobes with different lambda and alpha (and lambda != alpha in
//! each), so a lobe that takes the other's parameters or swaps its own shows.
//!
//! Tolerances:
//! - colour, 2/255 per channel: the RGBA8_SRGB target rounds to the nearest step (half a
//!   step), and the shader's float32 pow/exp/division add a relative error of a few 1e-7,
//!   which even the steepest part of the sRGB curve (12.92 near black) keeps far below a
//!   step; the CPU evaluates the same formula from the same inputs (the read-back n and k).
//! - k, 1e-5 absolute: one float32 tanh and a multiplication of values in [-1, 1]; Vulkan
//!   gives tanh the precision of sinh/cosh, a few ulp (1e-7) on lavapipe; 1e-5 leaves room
//!   for a less accurate driver and is still 1000 times below the smallest effect of w
//!   this test relies on (see `w_matters`).

use crate::common;

use gbshade::params::{Lobe, Material, NormalMode, RenderParams, Technique};
use gbshade::scene::{builtin, DirectionalLight, Mesh};
use gbshade::RenderOutput;
use glam::{DVec3, Vec2, Vec3};

const SIZE: u32 = 160;

/// Bumps (convex), a dimple and a bowl (concave) on a 2 x 2 square.
fn relief() -> Mesh {
    let gauss = |q: Vec2, c: Vec2, w2: f32| (-(q - c).length_squared() / w2).exp();
    builtin::heightfield(1.0, 256, move |q: Vec2| {
        0.12 * gauss(q, Vec2::new(-0.4, 0.3), 0.06) + 0.10 * gauss(q, Vec2::new(0.45, 0.35), 0.04)
            - 0.14 * gauss(q, Vec2::new(0.0, -0.4), 0.07)
            + 0.1 * q.length_squared()
    })
}

fn params(curvature_scale: f32) -> RenderParams {
    let mut params = common::estimator_params(SIZE, SIZE, 5);
    params.technique = Technique::Gbs;
    params.enhancement.normal_mode = NormalMode::None;
    params.enhancement.curvature_scale = curvature_scale;
    params.enhancement.diffuse = Lobe { lambda: 3.0, alpha: 0.6 };
    params.enhancement.specular = Lobe { lambda: 1.5, alpha: 1.8 };
    params.material = Material {
        ambient: [0.03, 0.03, 0.04],
        diffuse: [0.6, 0.45, 0.3],
        specular: [0.35, 0.35, 0.45],
        shininess: 30.0,
    };
    params.lights = vec![
        DirectionalLight { direction: Vec3::new(-0.3, 0.5, 1.0).normalize().to_array(), color: [1.0, 0.9, 0.7] },
        DirectionalLight { direction: Vec3::new(0.6, -0.2, 0.7).normalize().to_array(), color: [0.3, 0.4, 0.6] },
    ];
    params
}

/// P = sign(k) (lambda |k|)^alpha (SPEC section 5; 0 where lambda |k| = 0).
fn mapping(k: f64, lobe: Lobe) -> f64 {
    let m = lobe.lambda as f64 * k.abs();
    if m > 0.0 {
        k.signum() * m.powf(lobe.alpha as f64)
    } else {
        0.0
    }
}

/// Theta(delta, P) = delta / (e^P (1 - delta) + delta), eq. 9.
fn theta(delta: f64, p: f64) -> f64 {
    delta / (p.exp() * (1.0 - delta) + delta)
}

/// SPEC eq. 12 with Theta per light and lobe, orthographic (v = +z), linear RGB.
fn blinn_phong_gbs(params: &RenderParams, n: DVec3, k: f64) -> DVec3 {
    let m = &params.material;
    let e = &params.enhancement;
    let (p_d, p_s) = (mapping(k, e.diffuse), mapping(k, e.specular));
    let v = DVec3::Z;
    let mut c = Vec3::from(m.ambient).as_dvec3();
    for light in &params.lights {
        let l = Vec3::from(light.direction).as_dvec3();
        let h = (l + v).normalize();
        let rho_d = n.dot(l).max(0.0);
        let rho_s = if rho_d > 0.0 { n.dot(h).max(0.0).powf(m.shininess as f64) } else { 0.0 };
        c += Vec3::from(light.color).as_dvec3()
            * (Vec3::from(m.diffuse).as_dvec3() * theta(rho_d, p_d)
                + Vec3::from(m.specular).as_dvec3() * theta(rho_s, p_s));
    }
    c
}

/// Checks every covered pixel's colour; returns (worst difference in steps, pixels).
fn check_colour(out: &RenderOutput, params: &RenderParams, name: &str) -> (u8, usize) {
    let mut expected = out.color.clone();
    let (mut worst, mut checked) = (0u8, 0);
    let (mut convex, mut concave) = (0, 0);
    for j in 0..SIZE {
        for i in 0..SIZE {
            let (n, depth) = common::gbuffer_at(out, i, j);
            if depth <= 0.0 {
                continue;
            }
            let k = common::curvature_at(out, i, j)[0];
            if k < -0.02 {
                convex += 1;
            } else if k > 0.02 {
                concave += 1;
            }
            let c = blinn_phong_gbs(params, n.as_dvec3(), k as f64);
            let px = 4 * (j * SIZE + i) as usize;
            for ch in 0..3 {
                expected[px + ch] = (common::srgb_encode(c[ch] as f32) * 255.0).round() as u8;
                worst = worst.max(expected[px + ch].abs_diff(out.color[px + ch]));
            }
            checked += 1;
        }
    }
    if worst > 2 {
        let dir = common::dump_mismatch(name, SIZE, SIZE, &out.color, &expected);
        panic!(
            "{name}: colour differs from the CPU eq. 12 with Theta by up to {worst}/255 (images in {})",
            dir.display()
        );
    }
    // Both signs of P must be exercised, each on a good share of the surface.
    assert!(convex > 1000 && concave > 1000, "{name}: {convex} convex and {concave} concave pixels");
    (worst, checked)
}

#[test]
fn gbs_colour_matches_eq_12_with_theta_from_the_read_back_n_and_k() {
    let mut renderer = common::renderer();
    let mesh = relief();
    for s_k in [8.0, 3.0] {
        let params = params(s_k);
        let out = common::render(&mut renderer, &mesh, &params);
        assert_eq!(out.enhanced, out.normal_depth, "normal mode none: n' is the G-buffer normal");
        let (worst, checked) = check_colour(&out, &params, &format!("gbs_end_to_end_sk{s_k}"));
        // The 2 x 2 square covers about 102 x 102 pixels of the 160 x 160 image.
        assert!(checked > 10_000, "only {checked} covered pixels");
        eprintln!("s_k = {s_k}: worst colour difference {worst}/255 over {checked} pixels");
    }
    common::finish(renderer);
}

#[test]
fn k_is_tanh_of_scaled_mean_curvature_times_w() {
    let mut renderer = common::renderer();
    let mesh = relief();
    for s_k in [8.0f32, 3.0] {
        let out = common::render(&mut renderer, &mesh, &params(s_k));
        let (mut worst, mut checked, mut w_matters) = (0.0f64, 0, 0);
        for j in 0..SIZE {
            for i in 0..SIZE {
                if common::gbuffer_at(&out, i, j).1 <= 0.0 {
                    continue;
                }
                let [k, k_u, k_v, w] = common::curvature_at(&out, i, j);
                assert!((0.0..=1.0).contains(&w), "pixel ({i}, {j}): w = {w}");
                let unweighted = (s_k as f64 * (k_u as f64 + k_v as f64)).tanh();
                let expected = unweighted * w as f64;
                let error = (k as f64 - expected).abs();
                assert!(
                    error <= 1e-5,
                    "s_k {s_k}, pixel ({i}, {j}): k = {k}, tanh(s_k (k_u + k_v)) w = {expected} (k_u {k_u}, k_v {k_v}, w {w})"
                );
                worst = worst.max(error);
                // Pixels where dropping w would move k by more than 1e-3 (100 times the tolerance).
                if (unweighted - expected).abs() > 1e-3 {
                    w_matters += 1;
                }
                checked += 1;
            }
        }
        assert!(w_matters > 200, "s_k {s_k}: only {w_matters} pixels where w changes k; the test would not see it");
        eprintln!("s_k = {s_k}: worst |k - tanh(s_k (k_u + k_v)) w| = {worst:.2e} over {checked} pixels, w matters on {w_matters}");
    }
    common::finish(renderer);
}

/// SPEC section 4: the tanh argument is clamped, since a conformant tanh may return
/// inf / inf = NaN for large arguments; and no NaN may leave a pass. A large s_k drives
/// the argument far past 10 on the bumps.
#[test]
fn a_large_curvature_scale_keeps_k_finite_and_saturated() {
    let mut renderer = common::renderer();
    let out = common::render(&mut renderer, &relief(), &params(1000.0));
    let mut saturated = 0;
    for j in 0..SIZE {
        for i in 0..SIZE {
            if common::gbuffer_at(&out, i, j).1 <= 0.0 {
                continue;
            }
            let [k, k_u, k_v, w] = common::curvature_at(&out, i, j);
            assert!(k.is_finite() && k.abs() <= 1.0, "pixel ({i}, {j}): k = {k} (k_u {k_u}, k_v {k_v}, w {w})");
            if (1000.0 * (k_u + k_v)).abs() > 20.0 && w == 1.0 {
                // tanh(20) = 1 - 8e-18: exactly 1 in float32.
                assert_eq!(k.abs(), 1.0, "pixel ({i}, {j}): k = {k}");
                saturated += 1;
            }
        }
    }
    assert!(saturated > 1000, "only {saturated} pixels with |s_k (k_u + k_v)| > 20");
    common::finish(renderer);
}
