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
//! The trace (src/gpu/trace.rs, `--trace`): the GPU's frames on the CPU's clock through the
//! calibration, each inside its own submit-to-wait span; see its test for the mutations.
//! The tests after the first two are `--stats`'s: each pass's pipeline statistics against
//! the work it must do (exact counts, no thresholds); each names the mutations it caught.

mod common;

use gbshade::gpu::PassCounters;
use gbshade::params::{Estimator, PassLayout, RenderParams, Style, Technique};
use gbshade::passes::compute::Invocation;
use gbshade::scene::builtin;
use gbshade::{RenderOutput, RunOptions};

#[test]
fn pass_times_tile_the_frame_and_fit_in_its_wall_time() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").expect("the builtin sphere");
    let gpu_mesh = renderer.upload(&mesh).expect("upload");
    let run = RunOptions { warmup: 1, frames: 3, read_buffers: false, stats: false };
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
    let mut renderer = common::renderer();
    let mesh = renderer.upload(&gbshade::scene::builtin::by_name("sphere").unwrap()).unwrap();
    for passes in [PassLayout::Staged, PassLayout::Fused] {
        let params = gbshade::RenderParams { width: 160, height: 120, passes, ..Default::default() };
        let run = gbshade::RunOptions { warmup: 1, frames: 2, read_buffers: false, stats: false };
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
    let cells: Vec<_> = variants.iter().map(|p| (&mesh, p)).collect();
    let settings = Settings { warmup: 1, frames: 7, epochs: 3, ..Default::default() };
    let mut seen = 0;
    let (run, prepared) =
        interleave::measure(&mut renderer, &cells, false, &settings, |rounds, _| seen = rounds).unwrap();
    assert_eq!((run.rounds(), seen, &run.stop), (7, 7, &Stop::Frames));
    assert_eq!(run.epoch_ends, [3, 6, 7], "7 rounds in epochs of 3");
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
    drop(prepared);
    let (run, prepared) = interleave::measure(&mut renderer, &cells, false, &strict, |_, _| {}).unwrap();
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
/// the unit tests of src/gpu/trace.rs and src/gpu/calibration.rs map a period of 2.5 and an
/// offset pair.
#[test]
fn traced_frames_lie_in_their_submit_to_wait_spans_on_the_calibrated_clock() {
    let mut renderer = common::renderer();
    let calibrated = renderer.gpu().calibrated_timestamps.as_ref().map(|c| (c.extension, c.host_domain_name()));
    assert!(calibrated.is_some(), "{} offers calibrated timestamps with CLOCK_MONOTONIC", renderer.device_name());
    let pair = renderer.gpu().calibrate().expect("a calibration pair").expect("calibrated");
    assert!(pair.max_deviation_ns.is_some(), "the driver states the pair's deviation");
    let gpu_mesh = renderer.upload(&builtin::by_name("sphere").unwrap()).expect("upload");
    let run = RunOptions { warmup: 0, frames: 3, read_buffers: false, stats: false };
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

// --stats: pipeline statistics queries per pass (gpu/timing.rs). Exact counts, so these
// tests compare them with what each pass must do: its dispatch, its pixels, its mesh. The
// smallest image that shows each property; 72x50 is a multiple of neither a workgroup's
// 64 pixels across nor its 8 rows, so a dispatch rounds up both ways.

fn counted() -> RunOptions {
    RunOptions { warmup: 0, frames: 2, read_buffers: false, stats: true }
}

/// The frame's counters by pass, after checking every frame counted every pass alike.
fn counters(out: &RenderOutput, label: &str) -> Vec<(String, PassCounters)> {
    let c = out.timings.counters.clone();
    assert_eq!(c.len(), out.timings.passes.len(), "{label}: every pass counted: {c:?}");
    assert!(out.timings.counters_differ.is_empty(), "{label}: counts differ between frames: {:?}", out.timings);
    for (i, frame) in out.frame_times.iter().enumerate() {
        let each: Vec<(String, PassCounters)> =
            frame.passes.iter().map(|p| (p.name.to_string(), p.counters.expect("counted"))).collect();
        assert_eq!(each, c, "{label}, frame {i}: the same counts as the first");
    }
    c
}

fn pass<'a>(c: &'a [(String, PassCounters)], name: &str) -> &'a PassCounters {
    &c.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no pass {name} in {c:?}")).1
}

