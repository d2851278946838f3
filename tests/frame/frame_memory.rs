//! A frame allocates what its plan uses (frame.rs `TARGETS`: each row says when it is used
//! and when read back): the bytes a pixel for each technique and layout at the defaults
//! (deterministic numbers, not timings), the outputs unchanged by what is allocated, and a
//! renderer that changes size or plan holding only the current frame's targets.
//!
//! Mutations these catch (each tried): `curvature_k` used only with the float buffers read
//! back (its row's `used`: the staged shading then reads a 1 x 1 stand-in, the colour
//! differs without --dump: "Gbs Fused ShapeOperator x1: 6984 colour bytes differ");
//! curvature_v storing k into curvature_k only under FLAG_STORE_FOR_READBACK ("Gbs Staged
//! Hessian x1: 6978 colour bytes differ"); the partial sums' row used always (RS fused
//! at 80 bytes a pixel); `Renderer::record_frame` keeping the targets while only the
//! needs change (the mixed-sizes test: the next frame reads back a buffer its targets
//! lack, an error).

use crate::common;

use gbshade::frame::{FrameNeeds, Targets};
use gbshade::params::{Estimator, PassLayout, RenderParams, Technique};
use gbshade::scene::builtin;
use gbshade::RunOptions;

/// The bytes a pixel the issue (23) allows at the defaults without --dump: before it every
/// frame took 260.
fn budget(technique: Technique) -> u64 {
    match technique {
        Technique::Gbs => 100,
        Technique::Rs => 70,
        // Staged, the curvature's terms and direction for the shading (32 bytes).
        Technique::LightWarping => 100,
        _ => 30,
    }
}

#[test]
fn bytes_a_pixel_at_the_defaults_are_within_the_budget() {
    for technique in [Technique::Gbs, Technique::Rs, Technique::None, Technique::LightWarping] {
        for passes in [PassLayout::Fused, PassLayout::Staged] {
            let params = RenderParams { technique, passes, ..Default::default() };
            let (_, _, needs) = FrameNeeds::for_params(&params, false).unwrap();
            let per_pixel = Targets::bytes_per_pixel(&needs);
            eprintln!("{technique:?} {passes:?}: {per_pixel} bytes a pixel");
            assert!(per_pixel <= budget(technique), "{technique:?} {passes:?}: {per_pixel} bytes a pixel");
            // The memory check counts the same bytes: the pixels times that, plus the
            // unused targets' 1 x 1 stand-ins.
            let (w, h) = (1920u64, 1080u64);
            let stand_ins = Targets::bytes(0, 0, &needs);
            assert_eq!(Targets::bytes(w as u32, h as u32, &needs), w * h * per_pixel + stand_ins);
        }
    }
    // 3D unsharp masking: none's 28 plus the post-shading stage's radiance and result and
    // its own row sums, 16 each, in either layout (its targets are used by no other plan).
    for passes in [PassLayout::Fused, PassLayout::Staged] {
        let params = RenderParams { technique: Technique::UnsharpRadiance, passes, ..Default::default() };
        let (_, _, needs) = FrameNeeds::for_params(&params, false).unwrap();
        assert_eq!(Targets::bytes_per_pixel(&needs), 28 + 3 * 16, "unsharp-radiance {passes:?}");
    }
    // 3D gradient enhancement: none's 28, the stage's radiance and the field's divergence
    // (16 each), and the Poisson solver's levels: four RGBA32F images a level over a
    // pyramid down to 1 x 1 (64 x 4/3, about 85 bytes a pixel), which the memory check must
    // count though they are not rows of TARGETS (without them the estimate is 60).
    let params = RenderParams { technique: Technique::Gradient, ..Default::default() };
    let (w, h, needs) = FrameNeeds::for_params(&params, false).unwrap();
    let per_pixel = Targets::bytes_per_pixel(&needs);
    assert!((28 + 2 * 16 + 85..=28 + 2 * 16 + 88).contains(&per_pixel), "gradient: {per_pixel} bytes a pixel");
    let levels = Targets::sizes(w, h, &needs).into_iter().find(|s| s.name == "poisson_levels").expect("listed");
    assert!(levels.image_bytes >= 64 * w as u64 * h as u64, "{levels:?}");
    // The float buffers read back cost more, as they should (the G-buffer's readback alone
    // is 16 bytes a pixel).
    let (_, _, dump) = FrameNeeds::for_params(&RenderParams::default(), true).unwrap();
    let (_, _, plain) = FrameNeeds::for_params(&RenderParams::default(), false).unwrap();
    assert!(Targets::bytes_per_pixel(&dump) >= Targets::bytes_per_pixel(&plain) + 16);
    // Supersampled: the linear colour is read back instead of the 8-bit one, at the passes'
    // size (N x N times the pixels).
    let ss = RenderParams { width: 100, height: 50, supersample: 2, ..Default::default() };
    let (w, h, needs) = FrameNeeds::for_params(&ss, false).unwrap();
    assert_eq!((w, h), (200, 100));
    let sizes = Targets::sizes(w, h, &needs);
    let color = sizes.iter().find(|s| s.name == "color").unwrap();
    let linear = sizes.iter().find(|s| s.name == "color_linear").unwrap();
    assert_eq!((color.readback_bytes, linear.readback_bytes), (0, 16 * 200 * 100));
}

