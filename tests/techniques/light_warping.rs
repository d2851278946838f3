//! Light warping (`--technique light-warping`, Vergne et al. 2009) on the GPU against its
//! CPU reference (src/reference/light_warping.rs): with no warp it is the original
//! shading; with a warp every covered pixel's linear colour is the reference's, fed the
//! frame's own read-back normal, curvature (k_u, k_v, w) and direction u, and on shapes of
//! known curvature the light turns the way the formula says: toward the feature's centre on
//! a convex sphere, away from it on the floor of a concave dimple.
//!
//! Tolerances: the zero warp turns by exactly 0 (cos 0 = 1, sin 0 = 0), so the images are
//! bit-equal. Against the reference, 1e-4 in linear colour: the GPU and the CPU differ only
//! in how they round atan, tanh, sin, cos and pow (measured: 2.3e-6 at worst); a mutation
//! of the warp moves the colour by 1e-2 or more on hundreds of pixels.

use crate::common;

use gbshade::params::{Estimator, Material, PassLayout, RenderParams, Style, Technique};
use gbshade::reference::blinn_phong::{self, Light};
use gbshade::reference::light_warping::{self as lw, Descriptor, Strengths};
use gbshade::scene::{builtin, DirectionalLight, Mesh};
use gbshade::RenderOutput;
use glam::{Vec2, Vec3};

const SIZE: u32 = 128;

fn params(technique: Technique, passes: PassLayout, style: Style) -> RenderParams {
    let mut p = common::ortho_params(SIZE, SIZE);
    p.technique = technique;
    p.passes = passes;
    p.style.style = style;
    p.enhancement.estimator = Estimator::Hessian;
    p.material = Material { ambient: [0.05; 3], diffuse: [0.7, 0.6, 0.5], specular: [0.3; 3], shininess: 30.0 };
    p.lights = vec![DirectionalLight::white(Vec3::new(-0.5, 0.6, 0.7))];
    p
}

#[test]
fn a_zero_warp_is_the_original_shading_in_every_style_and_layout() {
    // Catches: a warp applied whatever the strength (the strength factor dropped), the
    // specular term gated by the warped light instead of the light, a style whose light is
    // not the one the others use.
    let mut renderer = common::renderer();
    let relief = builtin::by_name("relief").unwrap();
    let sphere = builtin::by_name("sphere").unwrap();
    for (name, mesh) in [("relief", &relief), ("sphere", &sphere)] {
        for style in [Style::Phong, Style::Toon, Style::Gooch] {
            for passes in [PassLayout::Staged, PassLayout::Fused] {
                let mut p = params(Technique::None, passes, style);
                p.camera = Default::default(); // perspective, as render draws it
                let original = common::render(&mut renderer, mesh, &p);
                p.technique = Technique::LightWarping;
                p.light_warping.diffuse = 0.0;
                p.light_warping.specular = 0.0;
                let warped = common::render(&mut renderer, mesh, &p);
                let worst = original.color.iter().zip(&warped.color).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
                if worst > 0 {
                    let dir = common::dump_mismatch("light_warping_zero", SIZE, SIZE, &warped.color, &original.color);
                    panic!("{name} {style:?} {passes:?}: zero warp differs by {worst}/255 (images in {dir:?})");
                }
            }
        }
    }
    common::finish(renderer);
}

/// The reference's colour at pixel (i, j) of `out`, from the frame's own buffers.
fn reference_at(out: &RenderOutput, p: &RenderParams, i: u32, j: u32) -> (Vec3, lw::Warp) {
    let (n, _) = common::gbuffer_at(out, i, j);
    let [_, k_u, k_v, w] = common::curvature_at(out, i, j);
    let d = Descriptor { k_u, k_v, w, u: common::direction_at(out, i, j) };
    let s = Strengths {
        diffuse: p.light_warping.diffuse,
        specular: p.light_warping.specular,
        max_angle: p.light_warping.max_angle.to_radians(),
        curvature_scale: p.enhancement.curvature_scale,
    };
    let warp = lw::warp(n, Vec3::Z, &d, &s);
    let m = &p.material;
    let material = blinn_phong::Material {
        ambient: m.ambient.into(),
        diffuse: m.diffuse.into(),
        specular: m.specular.into(),
        shininess: m.shininess,
    };
    let lights: Vec<Light> =
        p.lights.iter().map(|l| Light { direction: l.direction.into(), color: l.color.into() }).collect();
    (lw::shade(n, Vec3::Z, &lights, &material, &warp), warp)
}

