//! Which passes each technique and normal mode runs (src/frame.rs, FramePlan): the exact
//! list of timed passes, in recording order, and the plan the output reports. A skipped
//! pass is not run as a no-op (SPEC section 7: the baselines are timed without the
//! enhancement passes), so it must not appear in the timings, and its buffers are not
//! read back.

use crate::common;

use gbshade::params::{NormalMode, PassLayout, RenderParams, Style, Technique};
use gbshade::scene::builtin;

#[test]
fn each_technique_and_normal_mode_times_exactly_its_passes() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    let all = ["gbuffer", "blur_h", "blur_v+enhance", "curvature", "shade"];
    let cases: [(Technique, NormalMode, Style, &[&str]); 8] = [
        (Technique::None, NormalMode::Smooth, Style::Phong, &["gbuffer", "shade"]),
        // Normal enhancement only: sharpened normals whatever --normal-mode says, P = 0.
        (Technique::Normal, NormalMode::None, Style::Phong, &["gbuffer", "blur_h", "blur_v+enhance", "shade"]),
        // Radiance Scaling: curvature of the unenhanced normals.
        (Technique::Rs, NormalMode::Sharpen, Style::Phong, &["gbuffer", "curvature", "shade"]),
        (Technique::Gbs, NormalMode::None, Style::Phong, &["gbuffer", "curvature", "shade"]),
        (Technique::Gbs, NormalMode::Smooth, Style::Phong, &all),
        (Technique::Gbs, NormalMode::Sharpen, Style::Phong, &all),
        // The curvature view needs k even for the original technique.
        (Technique::None, NormalMode::Smooth, Style::Curvature, &["gbuffer", "curvature", "shade"]),
        (Technique::None, NormalMode::Sharpen, Style::Toon, &["gbuffer", "shade"]),
    ];
    // The cases name the steps; each layout times them as these passes.
    let timed = |layout: PassLayout, steps: &[&str]| -> Vec<&'static str> {
        let curvature = steps.contains(&"curvature");
        let mut out = Vec::new();
        for &step in steps {
            match (layout, step) {
                (PassLayout::Staged, "curvature") => out.extend(["curvature_h", "curvature_v"]),
                (PassLayout::Fused, "curvature") => out.push("curvature_h"),
                (PassLayout::Fused, "shade") if curvature => out.push("curvature_v+shade"),
                (_, "gbuffer") => out.push("gbuffer"),
                (_, "blur_h") => out.push("blur_h"),
                (_, "blur_v+enhance") => out.push("blur_v+enhance"),
                (_, "shade") => out.push("shade"),
                (_, other) => panic!("unknown step {other}"),
            }
        }
        out
    };
    for layout in [PassLayout::Staged, PassLayout::Fused] {
        for (technique, mode, style, expected) in cases {
            let mut params = RenderParams { width: 48, height: 40, technique, passes: layout, ..Default::default() };
            params.enhancement.normal_mode = mode;
            params.style.style = style;
            let out = common::render(&mut renderer, &mesh, &params);
            let case = format!("{layout:?}: {technique:?} / {mode:?} / {style:?}");
            let names: Vec<&str> = out.timings.passes.iter().map(|(name, _)| name.as_str()).collect();
            assert_eq!(names, timed(layout, expected), "{case}: timed passes");
            assert_eq!(out.timings.frames, 1, "{case}");
            let enhance = expected.contains(&"blur_h");
            let curvature = expected.contains(&"curvature");
            assert_eq!((out.plan.enhance, out.plan.curvature), (enhance, curvature), "{case}: plan {:?}", out.plan);
            // Buffers of passes that did not run are not read back; n' is n without enhancement.
            assert_eq!(out.curvature.is_some(), curvature, "{case}: curvature read back");
            assert_eq!(out.direction.is_some(), curvature, "{case}: direction read back");
            if !enhance {
                assert_eq!(out.enhanced, out.normal_depth, "{case}: n' is the G-buffer normal");
            } else {
                assert_ne!(out.enhanced, out.normal_depth, "{case}: the enhancement changed n");
            }
            eprintln!("{case}: {names:?}");
        }
    }
    common::finish(renderer);
}

/// Each estimator's passes, in both layouts: the separable ones share curvature_h and
/// curvature_v (which the fused layout folds into the shading); shape-operator and mesh
/// are one pass each before the staged shading in either layout.
#[test]
fn each_estimator_times_exactly_its_passes() {
    use gbshade::params::Estimator;
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    let enhance = ["gbuffer", "blur_h", "blur_v+enhance"];
    for layout in [PassLayout::Staged, PassLayout::Fused] {
        for estimator in Estimator::ALL {
            let mut params = RenderParams { width: 48, height: 40, passes: layout, ..Default::default() };
            params.enhancement.estimator = estimator;
            let out = common::render(&mut renderer, &mesh, &params);
            let names: Vec<&str> = out.timings.passes.iter().map(|(name, _)| name.as_str()).collect();
            let tail: &[&str] = match (estimator.separable(), layout) {
                (true, PassLayout::Staged) => &["curvature_h", "curvature_v", "shade"],
                (true, PassLayout::Fused) => &["curvature_h", "curvature_v+shade"],
                (false, _) if estimator == Estimator::Mesh => &["mesh_curvature", "shade"],
                (false, _) => &["shape_operator", "shade"],
            };
            let expected: Vec<&str> = enhance.iter().chain(tail).copied().collect();
            assert_eq!(names, expected, "{layout:?} / {estimator:?}");
            assert_eq!(out.plan.fused, layout == PassLayout::Fused && estimator.separable());
            assert!(out.curvature.is_some(), "{layout:?} / {estimator:?}: curvature read back");
            assert_eq!(out.mesh_curvature.is_some(), estimator.uses_mesh_curvature(), "{layout:?} / {estimator:?}");
        }
    }
    common::finish(renderer);
}

