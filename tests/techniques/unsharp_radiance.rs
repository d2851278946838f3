//! 3D unsharp masking (`--technique unsharp-radiance`, the post-shading stage of frame.rs):
//! the GPU passes (unsharp_h, unsharp_v, composite) against the CPU reference
//! (gbshade::reference::unsharp, itself tested against the closed form of a blurred step)
//! on real frames, read back before (`RenderOutput::radiance`) and after (`color_linear`);
//! a depth jump that must not bleed; gain 0 against `--technique none`; the buffer views
//! refused.
//!
//! Mutations these catch (each tried, in the shaders; the messages they gave):
//! - the gain's sign flipped in unsharp_v.comp (`l - gain (l - low)`): "Phong Fused: GPU
//!   and reference differ by 1";
//! - the blur not normalized by its weights (`low = sum` in unsharp_v.comp): "differ by 1"
//!   and "the front surface changed by 0.698 across the silhouette";
//! - the depth test dropped (unsharp_h and unsharp_v keeping every covered tap): "the front
//!   surface changed by 0.302 across the silhouette", and the frame "differ by 0.347";
//! - the two halves' radius apart (unsharp_v summing POST_RADIUS - 1 rows against the h
//!   pass's POST_RADIUS taps): "differ by 0.0034", over the 1e-4 bound;
//! - the composite skipping the clamp (composite.frag writing c as it is): "differ by
//!   1.07" (the frame has hundreds to thousands of channels outside [0, 1] before the
//!   clamp, checked), and gain 0 against none by 255/255.

use crate::common;

use gbshade::params::{PassLayout, RenderParams, Style, Technique};
use gbshade::reference::unsharp::{composite, unsharp_mask, Frame, Unsharp};
use gbshade::scene::{builtin, Mesh};
use gbshade::{RenderOutput, RunOptions};
use glam::{Mat4, Vec3};

fn read_back() -> RunOptions {
    RunOptions { read_buffers: true, ..Default::default() }
}

/// The CPU reference's clamped result for a frame the GPU rendered, from what it read
/// back: its radiance (the stage's input) and its G-buffer's depth, with the frame's
/// parameters.
fn reference(out: &RenderOutput, p: &RenderParams) -> (Vec<f32>, Vec<f32>) {
    let radiance = out.radiance.as_ref().expect("the radiance is read back");
    let depth: Vec<f32> = out.normal_depth.as_ref().unwrap().chunks_exact(4).map(|g| g[3]).collect();
    let frame = Frame { width: out.buffer_width as usize, height: out.buffer_height as usize, radiance, depth: &depth };
    let u = Unsharp { gain: p.unsharp.gain, sigma: p.unsharp.sigma, depth_threshold: p.enhancement.depth_threshold };
    let post = unsharp_mask(&frame, &u);
    (composite(&post), post)
}

fn worst(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// On the relief in perspective, each lighting style, both layouts: the GPU's linear colour
/// is the reference's within 1e-4 (float rounding of the same sums in the same order; the
/// largest seen is 7.7e-7), and its 8-bit colour the reference's encoded within 1/255.
/// Not trivially: the enhancement moves thousands of channels by more than 0.05, and the
/// reference clamps hundreds (Gooch 493, Blinn-Phong thousands).
#[test]
fn the_gpu_passes_equal_the_cpu_reference_on_a_real_frame() {
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&builtin::by_name("relief").unwrap()).unwrap();
    for style in [Style::Phong, Style::Toon, Style::Gooch] {
        for passes in [PassLayout::Fused, PassLayout::Staged] {
            let case = format!("{style:?} {passes:?}");
            let mut p = RenderParams {
                width: 160,
                height: 120,
                technique: Technique::UnsharpRadiance,
                passes,
                ..Default::default()
            };
            p.style.style = style;
            p.unsharp.gain = 2.5;
            p.unsharp.sigma = 2.0;
            p.camera.zoom = 1.6;
            let out = renderer.render(&gpu_mesh, &p, &read_back()).unwrap();
            let (expected, post) = reference(&out, &p);
            let gpu = out.color_linear.as_ref().unwrap();
            let d = worst(gpu, &expected);
            assert!(d < 1e-4, "{case}: GPU and reference differ by {d}");
            let encoded = gbshade::srgb::srgb8_from_linear(&expected);
            let c = out.color.iter().zip(&encoded).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
            assert!(c <= 1, "{case}: the colour differs from the reference's by {c}/255");
            let radiance = out.radiance.as_ref().unwrap();
            let moved = gpu.iter().zip(radiance).filter(|(a, b)| (*a - *b).abs() > 0.05).count();
            let clamped = post.iter().enumerate().filter(|(i, v)| i % 4 != 3 && !(0.0..=1.0).contains(*v)).count();
            eprintln!("{case}: GPU against reference {d:e}, colour {c}/255, {moved} channels moved, {clamped} clamped");
            assert!(moved > 1000 && clamped > 100, "{case}: {moved} channels moved, {clamped} clamped");
        }
    }
    common::finish(renderer);
}