fn linear_at(out: &RenderOutput, i: u32, j: u32) -> Vec3 {
    let c = out.color_linear.as_ref().expect("linear colour read back");
    let k = 4 * (j * out.width + i) as usize;
    Vec3::new(c[k], c[k + 1], c[k + 2])
}

/// What one shape's comparison found, interior and rim apart.
#[derive(Default, Debug)]
struct Found {
    interior: usize,
    rim: usize,
    worst_interior: f32,
    worst_rim: f32,
    /// Interior pixels whose diffuse angle the clamp cut.
    clamped: usize,
    /// Interior pixels whose light turned by more than 0.05 rad.
    turned: usize,
}

/// Compares every covered pixel of `out` with the reference; `check` sees each interior
/// pixel's (view x, y, its warp).
fn compare(out: &RenderOutput, p: &RenderParams, mut check: impl FnMut(Vec2, &lw::Warp)) -> Found {
    let mut f = Found::default();
    for j in 0..out.height {
        for i in 0..out.width {
            let (n, depth) = common::gbuffer_at(out, i, j);
            if depth <= 0.0 {
                continue;
            }
            let (expected, warp) = reference_at(out, p, i, j);
            let error = (linear_at(out, i, j) - expected).abs().max_element();
            let w = common::curvature_at(out, i, j)[3];
            if w >= 0.999 && n.z >= 0.5 {
                f.interior += 1;
                f.worst_interior = f.worst_interior.max(error);
                f.clamped += (warp.unclamped_diffuse.abs() > warp.diffuse.abs() + 1e-4) as usize;
                f.turned += (warp.diffuse.abs() > 0.05) as usize;
                check(common::ortho_pixel_xy(out, i, j), &warp);
            } else {
                f.rim += 1;
                f.worst_rim = f.worst_rim.max(error);
            }
        }
    }
    f
}

fn dimple() -> Mesh {
    builtin::heightfield(1.0, 256, |q: Vec2| -0.2 * (-q.length_squared() / 0.18).exp())
}

