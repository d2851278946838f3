//! Every tunable parameter, declared once: its flag, where it lives in `RenderParams`, its
//! kind and range, its default, what reads it, and its help text. From this one table come
//! the defaults (`set_defaults`), the range checks (`validate`), the command-line options
//! with help built from the real default and range (`args`), the values given on a command
//! line (`apply`), and the warning for a flag the run does not read (`unread`).
//!
//! Not here: the image size, the lights and the background, whose values have a syntax of
//! their own (src/cli/args.rs), and the load limits (scene::Limits). The camera's defaults
//! are the scene's own (scene::CameraParams::default), named here rather than repeated.

pub use super::kind::Control;
use super::kind::{Axis, Choice, Color, Kind, LodKind, Number, Odd, Pair, Size, Switch, Whole};
use super::{
    exaggerated, Estimator, GoochOrder, NormalMode, PassLayout, Reads, RenderParams, Style, Technique, ToonOrder, Up,
    MAX_KERNEL, MAX_SIGMA, MAX_SUPERSAMPLE, MAX_TOON_LEVELS,
};
use crate::error::Result;
use crate::scene::lod::Lod;
use crate::scene::{CameraParams, Framing, Projection};

/// One parameter's row, type-erased, for listings and the warnings.
pub struct Row {
    /// The flag, with its dashes.
    pub flag: &'static str,
    /// What must hold for a run to read it.
    pub reads: Reads,
}

/// One row as an editor shows it: everything the viewer's panel needs to make its widget,
/// so a new row appears there without viewer code.
#[derive(Clone, Debug)]
pub struct Described {
    /// The flag, without its dashes.
    pub flag: &'static str,
    /// The heading --help lists it under (`heading`).
    pub heading: &'static str,
    /// The help text, with the range and the default, as --help prints it.
    pub help: String,
    /// The widget's kind and range.
    pub control: Control,
    /// The default, as the command line writes it.
    pub default: String,
}

macro_rules! parameters {
    ($(
        $(#[doc = $help:literal])+
        $flag:literal $(<$value_name:literal>)? => $($field:ident).+ : $kind:expr, default $default:expr, read by $reads:expr;
    )*) => {
        /// Every row of the table, in order.
        pub const ROWS: &[Row] = &[$(Row { flag: concat!("--", $flag), reads: $reads },)*];

        /// Sets every parameter of the table to its default.
        pub fn set_defaults(p: &mut RenderParams) {
            $(p.$($field).+ = $default;)*
        }

        /// Checks every parameter of the table against its range.
        pub fn validate(p: &RenderParams) -> Result<()> {
            $($kind.check(concat!("--", $flag), &p.$($field).+)?;)*
            Ok(())
        }

        /// The command-line options, one per row, help text with range and default.
        pub fn args() -> Vec<clap::Arg> {
            let defaults = RenderParams::default();
            let mut out = Vec::new();
            $(
                let help = [$($help),+].map(str::trim).join(" ");
                let help = help.trim_end_matches('.');
                let value_name: Option<&str> = None $(.or(Some($value_name)))?;
                let heading = heading::of_field(stringify!($($field).+));
                out.push($kind.arg($flag, value_name, help, &defaults.$($field).+).help_heading(heading));
            )*
            // Help lists the headings in the order their first options come.
            out.sort_by_key(|a| heading::ORDER.iter().position(|&h| a.get_help_heading() == Some(h)));
            out
        }

        /// The flags given in `matches` (from `args`).
        pub fn given(matches: &clap::ArgMatches) -> Vec<&'static str> {
            let mut given = Vec::new();
            $(
                if $kind.given(matches, $flag).is_some() {
                    given.push(concat!("--", $flag));
                }
            )*
            given
        }

        /// Every parameter whose value in `p` differs from its default, as (flag, value)
        /// in the command line's syntax: the table printed back as flags (`gbshade view`'s
        /// "copy as command"); `apply` of them gives `p`'s values back exactly.
        pub fn flags(p: &RenderParams) -> Vec<(&'static str, String)> {
            let defaults = RenderParams::default();
            let mut out = Vec::new();
            $(
                let (value, default) = ($kind.text(&p.$($field).+), $kind.text(&defaults.$($field).+));
                if value != default {
                    out.push((concat!("--", $flag), value));
                }
            )*
            out
        }

        /// Every row as an editor shows it (the viewer's panel), in the table's order.
        pub fn describe() -> Vec<Described> {
            let defaults = RenderParams::default();
            let mut out = Vec::new();
            $(
                let help = [$($help),+].map(str::trim).join(" ");
                let help = help.trim_end_matches('.');
                let value_name: Option<&str> = None $(.or(Some($value_name)))?;
                let arg = $kind.arg($flag, value_name, help, &defaults.$($field).+);
                out.push(Described {
                    flag: $flag,
                    heading: heading::of_field(stringify!($($field).+)),
                    help: arg.get_help().map(|h| h.to_string()).unwrap_or_default(),
                    control: $kind.control(),
                    default: $kind.text(&defaults.$($field).+),
                });
            )*
            out
        }

        /// Every row's value in `p` as the command line writes it (flag without dashes,
        /// text), in the table's order.
        pub fn values(p: &RenderParams) -> Vec<(&'static str, String)> {
            vec![$(($flag, $kind.text(&p.$($field).+)),)*]
        }

        /// Sets the parameters given in `matches` (from `args`) and returns their flags.
        pub fn apply(p: &mut RenderParams, matches: &clap::ArgMatches) -> Vec<&'static str> {
            let mut given = Vec::new();
            $(
                if let Some(value) = $kind.given(matches, $flag) {
                    p.$($field).+ = value;
                    given.push(concat!("--", $flag));
                }
            )*
            given
        }
    };
}