/// What a frame allocates does not change what it outputs: the colour of a frame that
/// reads back only its colour (fewest targets, R32F k for the staged shading) equals, bit
/// for bit, the colour of the same frame reading every float buffer back (every target
/// at full size), for every technique, estimator and layout, and supersampled.
#[test]
fn the_colour_does_not_depend_on_what_is_read_back() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("relief").unwrap();
    let gpu_mesh = renderer.upload(&mesh).unwrap();
    let mut cases = Vec::new();
    for technique in [Technique::Gbs, Technique::Rs, Technique::None, Technique::LightWarping] {
        for passes in [PassLayout::Fused, PassLayout::Staged] {
            for estimator in Estimator::ALL {
                if technique == Technique::LightWarping && !estimator.has_direction() {
                    continue; // refused: light warping needs the curvature's direction
                }
                let mut p = RenderParams { width: 96, height: 72, technique, passes, ..Default::default() };
                p.enhancement.estimator = estimator;
                cases.push(p);
            }
        }
    }
    cases.push(RenderParams {
        width: 48,
        height: 36,
        supersample: 2,
        passes: PassLayout::Staged,
        ..Default::default()
    });
    // The post-shading stage: its composite writes the colour whether or not the linear
    // colour is read back (and supersampled, where the host filters that down).
    for supersample in [1, 2] {
        cases.push(RenderParams {
            width: 48,
            height: 36,
            supersample,
            technique: Technique::UnsharpRadiance,
            ..Default::default()
        });
    }
    for p in cases {
        let case = format!("{:?} {:?} {:?} x{}", p.technique, p.passes, p.enhancement.estimator, p.supersample);
        let plain = renderer.render(&gpu_mesh, &p, &RunOptions::default()).unwrap();
        let dumped = renderer.render(&gpu_mesh, &p, &RunOptions { read_buffers: true, ..Default::default() }).unwrap();
        assert!(plain.curvature.is_none() && plain.normal_depth.is_none(), "{case}: nothing but the colour read back");
        let differing = plain.color.iter().zip(&dumped.color).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{case}: {differing} colour bytes differ with the float buffers read back");
        // Not trivially equal: the scaled techniques' colour depends on k.
        if matches!(p.technique, Technique::Gbs | Technique::Rs) {
            let k = dumped.curvature.as_ref().unwrap();
            assert!(k.chunks_exact(4).filter(|c| c[0].abs() > 0.05).count() > 50, "{case}: no curvature");
        }
    }
    common::finish(renderer);
}

/// The bytes the allocator holds for targets (their images and readback buffers: every
/// allocation named after a row of frame.rs's TARGETS), and how many allocations.
fn target_allocations(renderer: &gbshade::Renderer) -> (u64, usize) {
    let names: Vec<&str> = Targets::sizes(1, 1, &FrameNeeds::for_params(&RenderParams::default(), false).unwrap().2)
        .iter()
        .map(|s| s.name)
        .collect();
    let report = renderer.gpu().allocator.lock().unwrap().generate_report();
    let ours: Vec<u64> = report
        .allocations
        .iter()
        .filter(|a| names.contains(&a.name.trim_end_matches(".readback")))
        .map(|a| a.size)
        .collect();
    (ours.iter().sum(), ours.len())
}

/// A batch of mixed sizes and plans (what `gbshade batch` and the window's resizes do: one
/// renderer, frame after frame) holds only the current frame's targets: after a large
/// frame, a small one's allocations are the small one's bytes (within the allocator's
/// alignment: at most 64 KiB an allocation), not the large one's.
#[test]
fn a_batch_of_mixed_sizes_holds_only_the_current_frames_targets() {
    let mut renderer = common::fresh_renderer();
    let mesh = builtin::by_name("torus").unwrap();
    let gpu_mesh = renderer.upload(&mesh).unwrap();
    let frames = [
        (RenderParams { width: 640, height: 480, ..Default::default() }, true),
        (RenderParams { width: 64, height: 48, ..Default::default() }, false),
        (RenderParams { width: 320, height: 240, technique: Technique::None, ..Default::default() }, false),
        (RenderParams { width: 320, height: 240, ..Default::default() }, true),
        (RenderParams { width: 32, height: 32, technique: Technique::Rs, ..Default::default() }, false),
    ];
    let mut largest = 0;
    for (p, read_buffers) in frames {
        renderer.render(&gpu_mesh, &p, &RunOptions { read_buffers, ..Default::default() }).unwrap();
        let (w, h, needs) = FrameNeeds::for_params(&p, read_buffers).unwrap();
        let sizes = Targets::sizes(w, h, &needs);
        let expected: u64 = sizes.iter().map(|s| s.image_bytes + s.readback_bytes).sum();
        let count = sizes.len() + sizes.iter().filter(|s| s.readback_bytes > 0).count();
        let (held, allocations) = target_allocations(&renderer);
        let case = format!("{}x{} {:?} read_buffers {read_buffers}", p.width, p.height, p.technique);
        eprintln!("{case}: targets {expected} bytes, the allocator holds {held} in {allocations} allocations");
        assert_eq!(allocations, count, "{case}: one allocation a target and a readback buffer");
        assert!(held >= expected && held <= expected + 65536 * count as u64, "{case}: holds {held}, needs {expected}");
        largest = largest.max(held);
    }
    assert!(
        target_allocations(&renderer).0 * 100 < largest,
        "the last, smallest frame holds a small part of the first"
    );
    common::finish(renderer);
}
