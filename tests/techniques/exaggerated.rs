//! Exaggerated shading (`--technique exaggerated`, Rusinkiewicz, Burns, DeCarlo 2006) in
//! the GPU frame against its closed form and its CPU reference (src/reference/exaggerated.rs):
//!
//! - one scale on builtin:sphere, orthographic: n_0 is the G-buffer's normal and the light
//!   is the global light, so every pixel is k_a + k_d (k_0 (1/2 + 1/2 clamp(a n . l)) +
//!   k_b (1/2 + 1/2 n . l)) with n the analytic sphere's normal; interior and rim checked
//!   apart, each within the bound the tessellation implies (tests/frame/gbuffer_sphere.rs);
//! - four scales and two coloured lights on a relief with a sphere before it (depth jumps,
//!   so the depth-aware blur matters), perspective: every pixel's linear colour equals the
//!   CPU reference applied to the read-back G-buffer (its blur as the separable passes
//!   compute it, then the scales' terms);
//! - the same frame in tiles equals it in one piece (frame.rs tile_halo);
//! - its passes are listed and timed per scale; the styles it cannot serve are refused.
//!
//! Mutations caught (each tried by hand in glsl/include/shading.glsl or frame.rs):
//! - the clamp removed (`a * dot(n[i], l_next)` unclamped): the one-scale test (1.196 against
//!   0.800 at the first rim pixel it reaches);
//! - the projection's sign flipped (`l + dot(l, m) * m` in tangent_light): the multi-scale test;
//! - the moved light not renormalized (`return t;`): the multi-scale test;
//! - a scale's weight dropped (every term weighted by k_0, `exaggerated_weight(0)`): the
//!   multi-scale test;
//! - scales summed in the wrong order: each term's light from the finer scale
//!   (`n[max(i - 1, 0)]` for n[i + 1]), or the weights reversed
//!   (`exaggerated_weight(scales - 1 - i)`): the multi-scale test, both;
//! - the base term dropped: the one-scale test's k_b = 0.5 case;
//! - the halo without exaggerated shading's radius (exaggerated_halo returning 0): the
//!   tile test (colour off by 71/255).
//!
//! The measured values are in the messages each test prints.

use crate::common;

use gbshade::params::{RenderParams, Style, Technique};
use gbshade::reference::exaggerated::{self as reference, GBuffer};
use gbshade::scene::{builtin, DirectionalLight, Mesh, Projection};
use gbshade::{RenderOutput, RunOptions};
use glam::{Mat4, Vec3};

/// builtin:sphere's flat triangles lie within this of the unit sphere (tests/frame/gbuffer_sphere.rs).
const SAGITTA: f64 = 1.5e-4;

fn exaggerated(mut p: RenderParams, scales: u32, a: f32, base_weight: f32) -> RenderParams {
    p.technique = Technique::Exaggerated;
    p.exaggerated.scales = scales;
    p.exaggerated.exaggeration = a;
    p.exaggerated.base_weight = base_weight;
    p
}

fn linear_at(out: &RenderOutput, i: u32, j: u32) -> [f32; 4] {
    let c = out.color_linear.as_ref().expect("linear colour read back");
    let k = 4 * (j * out.width + i) as usize;
    c[k..k + 4].try_into().unwrap()
}

#[test]
fn one_scale_on_a_sphere_is_the_closed_form_interior_and_rim() {
    const SIZE: u32 = 200;
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    for (a, base_weight) in [(4.0f32, 0.0f32), (2.0, 0.5)] {
        let p = exaggerated(common::ortho_params(SIZE, SIZE), 1, a, base_weight);
        let out = common::render(&mut renderer, &mesh, &p);
        let l = Vec3::from(p.lights_in_use()[0].direction).as_dvec3();
        let (kd, ka) = (p.material.diffuse[0] as f64, p.material.ambient[0] as f64);
        let k0 = p.exaggerated.weights()[0] as f64;
        let kb = base_weight as f64;
        let (mut interior, mut rim) = ((0usize, 0.0f64), (0usize, 0.0f64));
        let mut clamped = 0;
        for j in 0..SIZE {
            for i in 0..SIZE {
                let xy = common::ortho_pixel_xy(&out, i, j).as_dvec2();
                let r2 = xy.length_squared();
                if common::gbuffer_at(&out, i, j).1 <= 0.0 || r2 >= 1.0 {
                    continue;
                }
                let nz = (1.0 - r2).sqrt();
                let n = xy.extend(nz);
                let nl = n.dot(l);
                let closed = k0 * (0.5 + 0.5 * (a as f64 * nl).clamp(-1.0, 1.0)) + kb * (0.5 + 0.5 * nl);
                let expected = ka + kd * closed;
                let got = linear_at(&out, i, j)[0] as f64;
                clamped += usize::from((a as f64 * nl).abs() > 1.0);
                // The G-buffer normal is off the analytic one by at most (g / n_z) sqrt(1 -
                // n_z^2) (+ float rounding); each term's slope in n . l is at most k a / 2.
                let dn = SAGITTA / nz * (1.0 - nz * nz).sqrt() + 1e-5;
                let bound = kd * dn * (k0 * a as f64 / 2.0 + kb / 2.0) + 2e-5;
                let error = (got - expected).abs();
                assert!(
                    error <= bound,
                    "a {a}, k_b {base_weight}, pixel ({i}, {j}), n_z {nz:.4}: {got} against the closed form {expected} (bound {bound:.2e})"
                );
                let side = if nz >= 0.2 { &mut interior } else { &mut rim };
                side.0 += 1;
                side.1 = side.1.max(error);
            }
        }
        // The disc has radius 1 / s pixels; about 4 % of it at n_z < 0.2.
        assert!(interior.0 > 20_000 && rim.0 > 500, "interior {} rim {} pixels", interior.0, rim.0);
        assert!(clamped > 1000, "the clamp engages at {clamped} pixels only");
        eprintln!(
            "a {a}, k_b {base_weight}: interior {} pixels within {:.2e}, rim (n_z < 0.2) {} pixels within {:.2e}",
            interior.0, interior.1, rim.0, rim.1
        );
    }
    common::finish(renderer);
}

