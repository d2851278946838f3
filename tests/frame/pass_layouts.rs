//! The two pass layouts render the same technique: `--passes staged` (curvature_v a
//! compute pass of its own) and `--passes fused` (curvature_v inside the shading pass) give
//! the same colour and the same read-back curvature. Tolerances: both run the same GLSL
//! function (glsl/include/curvature.glsl), compiled once for a compute and once for a
//! fragment stage, so only the compiler's float contraction may differ: k within 1e-5,
//! colour within 1/255 (measured: identical on lavapipe).

use crate::common;

use gbshade::params::{NormalMode, PassLayout, RenderParams, Style, Technique};
use gbshade::scene::builtin;

#[test]
fn staged_and_fused_layouts_agree() {
    let mut renderer = common::renderer();
    let cases = [
        ("relief", Technique::Gbs, NormalMode::Smooth, Style::Phong),
        ("relief", Technique::Rs, NormalMode::None, Style::Phong),
        ("torus", Technique::Gbs, NormalMode::Sharpen, Style::Toon),
        ("sphere", Technique::None, NormalMode::None, Style::Curvature),
        ("relief", Technique::Gbs, NormalMode::None, Style::Gooch),
    ];
    let (mut worst_k, mut worst_c) = (0f32, 0u8);
    for (model, technique, mode, style) in cases {
        let mesh = builtin::by_name(model).unwrap();
        let mut p = RenderParams { width: 160, height: 120, technique, ..Default::default() };
        p.enhancement.normal_mode = mode;
        p.style.style = style;
        let staged = common::render(&mut renderer, &mesh, &RenderParams { passes: PassLayout::Staged, ..p.clone() });
        let fused = common::render(&mut renderer, &mesh, &RenderParams { passes: PassLayout::Fused, ..p.clone() });
        let case = format!("{model} {technique:?} {mode:?} {style:?}");
        assert!(!staged.plan.fused);
        assert!(fused.plan.fused, "{case}: curvature runs, so the layout is fused");
        let names: Vec<&str> = fused.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
        assert!(names.contains(&"curvature_v+shade") && !names.contains(&"curvature_v"), "{case}: {names:?}");
        let (ks, kf) = (staged.curvature.as_ref().unwrap(), fused.curvature.as_ref().unwrap());
        for (a, b) in ks.iter().zip(kf) {
            worst_k = worst_k.max((a - b).abs());
        }
        for (a, b) in staged.color.iter().zip(&fused.color) {
            worst_c = worst_c.max(a.abs_diff(*b));
        }
        assert_eq!(staged.direction.as_ref().unwrap().len(), fused.direction.as_ref().unwrap().len());
        assert!(worst_k <= 1e-5 && worst_c <= 1, "{case}: k differs by {worst_k}, colour by {worst_c}/255");
        // Not trivially equal: the curvature is not zero everywhere.
        assert!(ks.chunks_exact(4).filter(|c| c[0].abs() > 0.05).count() > 100, "{case}: no curvature to compare");
    }
    eprintln!("staged vs fused: k within {worst_k}, colour within {worst_c}/255");
    common::finish(renderer);
}