parameters! {
    /// Camera projection; both frame the model as --framing says.
    "camera" => camera.projection: Choice::<Projection>::new(), default CameraParams::default().projection,
        read by Reads::Always;
    /// Orbit around the model's vertical axis, degrees.
    "yaw" <"DEG"> => camera.yaw: Number(-3600.0, 3600.0), default CameraParams::default().yaw, read by Reads::Always;
    /// Orbit above (+) or below (-) the model, degrees.
    "pitch" <"DEG"> => camera.pitch: Number(-89.0, 89.0), default CameraParams::default().pitch, read by Reads::Always;
    /// Magnification; 1 fits the model as --framing says.
    "zoom" => camera.zoom: Number(0.01, 100.0), default CameraParams::default().zoom, read by Reads::Always;
    /// What zoom 1 fits: sphere (the default), the bounding sphere with a margin, the same
    /// size from every side (an orbit, a turntable or views at several yaws keep the
    /// model's scale); tight, the model's own outline from this side, touching the image's
    /// edges along its limiting axis (a still of an elongated model fills the frame).
    "framing" => camera.framing: Choice::<Framing>::new(), default CameraParams::default().framing,
        read by Reads::Always;
    /// Moves the point the camera looks at and orbits around: X along the view's right
    /// and Y along its up, in bounding-sphere radii (0,0 is the model's centre; the
    /// viewer's right or middle drag sets it).
    "pan" <"X,Y"> => camera.pan: Pair(-100.0, 100.0), default CameraParams::default().pan, read by Reads::Always;
    /// Vertical field of view of the perspective camera, degrees.
    "fov" <"DEG"> => camera.fov_y: Number(1.0, 150.0), default CameraParams::default().fov_y, read by Reads::Perspective;

    /// Level of detail: auto (the default) draws the coarsest of a few simplified levels
    /// (meshoptimizer, the normals weighed) whose final image changes no more than moving the
    /// full mesh's camera by a quarter pixel does (FLIP's mean and 99th percentile, and k's
    /// sign), found by a few check renders at the final size; off draws the mesh as loaded;
    /// a number simplifies it to at most that many triangles, unchecked.
    "lod" <"auto|off|TRIANGLES"> => lod: LodKind, default Lod::Auto, read by Reads::Always;
    /// Normals a model file lacks (STL always, OBJ, PLY and glTF often) are split where
    /// faces meet at more than this angle, so flat faces stay flat; 180 never splits (every
    /// vertex smooth), 0 splits every edge (faceted). A file's own normals are kept.
    "crease-angle" <"DEG"> => crease_angle: Number(0.0, 180.0), default crate::scene::normals::DEFAULT_CREASE_ANGLE,
        read by Reads::Always;
    /// Which of the model file's axes points up: y for glTF (its convention), z for files
    /// from Z-up tools (CAD STL, many OBJ and PLY scans); the model is turned so that it
    /// stands upright, its Z-up front toward the camera.
    "up" <"AXIS"> => up: Axis, default Up::Y, read by Reads::Always;

    /// The enhancement: gbs, Geometry-based Shading, or one of the techniques it is compared
    /// with (`--help` describes each value, from its definition in params/choices.rs).
    "technique" => technique: Choice::<Technique>::new(), default Technique::Gbs, read by Reads::Always;
    /// staged: one pass per step, each timed on its own; fused: the curvature's vertical
    /// half inside the shading pass (one full-image pass fewer).
    "passes" => passes: Choice::<PassLayout>::new(), default PassLayout::Fused, read by Reads::Curvature;
    /// Anti-aliasing: every pass runs at N times the width and height (the curvature is
    /// computed at that resolution) and the final colour is box-filtered down in linear
    /// light to the requested size. Lengths in pixels scale with N so the image keeps its
    /// look: --sigma and the derivative filter's support are N times as many pixels, and
    /// s_k is N times as large (k_u + k_v are per pixel, N times smaller); the float
    /// buffers of --dump are at the N times larger size.
    "supersample" <"N"> => supersample: Whole(1, MAX_SUPERSAMPLE), default 1, read by Reads::Always;
    /// Render in tiles of WxH output pixels, each with a halo as wide as the post-process
    /// reads, the tiles' cores assembled into the image (equal to the image in one piece
    /// within float rounding); 0x0: in one piece, or in tiles when the frame does not fit
    /// the GPU's memory.
    "tile" <"WxH"> => tile: Size(16384), default [0, 0], read by Reads::Always;
    /// A lighting style, or a view of a buffer (normals, enhanced-normals, curvature, its
    /// terms curvature-u, curvature-v and curvature-weight, depth, blurred-normals n_s,
    /// mesh-curvature).
    "style" => style.style: Choice::<Style>::new(), default Style::Phong, read by Reads::Always;

    /// How n' is made from n: none, smooth (eq. 5) or sharpen (eq. 6).
    "normal-mode" => enhancement.normal_mode: Choice::<NormalMode>::new(), default NormalMode::Smooth,
        read by Reads::Technique(Technique::Gbs);
    /// Gaussian blur scale of the normal field, pixels (radius ceil(3 sigma)).
    "sigma" => enhancement.sigma: Number(0.3, MAX_SIGMA), default 1.0, read by Reads::Blur;
    /// Sharpening strength lambda_n of eq. 6.
    "sharpen" <"LAMBDA_N"> => enhancement.sharpen: Number(0.0, 20.0), default 1.0, read by Reads::Sharpening;
    /// Blur only within one surface (no mixing across depth jumps).
    "depth-aware-blur" <"BOOL"> => enhancement.depth_aware_blur: Switch, default true, read by Reads::AnyBlur;
    /// hessian: the paper's depth-slope Hessian; rs: MeshLab's softened slope; divergence:
    /// -div(n'_xy), the mean curvature under ortho; shape-operator: dN against dP, exact
    /// under perspective; mesh: the mesh's own curvature, averaged over the kernel; blend:
    /// hessian facing the camera, mesh at grazing angles and silhouettes.
    "estimator" => enhancement.estimator: Choice::<Estimator>::new(), default Estimator::Blend,
        read by Reads::Curvature;
    /// Derivative filter size R for the curvature (3 is Sobel).
    "kernel" <"R"> => enhancement.kernel: Odd(3, MAX_KERNEL), default 5, read by Reads::Curvature;
    /// s_k in k = tanh(s_k (k_u + k_v)), curvature per pixel.
    "curvature-scale" => enhancement.curvature_scale: Number(0.01, 1000.0), default 8.0, read by Reads::Curvature;
    /// Grazing-normal threshold: pixels and taps with n'_z below this are not
    /// differentiated across (D = -n'_xy / n'_z explodes there).
    "nz-min" => enhancement.nz_min: Number(0.001, 0.5), default 0.05, read by Reads::SlopeEstimator;
    /// Relative depth jump |z_tap - z| / z treated as a discontinuity, by the curvature
    /// pass, the depth-aware blur, 3D unsharp masking's blur of the radiance and 3D gradient
    /// enhancement's geometry weight.
    "depth-threshold" => enhancement.depth_threshold: Number(0.001, 1.0), default 0.04,
        read by Reads::CurvatureOrDepthAwareBlur;
    /// lambda_k of the diffuse lobe's curvature mapping P = sign(k) (lambda |k|)^alpha.
    "diffuse-lambda" => enhancement.diffuse.lambda: Number(0.0, 1000.0), default 2.0,
        read by Reads::Technique(Technique::Gbs);
    /// alpha of the diffuse lobe (< 1 exaggerates small curvature).
    "diffuse-alpha" => enhancement.diffuse.alpha: Number(0.05, 10.0), default 0.7,
        read by Reads::Technique(Technique::Gbs);
    /// lambda_k of the specular lobe.
    "specular-lambda" => enhancement.specular.lambda: Number(0.0, 1000.0), default 2.0,
        read by Reads::Technique(Technique::Gbs);
    /// alpha of the specular lobe.
    "specular-alpha" => enhancement.specular.alpha: Number(0.05, 10.0), default 0.7,
        read by Reads::Technique(Technique::Gbs);

    // Exaggerated shading (Rusinkiewicz, Burns, DeCarlo 2006): docs/deviations.md says
    // which defaults are the paper's and which are ours.
    /// a in each scale's c_i = 1/2 + 1/2 clamp(a n_i . l_{i+1}, -1, 1): how hard the
    /// light-dark transition is (the paper's toon-like exaggeration).
    "exaggeration" <"A"> => exaggerated.exaggeration: Number(0.1, 100.0), default 20.0,
        read by Reads::Technique(Technique::Exaggerated);
    /// N: the normal scales n_0 (the G-buffer's) .. n_{N-1}, the others blurred, one
    /// clamped term each.
    "exaggerated-scales" <"N"> => exaggerated.scales: Whole(1, exaggerated::MAX_SCALES), default 4,
        read by Reads::Technique(Technique::Exaggerated);
    /// sigma_1: the Gaussian of the finest blurred scale n_1, pixels (each scale's radius
    /// is ceil(3 sigma_i), its blur's sigma that radius / 3).
    "exaggerated-sigma" <"PIXELS"> => exaggerated.sigma: Number(0.3, MAX_SIGMA), default 2.0,
        read by Reads::Technique(Technique::Exaggerated);
    /// sigma_{i+1} / sigma_i (the paper: sqrt 2).
    "exaggerated-growth" => exaggerated.growth: Number(1.05, 4.0), default std::f32::consts::SQRT_2,
        read by Reads::Technique(Technique::Exaggerated);
    /// e in the scale weights k_i proportional to sigma_i^e (below 0 weighs fine detail more).
    "exaggerated-weight-exponent" <"E"> => exaggerated.weight_exponent: Number(-4.0, 4.0), default -0.5,
        read by Reads::Technique(Technique::Exaggerated);
    /// k_b: the share of the base term 1/2 + 1/2 n_{N-1} . l (unclamped, the global light);
    /// the clamped terms share the rest.
    "exaggerated-base-weight" <"K_B"> => exaggerated.base_weight: Number(0.0, 1.0), default 0.0,
        read by Reads::Technique(Technique::Exaggerated);

    /// Radiance Scaling's fixed point a (the reflectance left unchanged).
    "rs-alpha" => radiance_scaling.alpha: Number(0.01, 0.99), default 0.5, read by Reads::Technique(Technique::Rs);
    /// Radiance Scaling's enhancement gamma.
    "rs-gamma" => radiance_scaling.gamma: Number(0.0, 100.0), default 2.0, read by Reads::Technique(Technique::Rs);

    // Light warping (Vergne et al. 2009): strengths and the clamp of the warp angle.
    /// Light warping's diffuse strength: each light turns in the plane of the view and
    /// the dominant curvature direction so that n.l varies (1 + STRENGTH c) times as fast
    /// across the feature (c in [0, 1): the curvature's magnitude); 0 leaves it unwarped.
    "warp-diffuse" <"STRENGTH"> => light_warping.diffuse: Number(0.0, 10.0), default 1.0,
        read by Reads::Technique(Technique::LightWarping);
    /// Light warping's specular strength, for the half vector of the highlight (0: unwarped).
    "warp-specular" <"STRENGTH"> => light_warping.specular: Number(0.0, 10.0), default 1.0,
        read by Reads::Technique(Technique::LightWarping);
    /// The largest angle light warping turns a light or half vector by, degrees.
    "warp-max-angle" <"DEG"> => light_warping.max_angle: Number(0.0, 90.0), default 30.0,
        read by Reads::Technique(Technique::LightWarping);
    // --technique unsharp-radiance: 3D unsharp masking (Ritschel et al. 2008), screen space.
    /// 3D unsharp masking's gain lambda on the radiance's high frequencies L - G*L.
    "unsharp-gain" <"LAMBDA"> => unsharp.gain: Number(0.0, 10.0), default 1.0,
        read by Reads::Technique(Technique::UnsharpRadiance);
    /// 3D unsharp masking's Gaussian scale in pixels (radius ceil(3 sigma)), over the surface.
    "unsharp-sigma" => unsharp.sigma: Number(0.3, MAX_SIGMA), default 4.0,
        read by Reads::Technique(Technique::UnsharpRadiance);

    // --technique gradient: 3D gradient enhancement (Zhao and Liu 2014), screen space.
    /// 3D gradient enhancement's gain: each pixel link's radiance gradient is scaled by
    /// 1 + gain w, w the link's geometry weight (0: the radiance integrated back unchanged).
    "gradient-gain" <"GAIN"> => gradient.gain: Number(0.0, 10.0), default 1.0,
        read by Reads::Technique(Technique::Gradient);
    /// The geometry weight's scale s: w = tanh(s |n_q - n_p|), the normal's change across
    /// the link (per pixel, like s_k on k_u + k_v); 0 across a depth jump above
    /// --depth-threshold.
    "gradient-scale" => gradient.scale: Number(0.0, 1000.0), default 8.0,
        read by Reads::Technique(Technique::Gradient);
    /// The screened Poisson equation's anchor weight eps: structures larger than about
    /// 1/sqrt(eps) pixels keep the shading's tones; it also pins each piece's constant.
    "gradient-anchor" <"EPS"> => gradient.anchor: Number(0.00001, 1.0), default 0.001,
        read by Reads::Technique(Technique::Gradient);
    /// The Poisson solver's multigrid V-cycles (each cuts the residual about 10x).
    "gradient-cycles" <"N"> => gradient.cycles: Whole(1, crate::reference::poisson::MAX_CYCLES), default 4,
        read by Reads::Technique(Technique::Gradient);

    /// Ambient term k_a L_a.
    "ambient" <"R,G,B"> => material.ambient: Color, default [0.08; 3], read by Reads::Always;
    /// Diffuse colour k_d.
    "diffuse" <"R,G,B"> => material.diffuse: Color, default [0.72; 3], read by Reads::Always;
    /// Specular colour k_s.
    "specular" <"R,G,B"> => material.specular: Color, default [0.25; 3], read by Reads::Always;
    /// Blinn-Phong exponent f.
    "shininess" => material.shininess: Number(1.0, 10000.0), default 40.0, read by Reads::Always;

    /// Cartoon bands Q_L.
    "toon-levels" => style.toon_levels: Whole(1, MAX_TOON_LEVELS), default 4, read by Reads::Style(Style::Toon);
    /// Cartoon power r on rho_d.
    "toon-power" => style.toon_power: Number(0.01, 1.0), default 1.0, read by Reads::Style(Style::Toon);
    /// Quantize before the scaling (eq. 13) or after it.
    "toon-order" => style.toon_order: Choice::<ToonOrder>::new(), default ToonOrder::QuantizeFirst,
        read by Reads::Style(Style::Toon);
    /// The cartoon's hard specular highlight, scaled like Blinn-Phong's.
    "toon-specular" <"BOOL"> => style.toon_specular: Switch, default true, read by Reads::Style(Style::Toon);
    /// warm-lit: warm toward the light, cool away (Gooch et al. 1998); eq14-as-printed:
    /// the paper's printed order, cool at full light.
    "gooch-order" => style.gooch_order: Choice::<GoochOrder>::new(), default GoochOrder::WarmLit,
        read by Reads::Style(Style::Gooch);
    /// Gooch's cool base colour (0, 0, b) (Gooch et al. 1998: b = 0.4).
    "gooch-cool" <"R,G,B"> => style.gooch_cool: Color, default [0.0, 0.0, 0.4], read by Reads::Style(Style::Gooch);
    /// Gooch's warm base colour (y, y, 0) (Gooch et al. 1998: y = 0.4).
    "gooch-warm" <"R,G,B"> => style.gooch_warm: Color, default [0.4, 0.4, 0.0], read by Reads::Style(Style::Gooch);
    /// Share alpha_g of k_d in the cool colour (Gooch et al. 1998: 0.2).
    "gooch-alpha" => style.gooch_alpha: Number(0.0, 1.0), default 0.2, read by Reads::Style(Style::Gooch);
    /// Share beta_g of k_d in the warm colour (Gooch et al. 1998: 0.6).
    "gooch-beta" => style.gooch_beta: Number(0.0, 1.0), default 0.6, read by Reads::Style(Style::Gooch);
}

