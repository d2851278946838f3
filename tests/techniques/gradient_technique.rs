//! --technique gradient in the frame (frame.rs's post-shading stage, passes/gradient.rs,
//! passes/poisson.rs): with no gain the radiance is integrated back unchanged; with a gain
//! the shading's contrast grows while each piece keeps its mean; the solver's scopes are
//! timed and its residual falls per cycle; tiles and buffer views are refused.

use crate::common;

use gbshade::params::Technique;
use gbshade::scene::builtin;

fn params(gain: f32) -> gbshade::RenderParams {
    let mut p = common::ortho_params(160, 120);
    p.technique = Technique::Gradient;
    p.gradient.gain = gain;
    p
}

/// (foreground pixel indices, the clamped radiance's and the result's rgb there).
fn foreground(out: &gbshade::RenderOutput) -> (Vec<usize>, &[f32], &[f32]) {
    let nd = out.normal_depth.as_ref().expect("G-buffer read back");
    let fg: Vec<usize> = (0..nd.len() / 4).filter(|&i| nd[4 * i + 3] > 0.0).collect();
    (fg, out.radiance.as_ref().expect("radiance read back"), out.color_linear.as_ref().expect("colour read back"))
}

/// Gain 0: the field is the radiance's own gradient, the solve starts at the radiance,
/// and the composite shows it back within 1/255 (caught: the field's difference taken the
/// wrong way, L_p - L_q; the divergence over only two of the four links; the solver's
/// prolongation dropped).
#[test]
fn with_no_gain_the_radiance_comes_back() {
    let mut renderer = common::renderer();
    let out = common::render(&mut renderer, &builtin::sphere(1.0, 96, 48), &params(0.0));
    let (fg, radiance, result) = foreground(&out);
    assert!(fg.len() > 5000, "{} foreground pixels", fg.len());
    let mut worst = 0.0f32;
    for &i in &fg {
        for c in 0..3 {
            worst = worst.max((result[4 * i + c] - radiance[4 * i + c].clamp(0.0, 1.0)).abs());
        }
    }
    assert!(worst < 1.0 / 255.0, "worst {worst}; residuals {:?}", out.poisson_residuals);
    let names: Vec<&str> = out.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
    for scope in ["gradient_field", "poisson_setup", "poisson_v1", "poisson_v4", "composite"] {
        assert!(names.contains(&scope), "{scope} not timed: {names:?}");
    }
    common::finish(renderer);
}

/// Gain 3: the gradients where the normal turns are amplified, so the shading's spread
/// over the sphere grows, its mean stays (the amplified field still sums to zero over the
/// piece: each piece keeps its mean), and each V-cycle cuts the residual by at least 5x
/// (measured: 71x, 22x, 16x). Caught: the gain ignored (spread unchanged); the field's
/// difference reversed; two of the four links dropped; the prolongation dropped. Not
/// caught: a one-sided weight w_pq != w_qp (3x on two links) left the mean within 0.03.
#[test]
fn a_gain_spreads_the_shading_and_keeps_its_mean() {
    let mut renderer = common::renderer();
    let mut p = params(3.0);
    p.gradient.cycles = 6;
    let out = common::render(&mut renderer, &builtin::sphere(1.0, 96, 48), &p);
    let (fg, radiance, result) = foreground(&out);
    let luminance = |v: &[f32], i: usize| (v[4 * i] + v[4 * i + 1] + v[4 * i + 2]) as f64 / 3.0;
    let stats = |v: &[f32], clamp: bool| {
        let values: Vec<f64> =
            fg.iter().map(|&i| if clamp { luminance(v, i).clamp(0.0, 1.0) } else { luminance(v, i) }).collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let spread = (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / values.len() as f64).sqrt();
        (mean, spread)
    };
    let (mean0, spread0) = stats(radiance, true);
    let (mean1, spread1) = stats(result, false);
    eprintln!("radiance mean {mean0:.4} spread {spread0:.4}; result mean {mean1:.4} spread {spread1:.4}");
    eprintln!("residuals {:?}", out.poisson_residuals);
    assert!(spread1 > 1.2 * spread0, "spread {spread0} -> {spread1}");
    assert!((mean1 - mean0).abs() < 0.03, "mean {mean0} -> {mean1}");
    let residuals = out.poisson_residuals.as_ref().expect("residuals read back");
    assert_eq!(residuals.len(), 7);
    for pair in residuals.windows(2).take(3) {
        assert!(pair[0] / pair[1] > 5.0, "residuals {residuals:?}");
    }
    common::finish(renderer);
}

/// The solve is global: --tile is refused with the reason (exit 2), and so is a buffer view.
#[test]
fn tiles_and_buffer_views_are_refused() {
    let out = common::gbshade(&[
        "render",
        "builtin:sphere",
        "--technique",
        "gradient",
        "--tile",
        "64x64",
        "--size",
        "128x96",
    ]);
    common::assert_exit(&out, 2, "solves one Poisson equation over the whole frame");
    let out = common::gbshade(&["render", "builtin:sphere", "--technique", "gradient", "--style", "normals"]);
    common::assert_exit(&out, 2, "--technique gradient works on the shaded radiance");
}
