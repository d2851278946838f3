//! The Radiance Scaling baseline (Vergne et al. 2010, SPEC section 7): its scaling
//! function in the shader against a CPU reference and its identities, and its behaviour
//! next to Geometry-based Shading on a bump.

use crate::common;

use gbshade::params::{Material, NormalMode, Technique};
use gbshade::passes::probe::ProbeFunction;
use gbshade::scene::{builtin, DirectionalLight};
use glam::{Vec2, Vec3};

fn sigma_cpu(g: f64, delta: f64, a: f64) -> f64 {
    let e = (-g).exp();
    (a * e + delta * (1.0 - a * (1.0 + e))) / (a + delta * (e - a * (1.0 + e)))
}

#[test]
fn sigma_matches_the_cpu_reference_and_raises_contrast_around_its_fixed_point() {
    let renderer = common::renderer();
    let mut inputs = Vec::new();
    for &a in &[0.2f32, 0.5, 0.8] {
        for d in 0..=20 {
            for g in -12..=12 {
                inputs.push([g as f32 / 4.0, d as f32 / 20.0, a, 0.0]);
            }
        }
    }
    let out = renderer.probe(ProbeFunction::RadianceScaling, &inputs).unwrap();
    let mut clamped = 0;
    for (input, result) in inputs.iter().zip(&out) {
        let [g, delta, a, _] = *input;
        let [sigma, scaled, ..] = *result;
        let expected = sigma_cpu(g as f64, delta as f64, a as f64);
        assert!(
            (sigma as f64 - expected).abs() <= 1e-5 * expected.abs().max(1.0),
            "sigma({g}, {delta}, {a}) = {sigma}, expected {expected}"
        );
        if g == 0.0 {
            assert_eq!(sigma, 1.0, "sigma = 1 exactly on planar pixels (kappa = 0)");
        }
        if delta == a {
            assert!((sigma - 1.0).abs() < 1e-5, "sigma(g, a) = 1: got {sigma} at g = {g}, a = {a}");
        }
        // Convex is g > 0 (RS convention). Above the fixed point convex brightens and
        // concave darkens; below it the reverse: contrast grows around a.
        let raised = delta * sigma > delta;
        let lowered = delta * sigma < delta;
        if delta > a && delta < 1.0 && g != 0.0 {
            assert!(if g > 0.0 { raised } else { lowered }, "above a: sigma({g}, {delta}, {a}) = {sigma}");
        }
        if delta < a && delta > 0.0 && g != 0.0 {
            assert!(if g > 0.0 { lowered } else { raised }, "below a: sigma({g}, {delta}, {a}) = {sigma}");
        }
        // delta * sigma can pass 1 for delta near 1 on convex pixels; the shader clamps.
        let product = delta as f64 * expected;
        if product > 1.0 {
            clamped += 1;
            assert_eq!(scaled, 1.0, "delta * sigma = {product} is clamped to 1");
        } else {
            assert!((scaled as f64 - product).abs() < 1e-5, "scaled {scaled}, expected {product}");
        }
    }
    // The shader's own sigma passes 1 / delta on exactly the inputs where the reference's
    // does (so the clamp fires where it should, and the grid exercises it).
    let gpu_over = inputs.iter().zip(&out).filter(|(input, result)| input[1] * result[0] > 1.0).count();
    assert!(
        clamped > 0 && gpu_over == clamped,
        "delta * sigma > 1 on {gpu_over} inputs on the GPU, {clamped} on the CPU"
    );
    common::finish(renderer);
}

#[test]
fn on_a_bump_rs_and_gbs_move_the_same_pixels_the_same_way() {
    let mut renderer = common::renderer();
    let (w, h) = (128, 128);
    let mesh = builtin::heightfield(1.0, 256, |q: Vec2| 0.15 * (-q.length_squared() / 0.09).exp());
    let mut params = common::estimator_params(w, h, 5);
    params.material = Material { ambient: [0.0; 3], diffuse: [0.8; 3], specular: [0.0; 3], shininess: 40.0 };
    params.lights = vec![DirectionalLight::white(Vec3::new(0.1, 0.15, 1.0))];
    params.enhancement.normal_mode = NormalMode::None;
    let render = |renderer: &mut gbshade::Renderer, technique| {
        common::render(renderer, &mesh, &gbshade::params::RenderParams { technique, ..params.clone() })
    };
    let original = render(&mut renderer, Technique::None);
    let rs = render(&mut renderer, Technique::Rs);
    let gbs = render(&mut renderer, Technique::Gbs);
    let a = params.radiance_scaling.alpha;
    let light = Vec3::from(params.lights[0].direction);
    let (mut agree, mut moved) = (0, 0);
    for j in 0..h {
        for i in 0..w {
            let (n, depth) = common::gbuffer_at(&original, i, j);
            // Only where RS's reflectance is above its fixed point: below it RS reverses
            // the direction on purpose (it raises contrast around a), GBS does not.
            if depth <= 0.0 || n.dot(light).max(0.0) <= a + 0.05 {
                continue;
            }
            let base = common::color_at(&original, i, j)[0] as i32;
            let d_rs = common::color_at(&rs, i, j)[0] as i32 - base;
            let d_gbs = common::color_at(&gbs, i, j)[0] as i32 - base;
            if d_rs.abs() >= 2 && d_gbs.abs() >= 2 {
                moved += 1;
                if d_rs.signum() == d_gbs.signum() {
                    agree += 1;
                }
            }
        }
    }
    eprintln!("{agree} of {moved} pixels moved by both move the same way");
    assert!(moved > 500, "only {moved} pixels changed under both techniques");
    assert_eq!(agree, moved, "RS and GBS disagree on {} pixels", moved - agree);
    common::finish(renderer);
}