/// The headings `--help` and the man pages group options under: the table's rows by the
/// part of `RenderParams` they set (`of_field`), the hand-written options by name. A
/// command lists its table options (`args`, sorted by heading) before its own, so that
/// the headings come in `ORDER`.
pub mod heading {
    /// The model and how it is loaded; the device.
    pub const INPUT: &str = "Input";
    /// Where the camera is, how it projects, and the image's size.
    pub const CAMERA: &str = "Camera";
    /// The enhancement technique and its passes.
    pub const TECHNIQUE: &str = "Technique";
    /// The look: style, material, lights, background.
    pub const STYLE: &str = "Style";
    /// What is written, and where.
    pub const OUTPUT: &str = "Output";
    /// Frames measured and the timings printed or written.
    pub const TIMING: &str = "Timing";
    /// Ceilings on what a model may cost.
    pub const LIMITS: &str = "Limits";
    /// The order `--help` lists them in.
    pub const ORDER: [&str; 7] = [INPUT, CAMERA, TECHNIQUE, STYLE, OUTPUT, TIMING, LIMITS];

    /// The heading of a table row that sets `field` (its path in `RenderParams`, as
    /// `stringify!` writes it); a row of a part not named here (a load setting) is input.
    pub fn of_field(field: &str) -> &'static str {
        match field.split('.').next().unwrap_or_default().trim() {
            "camera" => CAMERA,
            "technique" | "passes" | "supersample" | "enhancement" | "radiance_scaling" | "light_warping"
            | "exaggerated" | "unsharp" | "gradient" => TECHNIQUE,
            "style" | "material" => STYLE,
            // How the frame is cut for memory: where its pieces go, not what they show.
            "tile" => OUTPUT,
            _ => INPUT,
        }
    }
}