/// The relief with a sphere before it (tests/frame/tiles.rs's scene): depth jumps in the blur.
fn scene() -> Mesh {
    let mut mesh = builtin::by_name("relief").unwrap();
    mesh.append_transformed(&builtin::sphere(0.35, 96, 48), Mat4::from_translation(Vec3::new(0.1, 0.05, 1.3)));
    mesh
}

fn multi_scale_params(width: u32, height: u32) -> RenderParams {
    let mut p = exaggerated(RenderParams { width, height, ..Default::default() }, 4, 4.0, 0.2);
    p.camera.zoom = 3.0;
    p.camera.pitch = 25.0;
    p.exaggerated.sigma = 1.5;
    p.lights = vec![
        DirectionalLight { direction: Vec3::new(-0.4, 0.6, 1.0).normalize().to_array(), color: [1.0, 0.9, 0.8] },
        DirectionalLight { direction: Vec3::new(0.7, -0.2, 0.5).normalize().to_array(), color: [0.2, 0.3, 0.6] },
    ];
    p
}

#[test]
fn several_scales_equal_the_cpu_reference_on_the_read_back_gbuffer() {
    let (width, height) = (128u32, 96u32);
    let mut renderer = common::renderer();
    let p = multi_scale_params(width, height);
    let out = common::render(&mut renderer, &scene(), &p);
    let g = GBuffer { texels: out.normal_depth.as_ref().unwrap(), width: width as usize, height: height as usize };
    let x = &p.exaggerated;
    let scales: Vec<_> = (1..x.scales)
        .map(|i| {
            let (radius, sigma) = (x.radius(i) as i64, x.blur_sigma(i) as f64);
            reference::blur_scale(&g, radius, sigma, true, p.enhancement.depth_threshold as f64)
        })
        .collect();
    let weights = x.weights().map(|k| k as f64);
    let (mut checked, mut worst, mut spread) = (0usize, 0.0f64, (f64::MAX, f64::MIN));
    for j in 0..height {
        for i in 0..width {
            let (n0, depth) = common::gbuffer_at(&out, i, j);
            let got = linear_at(&out, i, j);
            if depth <= 0.0 {
                continue;
            }
            let k = (j * width + i) as usize;
            let mut normals = vec![n0.as_dvec3().to_array()];
            normals.extend(scales.iter().map(|s| s[k].expect("covered")));
            for (c, &got_c) in got.iter().enumerate().take(3) {
                let light: f64 = p
                    .lights
                    .iter()
                    .map(|l| {
                        let dir = l.direction.map(|v| v as f64);
                        l.color[c] as f64
                            * reference::light(&normals, dir, x.exaggeration as f64, &weights, x.base_weight as f64)
                    })
                    .sum();
                let expected = p.material.ambient[c] as f64 + p.material.diffuse[c] as f64 * light;
                let error = (got_c as f64 - expected).abs();
                // float32: each scale's normal within 3e-5 (tests/techniques/enhanced_normals_cpu.rs
                // float_tolerance, 2e-5, and normalize), a term's slope a / 2 in it; the
                // lights' colours sum to at most 1.2 a channel.
                assert!(error <= 2e-4, "pixel ({i}, {j}) channel {c}: {got_c} against the reference {expected}");
                worst = worst.max(error);
                spread = (spread.0.min(expected), spread.1.max(expected));
            }
            checked += 1;
        }
    }
    assert!(checked > 5000, "only {checked} covered pixels");
    // Not trivially equal: the colour varies (measured: 0.50 to 0.80).
    assert!(spread.1 - spread.0 > 0.2, "the colour spans only {spread:?}");
    eprintln!("{checked} pixels within {worst:.2e} of the reference (linear colour {spread:.3?})");
    common::finish(renderer);
}