/// A pass compiles one pipeline per value of the constants its shader declares, and shares
/// it between frames that differ only in the others (passes/compute.rs Specialization::only):
/// three kernels make three curvature pipelines but one blur pipeline, two blur widths one
/// curvature pipeline, and the staged shading's one serves every estimator and kernel.
#[test]
fn frames_share_the_pipelines_of_constants_a_pass_ignores() {
    use gbshade::params::Estimator;
    let mut renderer = common::fresh_renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    let base = RenderParams { width: 48, height: 40, passes: PassLayout::Staged, ..Default::default() };
    for kernel in [3, 5, 7] {
        let mut params = base.clone();
        params.enhancement.kernel = kernel;
        params.enhancement.estimator = Estimator::Hessian;
        common::render(&mut renderer, &mesh, &params);
    }
    for sigma in [1.0, 2.0] {
        let mut params = base.clone();
        params.enhancement.sigma = sigma;
        params.enhancement.estimator = Estimator::Divergence;
        common::render(&mut renderer, &mesh, &params);
    }
    let counts = renderer.pipeline_counts();
    let count = |name: &str| counts.iter().find(|(n, _)| *n == name).map(|&(_, c)| c).unwrap();
    // Kernels 3, 5, 7 at sigma 1, then sigma 2.
    assert_eq!(count("blur_h"), 2, "{counts:?}");
    assert_eq!(count("blur_v+enhance"), 2, "{counts:?}");
    // Hessian at three kernels, divergence at the default kernel.
    assert_eq!(count("curvature_h"), 4, "{counts:?}");
    assert_eq!(count("curvature_v"), 4, "{counts:?}");
    assert_eq!(count("shade"), 1, "{counts:?}");
    assert_eq!(count("curvature_v+shade"), 0, "{counts:?}");
    common::finish(renderer);
}

/// Exaggerated shading's light pass is compiled for its number of scales N
/// (EXAGGERATED_SCALES, a specialization constant: its loops over the scales unroll to N
/// instead of branching on a uniform), so two values of N make two pipelines and a third
/// frame at one of them reuses its own; the blurs are keyed by their radii alone.
/// Mutation caught: N left out of the specialization (`exaggerated_scales: 0` in
/// techniques::specialization: one pipeline, and the pass would read one scale).
#[test]
fn exaggerated_shading_compiles_one_pipeline_per_number_of_scales() {
    use gbshade::params::Technique;
    let mut renderer = common::fresh_renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    for scales in [2, 3, 3] {
        let mut params =
            RenderParams { width: 32, height: 24, technique: Technique::Exaggerated, ..Default::default() };
        params.exaggerated.scales = scales;
        common::render(&mut renderer, &mesh, &params);
    }
    let counts = renderer.pipeline_counts();
    let count = |name: &str| counts.iter().find(|(n, _)| *n == name).map(|&(_, c)| c);
    assert_eq!(count("exaggerated"), Some(2), "{counts:?}");
    common::finish(renderer);
}

/// `--print-frame` lists what each step really writes: the fused shading pass binds k and
/// its direction to slots it stores only for the read-back, so a frame that reads nothing
/// back (their targets 1 x 1 stand-ins) lists neither among its writes, and one that reads
/// the buffers back lists both. Mutation caught: the stand-ins kept in the listing
/// (FrameListing::set_targets without its `retain`).
#[test]
fn the_listing_names_only_the_targets_a_pass_really_writes() {
    use gbshade::RunOptions;
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&builtin::by_name("sphere").unwrap()).unwrap();
    let params = RenderParams { width: 32, height: 24, passes: PassLayout::Fused, ..Default::default() };
    for read_buffers in [false, true] {
        let run = RunOptions { read_buffers, ..Default::default() };
        let out = renderer.render(&gpu_mesh, &params, &run).unwrap();
        let fused = out.listing.steps.iter().find(|s| s.name == "curvature_v+shade").expect("fused");
        let writes: Vec<&str> = fused.writes.iter().map(|(_, image)| image.as_str()).collect();
        for stored in ["curvature", "direction"] {
            assert_eq!(writes.contains(&stored), read_buffers, "read back {read_buffers}: writes {writes:?}");
        }
        assert!(writes.contains(&"color"), "{writes:?}");
        let text = out.listing.to_string();
        let line = text.lines().find(|l| l.contains("curvature_v+shade")).unwrap();
        assert_eq!(line.contains("direction"), read_buffers, "{line}");
    }
    common::finish(renderer);
}