/// The invocations a compute pass of `invocation` dispatches over `width` x `height`
/// (passes/compute.rs: workgroups times the local size), and the pixels one handles.
fn dispatched(invocation: Invocation, width: u32, height: u32) -> (u64, u64) {
    let (gx, gy) = invocation.groups(ash::vk::Extent2D { width, height });
    let [x, y, z] = invocation.local_size();
    let per = match invocation {
        Invocation::Pixels => gbshade::shader_constants::PIXELS_PER_INVOCATION,
        _ => gbshade::shader_constants::STRIP,
    };
    ((gx * gy) as u64 * (x * y * z) as u64, per as u64)
}

/// Catches: counting that does not depend on the frame's work (a counter read from a query
/// that was reset but not the one just run would make the second render differ or read
/// zero); counting switched on without --stats (a plain render then has counters, and
/// records queries it never reads); counts that move between frames of one state.
/// Tried: `set_counting` ignoring its argument (always on): the plain render's counters
/// check failed; the end query recorded right after the begin, before the pass's commands
/// (an empty query): the "counted nothing" check failed.
#[test]
fn stats_give_the_same_counts_in_two_renders_and_none_without_it() {
    let mut renderer = common::renderer();
    assert!(renderer.gpu().properties.pipeline_statistics, "lavapipe has pipelineStatisticsQuery");
    let gpu_mesh = renderer.upload(&builtin::by_name("sphere").unwrap()).unwrap();
    for passes in [PassLayout::Staged, PassLayout::Fused] {
        let params = RenderParams { width: 64, height: 48, passes, ..Default::default() };
        let label = format!("{passes:?}");
        let first = counters(&renderer.render(&gpu_mesh, &params, &counted()).unwrap(), &label);
        let second = counters(&renderer.render(&gpu_mesh, &params, &counted()).unwrap(), &label);
        assert_eq!(first, second, "{label}: two renders count the same");
        for (name, c) in &first {
            assert!(c.values().iter().any(|&v| v > 0), "{label}: {name} counted nothing: {c:?}");
        }
        let plain = renderer.render(&gpu_mesh, &params, &RunOptions { frames: 2, ..Default::default() }).unwrap();
        assert!(plain.timings.counters.is_empty(), "{label}: counters without --stats");
        assert!(plain.frame_times.iter().flat_map(|f| &f.passes).all(|p| p.counters.is_none()), "{label}");
    }
    drop(gpu_mesh);
    common::finish(renderer);
}

