//! The numeric guards of SPEC sections 4 and 5, run on the GPU through the probe shader
//! (the same GLSL the passes include): Theta's delta clamp, the tanh argument clamp and the
//! blurred-normal normalize guard. Each test names the mutation it catches.

use crate::common;

use gbshade::passes::probe::ProbeFunction;
use glam::Vec3;

/// Theta stays in [0, 1] and finite for deltas an ulp (or more) outside [0, 1] and P up to
/// 80 (the exponent's own clamp). Without the delta clamp, delta = 1 + 1e-5 and P above
/// about 11.5 make the denominator e^P (1 - delta) + delta negative: this test fails.
#[test]
fn theta_clamps_delta_before_eq_9() {
    let renderer = common::renderer();
    let mut inputs = Vec::new();
    for &delta in &[1.0 + 1e-5f32, 1.0 + 1e-3, 1.0 + 0.5, -1e-5, -1e-3] {
        for p in (-80..=80).step_by(2) {
            inputs.push([delta, p as f32, 0.0, 0.0]);
        }
        inputs.push([delta, 1e6, 0.0, 0.0]);
        inputs.push([delta, -1e6, 0.0, 0.0]);
    }
    let out = renderer.probe(ProbeFunction::Theta, &inputs).unwrap();
    for (input, result) in inputs.iter().zip(&out) {
        let [delta, p, ..] = *input;
        let got = result[0];
        assert!(got.is_finite() && (0.0..=1.0).contains(&got), "Theta({delta}, {p}) = {got}");
        // The clamped delta is 0 or 1, which Theta keeps exactly (SPEC section 5).
        let expected = delta.clamp(0.0, 1.0);
        assert_eq!(got, expected, "Theta({delta}, {p}) = {got}, expected Theta({expected}, P) = {expected}");
    }
    common::finish(renderer);
}

/// k = tanh(clamp(s_k (k_u + k_v), -10, 10)). Mesa's tanh happens to clamp its argument
/// itself, so lavapipe cannot show a NaN: the test checks the clamped argument the shader
/// hands to tanh (removing the clamp makes it 1e6 here) and that k is then exactly +-1.
#[test]
fn the_tanh_argument_is_clamped() {
    let renderer = common::renderer();
    let inputs = [[1e6f32, 1.0, 0.0, 0.0], [-1e6, 1.0, 0.0, 0.0], [1.0, 1e6, 0.0, 0.0], [0.25, 2.0, 0.0, 0.0]];
    let out = renderer.probe(ProbeFunction::CurvatureMeasure, &inputs).unwrap();
    assert_eq!(out[0][..2], [1.0, 10.0], "s_k k_sum = 1e6");
    assert_eq!(out[1][..2], [-1.0, -10.0], "s_k k_sum = -1e6");
    assert_eq!(out[2][..2], [1.0, 10.0], "s_k = 1e6");
    // Inside the clamp the measure is tanh itself: tanh(0.5) = 0.46211716 (float precision).
    assert_eq!(out[3][1], 0.5);
    assert!((out[3][0] - 0.5f32.tanh()).abs() < 1e-6, "tanh(0.5) = {}", out[3][0]);
    common::finish(renderer);
}

fn enhance_cpu(n: Vec3, n_s: Vec3, mode: u32, lambda: f32) -> Vec3 {
    match mode {
        1 => n_s.normalize(),
        2 => (n + lambda * (n - n_s)).normalize(),
        _ => n,
    }
}

/// enhance_normal: eq. 5 and 6 against the CPU on ordinary inputs, and n' = n where the
/// blurred normal has no direction (neighbours that cancel). Without the length guard,
/// normalize(0) is NaN and normalize(1e-6 x) a direction picked by rounding: this test
/// fails.
#[test]
fn a_blurred_normal_without_direction_falls_back_to_the_normal() {
    let renderer = common::renderer();
    let n = Vec3::new(0.3, -0.2, 0.8).normalize();
    let cases: Vec<(Vec3, Vec3, u32, f32)> = vec![
        (n, Vec3::new(0.2, 0.1, 0.7), 1, 1.0),
        (n, Vec3::new(0.2, 0.1, 0.7), 2, 1.5),
        (n, Vec3::new(-0.5, 0.4, 0.3), 2, 20.0),
        (n, Vec3::new(0.2, 0.1, 0.7), 0, 1.0),
        // Cancelling neighbours: n_s is 0, or a remnant of rounding.
        (n, Vec3::ZERO, 1, 1.0),
        (n, Vec3::new(1e-6, -2e-7, 3e-7), 1, 1.0),
        (n, Vec3::new(0.0, 0.0, -1e-9), 1, 1.0),
        (n, Vec3::ZERO, 2, 2.0),
    ];
    let inputs: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|&(n, n_s, mode, lambda)| [n.extend(mode as f32).to_array(), n_s.extend(lambda).to_array()])
        .collect();
    let out = renderer.probe(ProbeFunction::EnhanceNormal, &inputs).unwrap();
    for (i, &(n, n_s, mode, lambda)) in cases.iter().enumerate() {
        let got = Vec3::from_slice(&out[2 * i][..3]);
        let expected = if n_s.length() < 1e-3 { n } else { enhance_cpu(n, n_s, mode, lambda) };
        assert!(got.is_finite(), "case {i}: n' = {got}");
        // Float precision of a normalize: a few ulp.
        assert!(got.distance(expected) < 1e-6, "case {i} (n_s {n_s}, mode {mode}): n' = {got}, expected {expected}");
    }
    common::finish(renderer);
}