/// The pixels either rendering may decide otherwise under float rounding, dilated by the
/// halo (as tests/frame/tiles.rs `undecided`): where the two G-buffers see other triangles, or
/// (with the depth-aware blur) a tap within the coarsest radius lies at the threshold.
fn undecided(out: &RenderOutput, other: &RenderOutput, threshold: f32, depth_aware: bool) -> Vec<bool> {
    let (w, h) = (out.width as i32, out.height as i32);
    let (g, o) = (out.normal_depth.as_ref().unwrap(), other.normal_depth.as_ref().unwrap());
    let z = |x: i32, y: i32| g[4 * (y * w + x) as usize + 3];
    let reach = gbshade::frame::tile_halo(&out.plan) as i32;
    let mut edge = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = 4 * (y * w + x) as usize;
            let zc = z(x, y);
            let apart = (0..4).any(|c| (o[i + c] - g[i + c]).abs() > 1e-3);
            let at_threshold = depth_aware
                && zc > 0.0
                && (-reach..=reach).any(|dy| {
                    (-reach..=reach).any(|dx| {
                        let (tx, ty) = (x + dx, y + dy);
                        tx >= 0
                            && ty >= 0
                            && tx < w
                            && ty < h
                            && z(tx, ty) > 0.0
                            && ((z(tx, ty) - zc).abs() - threshold * zc).abs() < 1e-4 * zc
                    })
                });
            edge[(y * w + x) as usize] = apart || at_threshold;
        }
    }
    let mut mask = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            if edge[(y * w + x) as usize] {
                for yy in (y - reach).max(0)..=(y + reach).min(h - 1) {
                    for xx in (x - reach).max(0)..=(x + reach).min(w - 1) {
                        mask[(yy * w + xx) as usize] = true;
                    }
                }
            }
        }
    }
    mask
}

#[test]
fn tiled_frames_equal_the_frame_in_one_piece() {
    let (width, height) = (160u32, 120u32);
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&scene()).unwrap();
    let run = RunOptions { read_buffers: true, ..Default::default() };
    let (mut worst, mut most_skipped) = (0u8, 0usize);
    for projection in [Projection::Perspective, Projection::Ortho] {
        let mut p = multi_scale_params(width, height);
        p.camera.projection = projection;
        p.exaggerated.exaggeration = 20.0;
        // Without the depth-aware weight no tap's decision can flip under the G-buffer's
        // float rounding (with it, the relief's slopes put a tap at the threshold within
        // two halos of most pixels at this size, tests/frame/tiles.rs `undecided`); the halo is
        // what this test is about.
        p.enhancement.depth_aware_blur = false;
        let whole = renderer.render(&gpu_mesh, &p, &run).unwrap();
        assert_eq!(gbshade::frame::tile_halo(&whole.plan), p.exaggerated.radius(3));
        for (columns, rows) in [(2u32, 2u32), (3, 5)] {
            let tile = [width.div_ceil(columns), height.div_ceil(rows)];
            let tiled = renderer.render(&gpu_mesh, &RenderParams { tile, ..p.clone() }, &run).unwrap();
            assert_eq!(tiled.tiles.len() as u32, columns * rows);
            let skipped = undecided(&whole, &tiled, p.enhancement.depth_threshold, p.enhancement.depth_aware_blur);
            let skips = skipped.iter().filter(|&&s| s).count();
            assert!(skips * 2 < skipped.len(), "{projection:?} {columns}x{rows}: {skips} pixels undecided");
            let c = (0..whole.color.len())
                .filter(|&i| !skipped[i / 4])
                .map(|i| whole.color[i].abs_diff(tiled.color[i]))
                .max()
                .unwrap_or(0);
            assert!(c <= 1, "{projection:?}, {columns}x{rows} tiles: colour differs by {c}/255");
            worst = worst.max(c);
            most_skipped = most_skipped.max(skips);
        }
    }
    eprintln!("tiled against whole: colour within {worst}/255, at most {most_skipped} pixels skipped");
    common::finish(renderer);
}

#[test]
fn each_scale_is_a_timed_pass_of_its_own() {
    let mut renderer = common::renderer();
    let p = multi_scale_params(64, 48);
    let out = common::render(&mut renderer, &scene(), &p);
    let names: Vec<&str> = out.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
    let expected = [
        "gbuffer",
        "blur_h.scale1",
        "blur_v.scale1",
        "blur_h.scale2",
        "blur_v.scale2",
        "blur_h.scale3",
        "blur_v.scale3",
        "exaggerated",
        "shade",
    ];
    assert_eq!(names, expected);
    let listed = out.listing.to_string();
    assert!(
        listed.contains("writes scale_3 (as enhanced)") && listed.contains("exaggerated (as curvature)"),
        "{listed}"
    );
    // Each scale its own pipeline of the same pass, compiled for its radius.
    assert_eq!(out.plan.exaggerated_radii[..3], [5, 7, 9]);
    common::finish(renderer);
}

#[test]
fn the_styles_it_cannot_serve_are_refused() {
    for style in ["toon", "gooch", "curvature"] {
        let out = common::gbshade(&["render", "builtin:sphere", "--technique", "exaggerated", "--style", style]);
        common::assert_exit(&out, 2, &format!("--technique exaggerated does not serve --style {style}"));
    }
    assert!(gbshade::params::Exaggerated::serves(Style::Depth));
}
