//! The per-pass GPU times tile the frame: in every measured frame the passes add up to the
//! frame time (within 1 %), each pass takes a positive time, and the GPU frame is no longer
//! than the CPU's submit-to-fence wall time of that frame. Behaviour only: no thresholds on
//! speed.
//!
//! Mutations this catches:
//! - a pass timed from its own begin timestamp (`ticks[2 i]` instead of the previous pass's
//!   end in `GpuTimer::read`): the barriers between passes and lavapipe's late begin
//!   timestamps then fall outside every pass, and the passes add up to less than the frame
//!   (tried: at 320x240 on lavapipe the RS frame's passes came to 2.8 % under it, the
//!   tiling check failed; at 96x72 only 1.1 %, hence the larger image);
//! - a scope whose pass records nothing, or timestamps read in the wrong order (a zero or
//!   wrapped-around time: the positivity and wall-time checks fail);
//! - a wrong timestamp unit (period not applied as ns per tick, ms off by 1000x: the GPU
//!   frame exceeds the wall time, or on a device whose period is not 1, any scaling error);
//! - `RenderOutput` samples that do not match the measured frames (counts, order of passes).
//!
//! Not caught: a pass recorded before the first or after the last scope; its cost falls
//! outside the frame time, which stays below the wall time either way (pass_plan.rs checks
//! which scopes a frame has).
//!
//! The trace (src/trace.rs, `--trace`): the GPU's frames on the CPU's clock through the
//! calibration, each inside its own submit-to-wait span; see its test for the mutations.

mod common;

use gbshade::params::{RenderParams, Style, Technique};
use gbshade::scene::builtin;
use gbshade::RunOptions;

#[test]
fn pass_times_tile_the_frame_and_fit_in_its_wall_time() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").expect("the builtin sphere");
    let gpu_mesh = renderer.upload(&mesh).expect("upload");
    let run = RunOptions { warmup: 1, frames: 3, read_buffers: false };
    let mut cases: Vec<(String, RenderParams)> = [Technique::None, Technique::Normal, Technique::Rs, Technique::Gbs]
        .into_iter()
        .map(|technique| {
            (format!("{technique:?}"), RenderParams { width: 320, height: 240, technique, ..Default::default() })
        })
        .collect();
    let mut curvature = RenderParams { width: 320, height: 240, ..Default::default() };
    curvature.style.style = Style::Curvature;
    cases.push(("curvature view".into(), curvature));

    for (label, params) in &cases {
        let out = renderer.render(&gpu_mesh, params, &run).expect("render");
        assert_eq!(out.frame_times.len(), run.frames as usize, "{label}: one sample per measured frame");
        assert_eq!(out.wall_ms.len(), run.frames as usize, "{label}: one wall time per measured frame");
        assert_eq!(out.timings.frames, run.frames as usize, "{label}: the report covers the measured frames");
        let names: Vec<&str> = out.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
        assert!(names.len() >= 2, "{label}: at least the G-buffer and shading passes are timed, got {names:?}");
        for (i, (frame, &wall)) in out.frame_times.iter().zip(&out.wall_ms).enumerate() {
            let frame_names: Vec<&str> = frame.passes.iter().map(|p| p.name).collect();
            assert_eq!(frame_names, names, "{label}, frame {i}: the same passes in the same order");
            for p in &frame.passes {
                assert!(p.ms > 0.0 && p.ms.is_finite(), "{label}, frame {i}: pass {} took {} ms", p.name, p.ms);
            }
            let sum: f64 = frame.passes.iter().map(|p| p.ms).sum();
            assert!(
                (sum - frame.frame_ms).abs() <= 0.01 * frame.frame_ms,
                "{label}, frame {i}: the passes add up to {sum:.4} ms, the frame is {:.4} ms ({:?})",
                frame.frame_ms,
                frame.passes
            );
            // 1 microsecond of slack for the timestamp tick, not for speed.
            assert!(
                frame.frame_ms <= wall + 1e-3,
                "{label}, frame {i}: GPU frame {:.4} ms is longer than its submit-to-fence wall time {wall:.4} ms",
                frame.frame_ms
            );
        }
    }
    drop(gpu_mesh);
    common::finish(renderer);
}

