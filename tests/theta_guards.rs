//! SPEC section 5: "Clamp delta to [0, 1] first: in float32 |h| can exceed 1 by an ulp,
//! pow(n.h, f) then gives delta = 1 + 1e-5, and for large P the denominator crosses zero
//! (negative or infinite Theta, a black or white speck)." The shader's Theta, on the GPU
//! through the probe, for reflectances a few ulp to 1e-4 past 1 and P up to 80.
//!
//! Ignored because it fails: glsl/include/theta.glsl does not clamp delta, and
//! Theta(1 + 1.2e-7, 20) = -0.018, Theta(1 + 1e-5, 11) = 2.5 on lavapipe (all 28 inputs
//! leave [0, 1]). With `delta = min(delta, 1.0);` first in theta() it passes, and so does
//! tests/theta.rs. Run it with `cargo test --test theta_guards -- --ignored`.

mod common;

use gbshade::passes::probe::ProbeFunction;

#[test]
#[ignore = "reveals a bug: theta() does not clamp delta to [0, 1] (SPEC section 5); see the module comment"]
fn theta_of_a_reflectance_just_above_one_stays_in_the_unit_interval() {
    let renderer = common::renderer();
    let deltas = [1.0f32 + f32::EPSILON, 1.0 + 4.0 * f32::EPSILON, 1.0 + 1e-5, 1.0 + 1e-4];
    let ps = [0.5f32, 5.0, 11.0, 12.0, 20.0, 40.0, 80.0];
    let inputs: Vec<[f32; 4]> = deltas.iter().flat_map(|&d| ps.iter().map(move |&p| [d, p, 0.0, 0.0])).collect();
    let out = renderer.probe(ProbeFunction::Theta, &inputs).unwrap();
    let bad: Vec<String> = inputs
        .iter()
        .zip(&out)
        .filter(|(_, r)| !(0.0..=1.0).contains(&r[0]))
        .map(|(i, r)| format!("Theta({}, {}) = {}", i[0], i[1], r[0]))
        .collect();
    assert!(bad.is_empty(), "{} of {} outside [0, 1]:\n{}", bad.len(), inputs.len(), bad.join("\n"));
    common::finish(renderer);
}