/// The flags in `given` that a run with `p` does not read, each with the reason.
pub fn unread(given: &[&str], p: &RenderParams) -> Vec<(&'static str, String)> {
    ROWS.iter()
        .filter(|row| given.contains(&row.flag))
        .filter_map(|row| row.reads.unread_because(p).map(|why| (row.flag, why)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_are_unique_and_their_rows_match_the_options() {
        let mut flags: Vec<&str> = ROWS.iter().map(|r| r.flag).collect();
        flags.sort();
        flags.dedup();
        assert_eq!(flags.len(), ROWS.len());
        assert_eq!(args().len(), ROWS.len());
    }

    #[test]
    fn rows_are_grouped_by_the_part_of_the_parameters_they_set() {
        let heading_of = |flag: &str| {
            let arg = args().into_iter().find(|a| a.get_id() == flag).unwrap();
            arg.get_help_heading().map(str::to_string)
        };
        assert_eq!(heading_of("yaw").as_deref(), Some(heading::CAMERA));
        assert_eq!(heading_of("kernel").as_deref(), Some(heading::TECHNIQUE));
        assert_eq!(heading_of("rs-gamma").as_deref(), Some(heading::TECHNIQUE));
        assert_eq!(heading_of("toon-levels").as_deref(), Some(heading::STYLE));
        assert_eq!(heading_of("shininess").as_deref(), Some(heading::STYLE));
        assert_eq!(heading_of("lod").as_deref(), Some(heading::INPUT));
        assert!(args().iter().all(|a| a.get_help_heading().is_some()), "every row has a heading");
    }

    #[test]
    fn every_row_is_described_with_its_range_and_its_value() {
        let rows = describe();
        assert_eq!(rows.len(), ROWS.len());
        let row = |flag: &str| rows.iter().find(|r| r.flag == flag).unwrap().clone();
        assert_eq!(row("sigma").control, Control::Number(0.3, MAX_SIGMA));
        assert_eq!(row("kernel").control, Control::Whole { min: 3, max: MAX_KERNEL, odd: true });
        assert_eq!(row("toon-levels").control, Control::Whole { min: 1, max: MAX_TOON_LEVELS, odd: false });
        assert_eq!(row("pan").control, Control::Pair(-100.0, 100.0));
        assert_eq!((row("lod").control, row("diffuse").control), (Control::Text, Control::Color));
        let Control::Choice(styles) = row("style").control else { panic!("style is a choice") };
        assert_eq!(styles.first().map(String::as_str), Some("phong"));
        assert!(styles.iter().any(|s| s == "toon"));
        assert_eq!((row("sigma").default.as_str(), row("sigma").heading), ("1", heading::TECHNIQUE));
        assert!(row("sigma").help.contains("0.3 to 16"), "{}", row("sigma").help);
        let mut p = RenderParams::default();
        p.enhancement.kernel = 7;
        let values = values(&p);
        assert_eq!(values.len(), ROWS.len());
        assert!(values.contains(&("kernel", "7".to_string())) && values.contains(&("style", "phong".to_string())));
    }

    #[test]
    fn help_states_the_default_and_the_range() {
        let sigma = args().into_iter().find(|a| a.get_id() == "sigma").unwrap();
        let help = sigma.get_help().unwrap().to_string();
        assert!(help.contains("0.3 to 16") && help.contains("[default: 1]"), "{help}");
    }
}