/// Each pass recorded alone (Renderer::render_passes_alone) runs under validation,
/// submitted repeatedly, for both layouts: the same passes as the frame, each timed
/// (positive), with its inputs kept from the full frame.
#[test]
fn passes_alone_are_the_frames_passes_and_validate() {
    use gbshade::params::PassLayout;
    let mut renderer = common::renderer();
    let mesh = renderer.upload(&gbshade::scene::builtin::by_name("sphere").unwrap()).unwrap();
    for passes in [PassLayout::Staged, PassLayout::Fused] {
        let params = gbshade::RenderParams { width: 160, height: 120, passes, ..Default::default() };
        let run = gbshade::RunOptions { warmup: 1, frames: 2, read_buffers: false };
        let frame = renderer.render(&mesh, &params, &run).unwrap();
        let alone = renderer.render_passes_alone(&mesh, &params, &run).unwrap();
        let frame_names: Vec<&str> = frame.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
        let alone_names: Vec<&str> = alone.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(alone_names, frame_names, "{passes:?}");
        assert!(alone.iter().all(|(_, s)| s.median > 0.0), "{passes:?}: {alone:?}");
    }
    common::finish(renderer);
}

/// Variants prepared into frame slots of their own (Renderer::prepare_variants) and
/// measured in interleaved rounds (bench::interleave): each variant's image equals a plain
/// render of it, every round runs each variant once, each variant gets one frame a round,
/// its passes tile its frame, and the run stops at the rounds asked for. Under validation.
///
/// Caught (tried): a variant's frame submitted from the next variant's slot (its passes
/// list is the other's); every variant's image read from the first slot's targets (GBS's
/// image 97/255 from a plain render); a prepared frame not keeping the mesh's curvature it
/// draws (RS's kernel replaces it: validation reports the destroyed buffer, or the process
/// crashes). Also: a round skipping a variant (frame counts).
#[test]
fn interleaved_variants_render_their_own_frames_and_alternate() {
    use gbshade::bench::interleave::{self, Settings, Stop};
    let mut renderer = common::renderer();
    let mesh = renderer.upload(&builtin::by_name("torus").unwrap()).unwrap();
    // RS at another kernel than GBS's: the mesh's curvature is smoothed over another
    // radius for it, and replaced, after GBS's frame was recorded to draw the first.
    let variants: Vec<RenderParams> = [(Technique::None, 5), (Technique::Gbs, 5), (Technique::Rs, 3)]
        .into_iter()
        .map(|(technique, kernel)| {
            let mut p = RenderParams { width: 96, height: 72, technique, ..Default::default() };
            p.enhancement.kernel = kernel;
            p
        })
        .collect();
    let alone: Vec<_> = variants.iter().map(|p| renderer.render(&mesh, p, &RunOptions::default()).unwrap()).collect();
    let mut prepared = renderer.prepare_variants(&mesh, &variants).unwrap();
    let settings = Settings { warmup: 1, frames: 7, ..Default::default() };
    let mut seen = 0;
    let run = interleave::measure(&mut prepared, &settings, |rounds, _| seen = rounds).unwrap();
    assert_eq!((run.rounds(), seen, &run.stop), (7, 7, &Stop::Frames));
    for order in &run.order {
        let mut sorted = order.clone();
        sorted.sort();
        assert_eq!(sorted, [0, 1, 2], "a round runs every variant once: {order:?}");
    }
    for (i, params) in variants.iter().enumerate() {
        assert_eq!(run.frames[i].len(), 7, "{:?}", params.technique);
        let out = prepared.output(i, run.frames[i].clone(), run.wall_ms[i].clone()).unwrap();
        let names: Vec<&str> = out.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
        let alone_names: Vec<&str> = alone[i].timings.passes.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, alone_names, "{:?}: the variant's own passes", params.technique);
        for f in &run.frames[i] {
            let sum: f64 = f.passes.iter().map(|p| p.ms).sum();
            assert!((sum - f.frame_ms).abs() <= 0.01 * f.frame_ms, "{:?}: {f:?}", params.technique);
        }
        let worst = out.color.iter().zip(&alone[i].color).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
        assert_eq!(worst, 0, "{:?}: the interleaved image differs from a plain render", params.technique);
    }
    let summary = interleave::summarize(&run);
    assert!(summary[0].ratio_to_first.is_none() && summary[1].ratio_to_first.is_some());
    assert!(summary[1].frame.ci_exact, "7 frames give a 95 % interval");
    // With a precision no 7 frames of lavapipe reach and a round limit: the limit stops it
    // and names what is short.
    let strict = Settings { warmup: 0, frames: 6, precision: Some(1e-9), max_frames: 8, ..Default::default() };
    let run = interleave::measure(&mut prepared, &strict, |_, _| {}).unwrap();
    match &run.stop {
        Stop::Limit { short } => assert!(run.rounds() == 8 && !short.is_empty(), "{short:?}"),
        other => panic!("stopped for {other:?}"),
    }
    drop(prepared);
    drop(mesh);
    common::finish(renderer);
}

