//! The shader's Theta (eq. 9) and curvature mapping, evaluated on the GPU by the probe
//! shader (the same GLSL the shading pass includes), against CPU references and the
//! identities of SPEC section 5.

use crate::common;

use gbshade::passes::probe::ProbeFunction;

fn theta_cpu(delta: f64, p: f64) -> f64 {
    delta / (p.exp() * (1.0 - delta) + delta)
}

fn logit(x: f64) -> f64 {
    (x / (1.0 - x)).ln()
}

#[test]
fn theta_matches_the_cpu_reference_and_its_identities() {
    let renderer = common::renderer();
    let deltas: Vec<f32> = (0..=40).map(|i| i as f32 / 40.0).collect();
    let ps: Vec<f32> = (-24..=24).map(|i| i as f32 / 4.0).collect();
    let inputs: Vec<[f32; 4]> = deltas.iter().flat_map(|&d| ps.iter().map(move |&p| [d, p, 0.0, 0.0])).collect();
    let gpu: Vec<f32> = renderer.probe(ProbeFunction::Theta, &inputs).unwrap().iter().map(|v| v[0]).collect();
    for (input, &got) in inputs.iter().zip(&gpu) {
        let (delta, p) = (input[0], input[1]);
        let expected = theta_cpu(delta as f64, p as f64);
        // Float precision: exp and one division, a few ulp of a value in [0, 1].
        assert!((got as f64 - expected).abs() < 2e-6, "Theta({delta}, {p}) = {got}, expected {expected}");
        assert!((0.0..=1.0).contains(&got), "Theta({delta}, {p}) = {got} leaves [0, 1]");
        if p == 0.0 {
            assert_eq!(got, delta, "Theta(delta, 0) = delta exactly");
        }
        if delta == 0.0 {
            assert_eq!(got, 0.0, "Theta(0, P) = 0");
        }
        if delta == 1.0 {
            assert_eq!(got, 1.0, "Theta(1, P) = 1");
        }
        if delta > 0.0 && delta < 1.0 {
            if p > 0.0 {
                assert!(got < delta, "concave (P > 0) darkens: Theta({delta}, {p}) = {got}");
            } else if p < 0.0 {
                assert!(got > delta, "convex (P < 0) brightens: Theta({delta}, {p}) = {got}");
            }
            // logit(Theta) = logit(delta) - P, where Theta is not rounded to 0 or 1.
            if got > 1e-4 && got < 1.0 - 1e-4 {
                let residual = logit(got as f64) - (logit(delta as f64) - p as f64);
                assert!(residual.abs() < 2e-2, "logit identity off by {residual} at ({delta}, {p})");
            }
        }
    }
    common::finish(renderer);
}

#[test]
fn curvature_mapping_keeps_the_sign() {
    let renderer = common::renderer();
    let mut inputs = Vec::new();
    for &k in &[-1.0f32, -0.3, -0.01, 0.0, 0.01, 0.3, 1.0] {
        for &lambda in &[0.0f32, 0.5, 2.0, 10.0] {
            for &alpha in &[0.25f32, 0.5, 1.0, 2.0, 4.0] {
                inputs.push([k, lambda, alpha, 0.0]);
            }
        }
    }
    let gpu: Vec<f32> =
        renderer.probe(ProbeFunction::CurvatureMapping, &inputs).unwrap().iter().map(|v| v[0]).collect();
    for (input, &got) in inputs.iter().zip(&gpu) {
        let [k, lambda, alpha, _] = *input;
        let m = lambda as f64 * (k as f64).abs();
        let expected = if m > 0.0 { (k as f64).signum() * m.powf(alpha as f64) } else { 0.0 };
        assert!(
            (got as f64 - expected).abs() <= 1e-5 * expected.abs().max(1.0),
            "P({k}, {lambda}, {alpha}) = {got}, expected {expected}"
        );
        assert!(got == 0.0 || got.signum() == k.signum(), "P keeps the sign of k");
    }
    common::finish(renderer);
}