/// A near square in front of a far one tilted away from the light (so their radiances
/// differ by more than 0.2), orthographic: each surface is flat under a directional light,
/// so its radiance is constant, and the depth-aware blur keeps each to itself: the output
/// is the radiance everywhere (within 1e-5), at the silhouette too. The same frame through
/// the reference with the depth test off (threshold 1e9) shows the halo that would be there
/// (more than 0.05), so the scene can show a bleed.
#[test]
fn a_depth_jump_does_not_bleed() {
    let mut renderer = common::renderer();
    let mut mesh = Mesh::default();
    let tilt = Mat4::from_translation(Vec3::new(0.0, 0.0, -1.5)) * Mat4::from_rotation_y(0.9);
    mesh.append_transformed(&builtin::plane(1.0, 4), tilt);
    mesh.append_transformed(&builtin::plane(0.35, 2), Mat4::from_translation(Vec3::new(0.0, 0.0, 0.5)));
    let gpu_mesh = renderer.upload(&mesh).unwrap();
    let mut p = common::ortho_params(160, 120);
    p.technique = Technique::UnsharpRadiance;
    p.unsharp.gain = 2.0;
    p.unsharp.sigma = 3.0;
    let out = renderer.render(&gpu_mesh, &p, &read_back()).unwrap();
    let radiance = out.radiance.as_ref().unwrap();
    let gpu = out.color_linear.as_ref().unwrap();
    let depth: Vec<f32> = out.normal_depth.as_ref().unwrap().chunks_exact(4).map(|g| g[3]).collect();
    let far_pixel = (0..depth.len()).max_by(|&a, &b| depth[a].total_cmp(&depth[b])).unwrap();
    let (near, far) = (depth[60 * 160 + 80], depth[far_pixel]);
    assert!(near > 0.0 && far > near * 1.2, "the two surfaces: near {near}, far {far}");
    let (ln, lf) = (radiance[4 * (60 * 160 + 80)], radiance[4 * far_pixel]);
    assert!((ln - lf).abs() > 0.2, "their radiances {ln} and {lf} are too alike to show a bleed");
    let (mut front, mut back) = (0f32, 0f32);
    for (i, &z) in depth.iter().enumerate() {
        for c in 0..3 {
            let d = (gpu[4 * i + c] - radiance[4 * i + c].clamp(0.0, 1.0)).abs();
            if z > 0.0 && z < near * 1.1 {
                front = front.max(d);
            } else if z > 0.0 {
                back = back.max(d);
            }
        }
    }
    assert!(front < 1e-5, "the front surface changed by {front} across the silhouette");
    assert!(back < 1e-5, "the far surface changed by {back} beside the silhouette");
    // The halo the depth test prevents.
    let frame = Frame { width: 160, height: 120, radiance, depth: &depth };
    let u = Unsharp { gain: 2.0, sigma: 3.0, depth_threshold: 1e9 };
    let bled = worst(&composite(&unsharp_mask(&frame, &u)), &composite(radiance));
    eprintln!("depth jump: front {front:e}, far {back:e}; the reference without the depth test {bled}");
    assert!(bled > 0.05, "without the depth test the reference changes only by {bled}");
    common::finish(renderer);
}

/// Gain 0 is the original shading: the colour of `--technique unsharp-radiance
/// --unsharp-gain 0` equals `--technique none`'s within 1/255 in each lighting style
/// (measured: equal), while the default gain does not.
#[test]
fn gain_zero_equals_the_original_shading() {
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&builtin::by_name("relief").unwrap()).unwrap();
    for style in [Style::Phong, Style::Toon, Style::Gooch] {
        let mut none = RenderParams { width: 128, height: 96, technique: Technique::None, ..Default::default() };
        none.style.style = style;
        let mut zero = RenderParams { technique: Technique::UnsharpRadiance, ..none.clone() };
        zero.unsharp.gain = 0.0;
        let enhanced = RenderParams { technique: Technique::UnsharpRadiance, ..none.clone() };
        let [a, b, e] = [none, zero, enhanced].map(|p| renderer.render(&gpu_mesh, &p, &RunOptions::default()).unwrap());
        let d = a.color.iter().zip(&b.color).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        let moved = a.color.iter().zip(&e.color).filter(|(x, y)| x.abs_diff(**y) > 4).count();
        eprintln!("{style:?}: gain 0 against none {d}/255; the default gain moved {moved} bytes");
        assert!(d <= 1, "{style:?}: gain 0 differs from the original shading by {d}/255");
        assert!(moved > 100, "{style:?}: the default gain changed only {moved} bytes");
    }
    common::finish(renderer);
}

/// The buffer views are not a radiance: refused with a message, exit 2.
#[test]
fn buffer_views_are_refused() {
    for style in ["normals", "curvature", "depth"] {
        let out = common::gbshade(&[
            "render",
            "--model",
            "builtin:sphere",
            "--size",
            "32x24",
            "--technique",
            "unsharp-radiance",
            "--style",
            style,
            "--out",
            "/dev/null",
        ]);
        common::assert_exit(&out, 2, "--technique unsharp-radiance works on the shaded radiance");
    }
}