/// The trace of a render on the shared renderer: lavapipe offers calibrated timestamps
/// and gbshade enables them; each of 3 frames, and each of its passes, lies within that
/// frame's submit-to-fence-wait span on the CPU's clock (widened by the deviation the
/// driver states for the calibration, 1 ns on lavapipe); the passes' slices tile the
/// frame (sum within 1 %, each from the previous one's end) and are the passes the timing
/// report names; frames follow each other; a tiled frame gives each tile's frames.
///
/// Mutations this catches (tried by hand, each failed the test):
/// - ticks mapped without the calibration's CPU time (`Calibration::to_cpu_ns` returning
///   only the ticks since the pair times the period): the frames lay 1.5e9 us before their
///   spans;
/// - the calibration not enabled in src/gpu/context.rs (`choose` not called): the device
///   check fails (and the file would say "not calibrated");
/// - a pass slice drawn from its own begin timestamp (`FrameTicks` carrying each scope's
///   begin and the trace starting each pass there; lavapipe writes a compute pass's begin
///   late): the passes summed to 61.06 ms of a 62.63 ms frame, 2.5 % short.
///
/// Not caught here: the timestamp period (1 ns a tick on lavapipe), nor device ticks taken
/// as CPU nanoseconds with the pair ignored (lavapipe's DEVICE domain is CLOCK_MONOTONIC);
/// the unit tests of src/trace.rs and src/gpu/calibration.rs map a period of 2.5 and an
/// offset pair.
#[test]
fn traced_frames_lie_in_their_submit_to_wait_spans_on_the_calibrated_clock() {
    let mut renderer = common::renderer();
    let calibrated = renderer.gpu().calibrated_timestamps.as_ref().map(|c| (c.extension, c.host_domain_name()));
    assert!(calibrated.is_some(), "{} offers calibrated timestamps with CLOCK_MONOTONIC", renderer.device_name());
    let pair = renderer.gpu().calibrate().expect("a calibration pair").expect("calibrated");
    assert!(pair.max_deviation_ns.is_some(), "the driver states the pair's deviation");
    let gpu_mesh = renderer.upload(&builtin::by_name("sphere").unwrap()).expect("upload");
    let run = RunOptions { warmup: 0, frames: 3, read_buffers: false };
    let params = RenderParams { width: 64, height: 48, technique: Technique::Gbs, ..Default::default() };
    gbshade::trace::start("gbshade test");
    let whole = renderer.render(&gpu_mesh, &params, &run);
    // 4 tiles of 32x24 (with their halos), each rendered 3 times.
    let tiled = renderer.render(&gpu_mesh, &RenderParams { tile: [32, 24], ..params.clone() }, &run);
    let trace = gbshade::trace::take().expect("the trace started above");
    let (whole, tiled) = (whole.expect("render"), tiled.expect("tiled render"));
    let trace = common::trace::Trace::parse(trace.to_json());
    eprintln!("calibration: {calibrated:?}, stated deviation {} ns", trace.deviation_us() * 1e3);
    let frames = trace.frames();
    assert_eq!(frames.len(), 3 + 3 * tiled.tiles.len(), "3 frames whole and 3 for each of {} tiles", tiled.tiles.len());
    assert!(tiled.tiles.len() > 1, "the tiled render has tiles");
    let names: Vec<String> = whole.timings.passes.iter().map(|(n, _)| n.clone()).collect();
    for (i, passes) in common::trace::Trace::pass_names(&frames).iter().enumerate() {
        assert_eq!(passes, &names, "frame {i}: the passes as the timing report names them");
    }
    // The trace's frames are the times the report summarizes (to the file's 1 ns).
    for (frame, times) in frames.iter().zip(&whole.frame_times) {
        let us = frame.slice.end - frame.slice.ts;
        assert!((us - times.frame_ms * 1e3).abs() <= 2e-3, "{us} us against {} ms", times.frame_ms);
    }
    drop(gpu_mesh);
    common::finish(renderer);
}
