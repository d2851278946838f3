//! The GPU Poisson solver (passes/poisson.rs) against its CPU reference
//! (reference/poisson.rs): the solve of an unmodified gradient field gives the image back
//! within 1/255, each V-cycle cuts the residual by at least 5x, and the GPU's residual per
//! cycle is the reference's (same discretization, same cycle, in the same order).

use crate::common;

use gbshade::passes::poisson::Settings;
use gbshade::reference::poisson as cpu;

/// Three channels of smooth detail on a disc with a notch (one connected piece of
/// foreground with a curved and a concave silhouette), 93 x 70 (odd sizes: levels round
/// up), background elsewhere.
fn scene() -> (usize, usize, Vec<bool>, [Vec<f32>; 3]) {
    let (w, h) = (93usize, 70usize);
    let mut fg = vec![false; w * h];
    let mut channels = [vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]];
    for y in 0..h {
        for x in 0..w {
            let (dx, dy) = (x as f32 - 45.0, y as f32 - 34.0);
            let notch = dx > 0.0 && dy.abs() < 6.0;
            let i = y * w + x;
            fg[i] = dx * dx + dy * dy < 31.0 * 31.0 && !notch;
            let (fx, fy) = (x as f32, y as f32);
            channels[0][i] = 0.5 + 0.3 * (fx * 0.21).sin() * (fy * 0.13).cos();
            channels[1][i] = 0.2 + 0.6 * (fx + fy) / (w + h) as f32;
            channels[2][i] = 0.5 + 0.4 * ((fx - 40.0) * 0.5).tanh() * (fy * 0.3).sin();
        }
    }
    (w, h, fg, channels)
}

/// The problem as the GPU solver's input: per pixel (div g per channel, fg) and the
/// anchor (I0 per channel).
fn gpu_input(w: usize, h: usize, fg: &[bool], channels: &[Vec<f32>; 3]) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
    let divs: Vec<Vec<f32>> = channels.iter().map(|c| cpu::divergence_of(w, h, fg, c)).collect();
    let divergence = (0..w * h).map(|i| [divs[0][i], divs[1][i], divs[2][i], if fg[i] { 1.0 } else { 0.0 }]).collect();
    let anchor = (0..w * h).map(|i| [channels[0][i], channels[1][i], channels[2][i], 0.0]).collect();
    (divergence, anchor)
}

const EPS: f32 = 1e-3;

#[test]
fn the_gpu_solve_of_an_unmodified_field_gives_the_image_back_and_matches_the_reference() {
    let (w, h, fg, channels) = scene();
    let (divergence, anchor) = gpu_input(w, h, &fg, &channels);
    let mut renderer = common::renderer();
    let settings = Settings { eps: EPS, cycles: 6, start_at_anchor: false };
    let gpu = renderer.solve_poisson(w as u32, h as u32, &divergence, &anchor, settings).expect("solve");

    // From zero, 6 cycles: the image back within 1/255 on every foreground pixel.
    // Caught: the Laplacian's neighbour sign flipped in NEIGHBOURS; the anchor term's sign
    // in the setup's rhs; the link to the right kept where the neighbour is background.
    let mut worst = 0.0f32;
    for i in (0..w * h).filter(|&i| fg[i]) {
        for (c, channel) in channels.iter().enumerate() {
            worst = worst.max((gpu.texels[i][c] - channel[i]).abs());
        }
    }
    eprintln!("GPU residuals {:?}, worst error {worst}", gpu.residuals);
    assert!(worst < 1.0 / 255.0, "worst error {worst}; residuals {:?}", gpu.residuals);

    // Each of the first three cycles cuts the residual by at least 5x (measured 18x, 15x,
    // 13x). Caught (this test): the prolongation dropped; the restriction's children
    // averaged instead of summed (weights 1/4); one half-sweep skipped; the coarse links'
    // 0.5 dropped; the coarse anchor weight not summed over the children.
    for pair in gpu.residuals.windows(2).take(3) {
        assert!(pair[0] / pair[1] > 5.0, "residuals {:?}", gpu.residuals);
    }

    // The CPU reference, channel by channel, gives the same residuals (its RMS over rgb),
    // within 1 % while they are well above float32's floor.
    let solves: Vec<cpu::Solve> = channels
        .iter()
        .enumerate()
        .map(|(c, channel)| {
            let div: Vec<f32> = divergence.iter().map(|d| d[c]).collect();
            let problem = cpu::Problem { width: w, height: h, fg: &fg, divergence: &div, anchor: channel };
            cpu::solve(problem, EPS, &vec![0.0; w * h], 6)
        })
        .collect();
    let cpu_residuals: Vec<f64> =
        (0..=6).map(|k| (solves.iter().map(|s| s.residuals[k].powi(2)).sum::<f64>() / 3.0).sqrt()).collect();
    eprintln!("CPU residuals {cpu_residuals:?}");
    for k in 0..=3 {
        let ratio = gpu.residuals[k] / cpu_residuals[k];
        assert!((ratio - 1.0).abs() < 0.01, "cycle {k}: GPU {:?} CPU {cpu_residuals:?}", gpu.residuals);
    }
    // The solution: the two agree to float rounding.
    for i in (0..w * h).filter(|&i| fg[i]) {
        for (c, s) in solves.iter().enumerate() {
            assert!((gpu.texels[i][c] - s.u[i]).abs() < 1e-4, "pixel {i} channel {c}");
        }
    }
    // Every scope timed: the set-up and each cycle.
    let names: Vec<_> = gpu.times.passes.iter().map(|p| p.name).collect();
    assert_eq!(
        names,
        ["poisson_setup", "poisson_v1", "poisson_v2", "poisson_v3", "poisson_v4", "poisson_v5", "poisson_v6"]
    );
    common::finish(renderer);
}

/// From the anchor, an unmodified field is already solved: the residual starts at the
/// float floor and the solution stays the image (caught: the setup's start ignoring
/// start_at_anchor; a link into the background kept; the anchor term's sign).
#[test]
fn starting_from_the_anchor_an_unmodified_field_stays_put() {
    let (w, h, fg, channels) = scene();
    let (divergence, anchor) = gpu_input(w, h, &fg, &channels);
    let mut renderer = common::renderer();
    let settings = Settings { eps: EPS, cycles: 1, start_at_anchor: true };
    let gpu = renderer.solve_poisson(w as u32, h as u32, &divergence, &anchor, settings).expect("solve");
    assert!(gpu.residuals[0] < 1e-5, "{:?}", gpu.residuals);
    for (i, texel) in gpu.texels.iter().enumerate() {
        for (c, channel) in channels.iter().enumerate() {
            assert!((texel[c] - channel[i]).abs() < 1e-4, "pixel {i} channel {c}: {texel:?}");
        }
    }
    common::finish(renderer);
}