/// Each image-space compute pass's invocations are its dispatch exactly (workgroups x
/// local size, from the pass's own `Invocation`), which covers its pixels (invocations x
/// pixels per invocation >= width x height; the register-tiled passes handle 8 pixels an
/// invocation and the others 4, so the invocations alone are fewer than the pixels); a
/// compute pass draws nothing, and the render passes dispatch nothing. The Poisson
/// solver's scopes, one invocation a pixel on every level, count at least the pixels.
/// Catches: the statistics read in another order than Vulkan writes them (bit order:
/// compute invocations would be read as a fragment count); a pass's query ended before
/// its dispatch; a pass read from another scope's query.
/// Tried: the fragment and compute invocations swapped in `from_results` (r[5] and r[6]):
/// blur_h's compute invocations read 0 (the dispatch check failed); `read_counters`
/// reading query `scope - 1` (each pass the previous one's counts): blur_h read the
/// G-buffer's, 0 invocations; the end query recorded right after the begin: 0 again.
#[test]
fn a_compute_pass_counts_its_dispatch_and_covers_its_pixels() {
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&builtin::by_name("torus").unwrap()).unwrap();
    let (w, h) = (72u32, 50u32);
    let pixels = (w * h) as u64;
    // (label, parameters, the compute passes whose dispatch is checked and their shapes)
    type Case = (String, RenderParams, Vec<(&'static str, Invocation)>);
    let mut cases: Vec<Case> = Vec::new();
    let strips = [
        ("blur_h", Invocation::RowStrip),
        ("blur_v+enhance", Invocation::ColumnStrip),
        ("curvature_h", Invocation::RowStrip),
        ("curvature_v", Invocation::ColumnStrip),
    ];
    let staged = RenderParams { width: w, height: h, passes: PassLayout::Staged, ..Default::default() };
    cases.push(("gbs staged".into(), staged.clone(), strips.to_vec()));
    for (estimator, name) in [(Estimator::ShapeOperator, "shape_operator"), (Estimator::Mesh, "mesh_curvature")] {
        let mut p = staged.clone();
        p.enhancement.estimator = estimator;
        cases.push((name.into(), p, vec![(name, Invocation::Pixels)]));
    }
    let gradient = RenderParams { width: w, height: h, technique: Technique::Gradient, ..Default::default() };
    cases.push(("gradient".into(), gradient, Vec::new()));
    for (label, params, compute) in &cases {
        let out = renderer.render(&gpu_mesh, params, &counted()).unwrap();
        let c = counters(&out, label);
        for &(name, invocation) in compute {
            let (expected, per) = dispatched(invocation, w, h);
            let got = pass(&c, name);
            assert_eq!(got.compute_shader_invocations, expected, "{label}: {name}'s dispatch: {got:?}");
            assert!(expected * per >= pixels, "{label}: {name} covers {} of {pixels} pixels", expected * per);
        }
        for (name, got) in &c {
            let compute = out.listing.steps.iter().any(|s| s.name == *name && s.kind == "compute");
            let draws = got.input_assembly_vertices + got.vertex_shader_invocations + got.fragment_shader_invocations;
            match compute {
                true => {
                    assert!(got.compute_shader_invocations > 0, "{label}: {name} dispatched nothing: {got:?}");
                    assert_eq!(draws, 0, "{label}: compute pass {name} drew: {got:?}");
                }
                false => assert_eq!(got.compute_shader_invocations, 0, "{label}: render pass {name}: {got:?}"),
            }
            if name.starts_with("poisson_") {
                assert!(got.compute_shader_invocations >= pixels, "{label}: {name}: {got:?}");
            }
        }
    }
    drop(gpu_mesh);
    common::finish(renderer);
}

/// A fullscreen pass (the staged `shade`, the fused `curvature_v+shade`, the post-shading
/// `composite`) draws one triangle of 3 vertices that covers the image, and shades the
/// whole image: background pixels too (the shader writes the background colour), so its
/// fragment invocations depend on the image's size alone, not on the pixels the mesh
/// covers: the same for the sphere and the torus, and for the three passes. They are not
/// the pixels exactly: lavapipe shades (and counts) whole 4x4 blocks, once per triangle
/// that touches a block, and its clipper cuts the big triangle into 3 (clip_primitives
/// 3), so at 72x50 (3600 pixels, 18 x 13 = 234 blocks of 16) it counts 4112: 257 blocks,
/// the 23 along the cut edges twice. So: at least the pixels, whole blocks, at most each
/// block twice. A device that counts 2x2 quads or single pixels meets the same bounds.
/// Catches: a fragment count read from the wrong statistic (bit order) or query (a
/// compute pass's, zero); the draw's query ended before its draw (zero); a count that
/// follows the mesh (the G-buffer's query read for the shading's).
/// Tried: the fragment and compute invocations swapped in `from_results`: 0 fragments,
/// the lower bound failed; `read_counters` reading query `scope - 1`: the staged shade read
/// curvature_v's counts, 0 fragments; the empty query: 0.
#[test]
fn a_fullscreen_pass_shades_its_whole_image() {
    let mut renderer = common::renderer();
    let (w, h) = (72u32, 50u32);
    let pixels = (w * h) as u64;
    let blocks = (w.div_ceil(4) * h.div_ceil(4)) as u64;
    let cases = [
        ("shade", RenderParams { width: w, height: h, passes: PassLayout::Staged, ..Default::default() }),
        ("curvature_v+shade", RenderParams { width: w, height: h, passes: PassLayout::Fused, ..Default::default() }),
        (
            "composite",
            RenderParams { width: w, height: h, technique: Technique::UnsharpRadiance, ..Default::default() },
        ),
    ];
    let mut seen = Vec::new();
    for model in ["sphere", "torus"] {
        let gpu_mesh = renderer.upload(&builtin::by_name(model).unwrap()).unwrap();
        for (name, params) in &cases {
            let label = format!("{model}, {name}");
            let c = counters(&renderer.render(&gpu_mesh, params, &counted()).unwrap(), &label);
            let got = pass(&c, name);
            let fs = got.fragment_shader_invocations;
            assert!(fs >= pixels && fs <= 2 * 16 * blocks, "{label}: {fs} for {pixels} pixels: {got:?}");
            assert_eq!(
                (got.input_assembly_vertices, got.input_assembly_primitives, got.vertex_shader_invocations),
                (3, 1, 3),
                "{label}: one triangle: {got:?}"
            );
            assert_eq!(got.clipping_invocations, 1, "{label}: {got:?}");
            assert!(got.clipping_primitives >= 1, "{label}: {got:?}");
            seen.push(fs);
        }
    }
    assert!(seen.iter().all(|&fs| fs == seen[0]), "the image's size alone: {seen:?}");
    if common::test_device() == "llvmpipe" {
        assert_eq!(seen[0] % 16, 0, "lavapipe counts whole 4x4 blocks: {seen:?}");
    }
    common::finish(renderer);
}

/// The G-buffer's input-assembly primitives are the triangles of the mesh drawn, and its
/// vertices 3 a triangle (an indexed list): for the sphere, the torus, and the sphere
/// simplified to a --lod budget, each its own count; every primitive enters clipping, and
/// no more come out than the view keeps (back faces and off-screen ones culled).
/// Catches: the G-buffer's count read from another pass's query (the shading pass's one
/// triangle); a draw of the wrong index count; counts that do not follow the mesh (the
/// level of detail not applied to what is drawn).
/// In tiles, the frame's counts are the tiles' sums.
/// Tried: the G-buffer drawing `index_count / 2` (a mesh half drawn): 32512 of the
/// sphere's 65024 triangles; the fragment and compute invocations swapped in
/// `from_results`: no fragments; the empty query: 0 primitives; the tiles' counts not
/// summed in `render_tiled`: 65024 for the tiled frame instead of 260096.
#[test]
fn the_gbuffers_primitives_are_the_mesh_drawn() {
    use gbshade::scene::lod::Lod;
    let mut renderer = common::renderer();
    let params = RenderParams { width: 64, height: 48, ..Default::default() };
    let sphere = builtin::by_name("sphere").unwrap();
    let torus = builtin::by_name("torus").unwrap();
    let limits = gbshade::scene::Limits::default();
    let (budget, _) = gbshade::lod_check::load_for_views(
        &mut renderer,
        "builtin:sphere",
        &limits,
        params.crease_angle,
        Lod::Triangles(300),
        std::slice::from_ref(&params),
    )
    .unwrap();
    let mut seen = Vec::new();
    for (label, mesh) in [("sphere", &sphere), ("torus", &torus), ("sphere at --lod 300", &budget)] {
        let gpu_mesh = renderer.upload(mesh).unwrap();
        let c = counters(&renderer.render(&gpu_mesh, &params, &counted()).unwrap(), label);
        let g = pass(&c, "gbuffer");
        let triangles = mesh.triangle_count() as u64;
        assert_eq!(g.input_assembly_primitives, triangles, "{label}: {g:?}");
        assert_eq!(g.input_assembly_vertices, 3 * triangles, "{label}: {g:?}");
        assert!(g.vertex_shader_invocations <= 3 * triangles && g.vertex_shader_invocations > 0, "{label}: {g:?}");
        assert_eq!(g.clipping_invocations, triangles, "{label}: {g:?}");
        assert!(g.clipping_primitives > 0 && g.clipping_primitives <= triangles, "{label}: {g:?}");
        assert!(g.fragment_shader_invocations > 0, "{label}: {g:?}");
        seen.push(triangles);
    }
    assert!(seen[2] <= 300 && seen[2] < seen[0] && seen[0] != seen[1], "three meshes, three counts: {seen:?}");
    // In tiles, each tile draws the whole mesh and the frame's counts are the tiles' sums
    // (Renderer::render_tiled): four tiles, four times the triangles.
    let gpu_mesh = renderer.upload(&sphere).unwrap();
    let tiled = RenderParams { tile: [32, 24], ..params.clone() };
    let out = renderer.render(&gpu_mesh, &tiled, &counted()).unwrap();
    assert_eq!(out.tiles.len(), 4);
    let g = *pass(&counters(&out, "tiled"), "gbuffer");
    assert_eq!(g.input_assembly_primitives, 4 * sphere.triangle_count() as u64, "summed over the tiles: {g:?}");
    drop(gpu_mesh);
    common::finish(renderer);
}
