//! What must be true of a run for a parameter to change its image, and why a run does not
//! read a parameter: the rules behind the warnings for flags without effect.

use super::{FramePlan, NormalMode, Projection, RenderParams, Style, Technique};

/// What must be true of a run for a parameter to change its image (params/table.rs says
/// which reads each parameter; `unread_because` is the one place the rules are decided).
#[derive(Clone, Copy, Debug)]
pub enum Reads {
    /// Every run.
    Always,
    /// The perspective camera.
    Perspective,
    /// The enhancement sharpens the normals (eq. 6).
    Sharpening,
    /// The normals are blurred (any effective normal mode but none).
    Blur,
    /// The normals are blurred by the enhancement or at exaggerated shading's scales.
    AnyBlur,
    /// The technique is this one.
    Technique(Technique),
    /// The curvature pass runs.
    Curvature,
    /// The curvature pass runs an estimator that divides by n'_z (hessian, rs).
    SlopeEstimator,
    /// The curvature pass or the depth-aware blur runs (both compare depths).
    CurvatureOrDepthAwareBlur,
    /// The style is this one.
    Style(Style),
    /// The style is lit (phong, toon, gooch), not a view of a buffer: the lights.
    Lit,
}

/// A value-enum's command-line name, as the messages spell it.
pub fn name(value: impl clap::ValueEnum) -> String {
    value.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default()
}

impl Reads {
    /// Why a run with `p` does not read the parameter, or None when it does.
    pub fn unread_because(self, p: &RenderParams) -> Option<String> {
        let plan = FramePlan::for_params(p);
        let (technique, style) = (name(p.technique), name(p.style.style));
        let no_enhancement = || match p.technique {
            Technique::Gbs => format!("--normal-mode is {}", name(p.enhancement.normal_mode)),
            _ => format!("--technique {technique} does not enhance the normals"),
        };
        let no_curvature = || {
            format!("the curvature pass does not run under --technique {technique} with --style {style} (it runs for gbs, rs, light-warping or --style curvature)")
        };
        match self {
            Reads::Always => None,
            Reads::Perspective => (p.camera.projection != Projection::Perspective)
                .then(|| "the orthographic camera has no field of view".to_string()),
            Reads::Sharpening => (p.effective_normal_mode() != NormalMode::Sharpen).then(|| {
                format!(
                    "{}; sharpening needs --normal-mode sharpen under --technique gbs, or --technique normal",
                    no_enhancement()
                )
            }),
            Reads::Blur => (!plan.enhance).then(|| format!("{}, so the normals are not blurred", no_enhancement())),
            Reads::AnyBlur => (!plan.enhance && plan.exaggerated_scales < 2)
                .then(|| format!("{}, and no exaggerated shading scale is blurred", no_enhancement())),
            Reads::Technique(t) => (p.technique != t)
                .then(|| format!("only --technique {} reads it, and the technique is {technique}", name(t))),
            Reads::Curvature => (!plan.curvature).then(no_curvature),
            Reads::SlopeEstimator => match plan.curvature {
                false => Some(no_curvature()),
                true => (!p.enhancement.estimator.divides_by_nz()).then(|| {
                    let estimator = name(p.enhancement.estimator);
                    format!("--estimator {estimator} does not divide by n'_z (only hessian, rs and blend do)")
                }),
            },
            Reads::CurvatureOrDepthAwareBlur => {
                let blurs = plan.enhance || plan.exaggerated_scales > 1;
                let aware_blur = blurs && p.enhancement.depth_aware_blur;
                // 3D unsharp masking's blur of the radiance is always depth-aware.
                let unsharp = matches!(p.technique, Technique::UnsharpRadiance | Technique::Gradient);
                (!plan.curvature && !aware_blur && !unsharp)
                    .then(|| format!("{}, and no depth-aware blur runs", no_curvature()))
            }
            Reads::Lit => (!p.style.style.lights())
                .then(|| format!("--style {style} is a view of a buffer and is not lit (phong, toon and gooch are)")),
            Reads::Style(s) => {
                (p.style.style != s).then(|| format!("only --style {} reads it, and the style is {style}", name(s)))
            }
        }
    }
}