#[test]
fn the_warped_light_turns_as_the_reference_says_toward_convex_centres_and_away_from_concave_ones() {
    // Catches (each tried): the warp's sign flipped in the shader (interior error 0.1,
    // and the sphere's light turns away from its centre); u's components swapped (the
    // sphere's error 0.05); the angle not clamped (the clamped pixels' error 0.02); the
    // specular lobe warped like the diffuse (h of the warped light) or not at all (the
    // highlight's pixels, error 0.01 to 0.05).
    let mut renderer = common::renderer();
    let shapes: [(&str, Mesh); 4] = [
        ("sphere", builtin::by_name("sphere").unwrap()),
        ("cylinder", builtin::by_name("cylinder").unwrap()),
        ("torus", builtin::by_name("torus").unwrap()),
        ("dimple", dimple()),
    ];
    for passes in [PassLayout::Staged, PassLayout::Fused] {
        for (name, mesh) in &shapes {
            let mut p = params(Technique::LightWarping, passes, Style::Phong);
            p.light_warping.diffuse = 2.0;
            p.light_warping.specular = 0.7;
            p.light_warping.max_angle = 20.0;
            p.enhancement.curvature_scale = 16.0;
            let out = common::render(&mut renderer, mesh, &p);
            let (mut toward, mut away, mut off_radial) = (0, 0, 0);
            let found = compare(&out, &p, |xy, warp| {
                match *name {
                    "sphere" => {
                        // Convex everywhere: the dominant curvature is radial and the light
                        // turns toward the centre of the disc.
                        assert!(warp.kappa <= 0.0, "{name}: concave kappa {} at {xy}", warp.kappa);
                        if xy.length() > 0.3 && warp.direction.truncate().normalize().dot(xy.normalize()).abs() < 0.98 {
                            off_radial += 1;
                        }
                        match lw::toward_centre(warp, -xy) {
                            Some(true) => toward += 1,
                            Some(false) => away += 1,
                            None => {}
                        }
                    }
                    "dimple" if xy.length() < 0.15 && warp.kappa > 0.0 => match lw::toward_centre(warp, -xy) {
                        Some(true) => toward += 1,
                        Some(false) => away += 1,
                        None => {}
                    },
                    _ => {}
                }
            });
            eprintln!("{name} {passes:?}: {found:?}, toward {toward}, away {away}, off radial {off_radial}");
            assert!(found.interior > 1000, "{name}: only {} interior pixels", found.interior);
            assert!(found.turned > 200, "{name}: the light turned on only {} pixels", found.turned);
            assert!(
                found.worst_interior <= 1e-4,
                "{name} {passes:?}: interior colour off the reference by {}",
                found.worst_interior
            );
            assert!(found.worst_rim <= 1e-4, "{name} {passes:?}: rim colour off the reference by {}", found.worst_rim);
            match *name {
                "sphere" => {
                    assert!(found.clamped > 100, "the clamp cut only {} pixels", found.clamped);
                    assert!(toward > 1000 && away == 0, "sphere: {toward} toward its centre, {away} away");
                    assert_eq!(off_radial, 0, "the sphere's dominant direction is radial");
                }
                "dimple" => assert!(away > 100 && toward == 0, "dimple floor: {toward} toward its centre, {away} away"),
                _ => {}
            }
        }
    }
    common::finish(renderer);
}

#[test]
fn the_mesh_estimator_has_no_direction_and_is_refused() {
    let out = common::gbshade(&[
        "render",
        "builtin:sphere",
        "--technique",
        "light-warping",
        "--estimator",
        "mesh",
        "--out",
        "target/test-output/never.png",
    ]);
    common::assert_exit(
        &out,
        2,
        "gbshade: error: --technique light-warping turns the light along the curvature's direction",
    );
}

#[test]
fn the_staged_shading_reads_what_the_curvature_pass_stored_for_it_without_a_read_back() {
    // Catches: the curvature pass storing k's terms and direction only for a read-back
    // (then the staged shading, colour alone, reads a 1 x 1 stand-in and does not warp),
    // and the fused and staged layouts warping differently.
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&builtin::by_name("sphere").unwrap()).unwrap();
    let mut p = params(Technique::LightWarping, PassLayout::Staged, Style::Phong);
    p.light_warping.diffuse = 2.0;
    let colour = |renderer: &mut gbshade::Renderer, p: &RenderParams, read_buffers| {
        let run = gbshade::RunOptions { read_buffers, ..Default::default() };
        renderer.render(&gpu_mesh, p, &run).unwrap().color
    };
    let read_back = colour(&mut renderer, &p, true);
    let staged = colour(&mut renderer, &p, false);
    let fused = colour(&mut renderer, &RenderParams { passes: PassLayout::Fused, ..p.clone() }, false);
    p.technique = Technique::None;
    let original = colour(&mut renderer, &p, false);
    let worst = |a: &[u8], b: &[u8]| a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
    assert!(worst(&read_back, &original) > 20, "the warp shows");
    assert_eq!(worst(&staged, &read_back), 0, "staged, colour alone, differs from the frame read back");
    assert!(worst(&fused, &staged) <= 1, "fused and staged differ by {}/255", worst(&fused, &staged));
    common::finish(renderer);
}
