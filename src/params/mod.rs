//! Every user parameter in one place: its default, its allowed range, its parsing from
//! text and its validation. Values are validated here, once, where they enter; the passes
//! trust what they receive.

mod choices;
pub mod exaggerated;
mod kind;
mod plan;
mod reads;
pub mod table;

pub use choices::{Estimator, GoochOrder, NormalMode, PassLayout, Style, Technique, ToonOrder, Up};
pub use exaggerated::Exaggerated;
pub use plan::{FrameNeeds, FramePlan, Planned, PostShading};

use crate::checks::check_range;
use crate::error::{Error, Result};
/// The load limits live with the loaders; re-exported here with every other run setting.
pub use crate::scene::Limits;
use crate::scene::{CameraParams, DirectionalLight, Projection, MAX_LIGHTS};
use glam::Vec3;

/// The largest image side gbshade accepts before asking the device (which may allow less).
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// The default background, linear grey (opaque): photography's middle grey, 18 %
/// reflectance (sRGB 118). Against it both a shape's lit edges (near white) and its unlit
/// ones (the ambient term, 0.08) stand out in every lighting style: on the built-in relief
/// and sphere in Blinn-Phong, toon and Gooch, 3.0 % of silhouette pixels are within 10 L*
/// of it, against 12.2 % for white (tests/background.rs).
pub const DEFAULT_BACKGROUND: f32 = 0.18;
/// The image width without --size.
pub const DEFAULT_WIDTH: u32 = 800;
/// The image height without --size.
pub const DEFAULT_HEIGHT: u32 = 600;

/// Surface colours and the Blinn-Phong exponent (SPEC section 6).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Material {
    /// k_a L_a: the ambient term, linear RGB.
    pub ambient: [f32; 3],
    /// k_d, linear RGB.
    pub diffuse: [f32; 3],
    /// k_s, linear RGB.
    pub specular: [f32; 3],
    /// The Blinn-Phong exponent f.
    pub shininess: f32,
}

impl Default for Material {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().material
    }
}

/// Curvature mapping of one lobe: P = sign(k) (lambda |k|)^alpha (SPEC section 5).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Lobe {
    /// lambda_k >= 0: magnitude.
    pub lambda: f32,
    /// alpha > 0: spread (< 1 exaggerates small curvature, > 1 attenuates it).
    pub alpha: f32,
}

/// The enhancement passes' parameters: normal blur and enhancement, curvature, scaling.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Enhancement {
    /// How n' is made from n.
    pub normal_mode: NormalMode,
    /// Gaussian blur scale in pixels (radius ceil(3 sigma)).
    pub sigma: f32,
    /// lambda_n of eq. 6.
    pub sharpen: f32,
    /// Blur only across taps on the same surface (relative depth jump below `depth_threshold`).
    pub depth_aware_blur: bool,
    /// What the curvature pass measures, and from which buffers.
    pub estimator: Estimator,
    /// Derivative filter size r (odd, r x r neighbourhood; 3 is Sobel).
    pub kernel: u32,
    /// s_k in k = tanh(s_k (k_u + k_v)); k_u and k_v are per pixel.
    pub curvature_scale: f32,
    /// Grazing-normal threshold: pixels and taps with n'_z below this are treated as a
    /// discontinuity (not differentiated across), and n'_z is kept at least this in
    /// D = -n'_xy / n'_z only as a guard against division by zero.
    pub nz_min: f32,
    /// A tap whose |z_tap - z| / z exceeds this is across a discontinuity.
    pub depth_threshold: f32,
    /// The diffuse lobe's mapping.
    pub diffuse: Lobe,
    /// The specular lobe's mapping.
    pub specular: Lobe,
}

impl Enhancement {
    /// The normal blur's radius in pixels, ceil(3 sigma).
    pub fn blur_radius(&self) -> u32 {
        (3.0 * self.sigma).ceil() as u32
    }

    /// The derivative filter's taps on each side of its centre, r / 2.
    pub fn half_size(&self) -> u32 {
        self.kernel / 2
    }
}

impl Default for Enhancement {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().enhancement
    }
}

/// Radiance Scaling's parameters (SPEC section 7).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct RadianceScaling {
    /// a in (0, 1): the reflectance left unchanged (sigma = 1 where delta = a).
    pub alpha: f32,
    /// gamma >= 0: the enhancement; the scaling uses gamma * kappa, kappa = -k.
    pub gamma: f32,
}

/// 3D unsharp masking's parameters (--technique unsharp-radiance; docs/deviations.md).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct UnsharpRadiance {
    /// lambda >= 0: the gain on the radiance's high frequencies L - G*L.
    pub gain: f32,
    /// The Gaussian G's scale in pixels (radius ceil(3 sigma)).
    pub sigma: f32,
}

impl UnsharpRadiance {
    /// The Gaussian's radius in pixels, ceil(3 sigma).
    pub fn radius(&self) -> u32 {
        (3.0 * self.sigma).ceil() as u32
    }
}

impl Default for UnsharpRadiance {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().unsharp
    }
}

/// Why --technique gradient refuses tiles (--tile, and the automatic tiling of a frame
/// over the memory budget).
pub const GRADIENT_UNTILED: &str = "--technique gradient solves one Poisson equation over the whole frame: every pixel's result depends on every other pixel of its piece of the surface, so a tile with any halo would not give the frame's image; render it in one piece (no --tile; a smaller size if it does not fit the GPU's memory)";

/// 3D gradient enhancement's parameters (--technique gradient; docs/deviations.md).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct GradientEnhancement {
    /// The gain on the geometry weight: a link's gradient is scaled by 1 + gain w.
    pub gain: f32,
    /// The geometry weight's scale: w = tanh(scale |n_q - n_p|).
    pub scale: f32,
    /// The anchor weight eps of the screened Poisson equation (passes/poisson.rs).
    pub anchor: f32,
    /// The solver's multigrid V-cycles.
    pub cycles: u32,
}

impl Default for GradientEnhancement {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().gradient
    }
}

impl Default for RadianceScaling {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().radiance_scaling
    }
}

/// Light warping's parameters (Vergne et al. 2009; src/reference/light_warping.rs has the
/// formula): each lobe's vector turns in the plane of the view and the dominant curvature
/// direction by theta = -strength c phi_n, clamped to the largest angle, where c in [0, 1)
/// is the curvature's magnitude and phi_n the normal's tilt in that plane.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct LightWarping {
    /// The diffuse lobe's strength: how much faster n.l varies across a feature at full
    /// curvature (0: the light is not warped).
    pub diffuse: f32,
    /// The specular lobe's strength, for the half vector (0: not warped).
    pub specular: f32,
    /// The largest angle a vector turns, degrees.
    pub max_angle: f32,
}

impl Default for LightWarping {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().light_warping
    }
}

/// The exponent MeshLab's Radiance Scaling applies to n_z in the depth slope (`--estimator rs`).
pub const RS_SOFTENED_NZ_EXPONENT: f32 = 0.4;

/// Style parameters (SPEC section 6).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct StyleParams {
    /// The lighting style or buffer view.
    pub style: Style,
    /// Q_L: number of cartoon bands.
    pub toon_levels: u32,
    /// r in (0, 1]: the cartoon's power on rho_d.
    pub toon_power: f32,
    /// Quantize before or after the scaling.
    pub toon_order: ToonOrder,
    /// The cartoon's specular term: a hard highlight, scaled as in Blinn-Phong.
    pub toon_specular: bool,
    /// Where Gooch's warm and cool tones fall.
    pub gooch_order: GoochOrder,
    /// Gooch's cool base (0, 0, b).
    pub gooch_cool: [f32; 3],
    /// Gooch's warm base (y, y, 0).
    pub gooch_warm: [f32; 3],
    /// alpha_g: how much of k_d the cool colour takes.
    pub gooch_alpha: f32,
    /// beta_g: how much of k_d the warm colour takes.
    pub gooch_beta: f32,
}

impl Default for StyleParams {
    /// The table's defaults (params/table.rs).
    fn default() -> Self {
        RenderParams::default().style
    }
}

/// The largest derivative filter (taps per side of the r x r neighbourhood).
pub const MAX_KERNEL: u32 = crate::shader_constants::MAX_KERNEL;
/// The largest blur scale; the radius is ceil(3 sigma) pixels.
pub const MAX_SIGMA: f32 = 16.0;
/// The largest --supersample.
pub const MAX_SUPERSAMPLE: u32 = 4;
/// The most cartoon bands --toon-levels allows.
pub const MAX_TOON_LEVELS: u32 = 64;

pub use reads::{name as value_name, Reads};

/// Everything one frame is rendered with.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RenderParams {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The camera.
    pub camera: CameraParams,
    /// Up to eight directional lights; none given: the style's default lights
    /// (`default_lights`, what `lights_in_use` returns).
    pub lights: Vec<DirectionalLight>,
    /// The surface colours.
    pub material: Material,
    /// Colour of pixels no triangle covers, linear RGB, and their alpha (0: transparent).
    pub background: [f32; 4],
    /// The shading technique.
    pub technique: Technique,
    /// The pass layout.
    pub passes: PassLayout,
    /// Anti-aliasing factor N: the passes run at N x the size, the colour is filtered down.
    pub supersample: u32,
    /// The enhancement passes' parameters: normal blur and enhancement, curvature, scaling.
    pub enhancement: Enhancement,
    /// Radiance Scaling's parameters.
    pub radiance_scaling: RadianceScaling,
    /// Light warping's parameters.
    pub light_warping: LightWarping,
    /// 3D unsharp masking's parameters.
    pub unsharp: UnsharpRadiance,
    /// 3D gradient enhancement's parameters.
    pub gradient: GradientEnhancement,
    /// The style's parameters.
    pub style: StyleParams,
    /// Exaggerated shading's parameters (`--technique exaggerated`).
    pub exaggerated: Exaggerated,
    /// The level of detail the mesh is drawn at (scene::lod; applied when it is loaded).
    pub lod: crate::scene::lod::Lod,
    /// Where normals a model file lacks are split, degrees (scene::normals; at load).
    pub crease_angle: f32,
    /// Which of the model file's axes is up (at load: lod_check::load_for_views).
    pub up: Up,
    /// Render in tiles of this many pixels (of the output image) each way, each with a halo
    /// (techniques::tile_halo); 0x0: in one piece unless the frame does not fit the GPU's
    /// memory, then in tiles that do (renderer.rs).
    pub tile: [u32; 2],
}

impl Default for RenderParams {
    /// The image size, the style's default lights and an opaque middle-grey background (DEFAULT_BACKGROUND); every other value
    /// from the parameter table (params/table.rs), where each default is written once.
    fn default() -> Self {
        let mut p = RenderParams {
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            camera: CameraParams::default(),
            lights: Vec::new(),
            material: Material { ambient: [0.0; 3], diffuse: [0.0; 3], specular: [0.0; 3], shininess: 1.0 },
            background: [DEFAULT_BACKGROUND, DEFAULT_BACKGROUND, DEFAULT_BACKGROUND, 1.0],
            technique: Technique::Gbs,
            passes: PassLayout::Staged,
            supersample: 0,
            enhancement: Enhancement {
                normal_mode: NormalMode::None,
                sigma: 0.0,
                sharpen: 0.0,
                depth_aware_blur: false,
                estimator: Estimator::Hessian,
                kernel: 0,
                curvature_scale: 0.0,
                nz_min: 0.0,
                depth_threshold: 0.0,
                diffuse: Lobe { lambda: 0.0, alpha: 0.0 },
                specular: Lobe { lambda: 0.0, alpha: 0.0 },
            },
            radiance_scaling: RadianceScaling { alpha: 0.0, gamma: 0.0 },
            light_warping: LightWarping { diffuse: 0.0, specular: 0.0, max_angle: 0.0 },
            unsharp: UnsharpRadiance { gain: 0.0, sigma: 0.0 },
            gradient: GradientEnhancement { gain: 0.0, scale: 0.0, anchor: 0.0, cycles: 0 },
            style: StyleParams {
                style: Style::Phong,
                toon_levels: 0,
                toon_power: 0.0,
                toon_order: ToonOrder::QuantizeFirst,
                toon_specular: false,
                gooch_order: GoochOrder::WarmLit,
                gooch_cool: [0.0; 3],
                gooch_warm: [0.0; 3],
                gooch_alpha: 0.0,
                gooch_beta: 0.0,
            },
            exaggerated: Exaggerated {
                exaggeration: 0.0,
                scales: 0,
                sigma: 0.0,
                growth: 0.0,
                weight_exponent: 0.0,
                base_weight: 0.0,
            },
            lod: crate::scene::lod::Lod::Off,
            crease_angle: 0.0,
            up: Up::Y,
            tile: [0, 0],
        };
        table::set_defaults(&mut p);
        p
    }
}

/// The lights a style is drawn with when none are given. Blinn-Phong, the cartoon and
/// the buffer views keep the key light of the paper's figures, upper left in front
/// (DirectionalLight::default): under it every one of the cartoon's bands is on screen.
/// Gooch's tone follows n.l over its whole range, so that frontal light leaves 94 % of the
/// dragon (and 99 % of the bunny) on the warm side of the mid tone: Gooch et al. (1998)
/// light from the side, and so does this, from the left, a little above and in front
/// (`GOOCH_LIGHT`), which puts 28 % to 32 % of the scans on the cool side
/// (examples/default_looks.rs).
pub fn default_lights(style: Style) -> Vec<DirectionalLight> {
    match style {
        Style::Gooch => vec![DirectionalLight::white(Vec3::from(GOOCH_LIGHT))],
        _ => vec![DirectionalLight::default()],
    }
}

/// Toward Gooch's default light, view space (made unit): 84 degrees from the view axis.
pub const GOOCH_LIGHT: [f32; 3] = [-1.0, 0.3, 0.1];

impl RenderParams {
    /// What the level of detail needs of this render's view (scene::lod::View).
    pub fn lod_view(&self) -> crate::scene::lod::View {
        crate::scene::lod::View { camera: self.camera, width: self.width, height: self.height }
    }

    /// The radius the mesh and blend estimators smooth the mesh's own curvature over, for a
    /// mesh with `bounds` (scene::mesh_curvature::smoothing_radius at this render's view,
    /// kernel and estimator).
    pub fn mesh_smoothing_radius(&self, bounds: &crate::scene::BoundingSphere) -> f32 {
        crate::scene::mesh_curvature::smoothing_radius(
            bounds,
            &self.camera,
            self.width,
            self.height,
            self.enhancement.kernel,
            self.enhancement.estimator.mesh_smoothing_share(),
        )
    }

    /// The lights the frame is drawn with: those given, or the style's default.
    pub fn lights_in_use(&self) -> Vec<DirectionalLight> {
        if self.lights.is_empty() {
            default_lights(self.style.style)
        } else {
            self.lights.clone()
        }
    }

    /// The normal mode the enhancement pass runs with: --normal-mode for GBS, sharpen for
    /// normal enhancement only, none for the techniques that do not enhance normals.
    pub fn effective_normal_mode(&self) -> NormalMode {
        match self.technique {
            Technique::Gbs => self.enhancement.normal_mode,
            Technique::Normal => NormalMode::Sharpen,
            // Exaggerated shading blurs the normals at its own scales (FramePlan::exaggerated_radii);
            // the post-shading techniques work on the original shading's radiance.
            Technique::None
            | Technique::Rs
            | Technique::LightWarping
            | Technique::Exaggerated
            | Technique::UnsharpRadiance
            | Technique::Gradient => NormalMode::None,
        }
    }

    /// Checks every value against its range (usage errors).
    pub fn validate(&self) -> Result<()> {
        self.validated().map(drop)
    }

    /// Checks every value against its range (usage errors), and returns the parameters the
    /// passes run with (`supersampled`): what `Planned::new` derives a frame from.
    pub fn validated(&self) -> Result<RenderParams> {
        for (name, side) in [("image width", self.width), ("image height", self.height)] {
            if side == 0 || side > MAX_IMAGE_SIDE {
                return Err(Error::usage(format!("{name} is {side}; allowed: 1 to {MAX_IMAGE_SIDE} pixels")));
            }
        }
        if self.lights.len() > MAX_LIGHTS {
            return Err(Error::usage(format!(
                "{} lights given; allowed: 1 to {MAX_LIGHTS} (none: the style's default)",
                self.lights.len()
            )));
        }
        for light in &self.lights {
            let d = Vec3::from(light.direction);
            if !d.is_finite() || (d.length() - 1.0).abs() > 1e-3 {
                return Err(Error::usage(format!("light direction {:?} is not a unit vector", light.direction)));
            }
            for v in light.color {
                check_range("light colour", v, 0.0, 100.0)?;
            }
        }
        for v in self.background {
            check_range("--background", v, 0.0, 1.0)?;
        }
        table::validate(self)?;
        if self.technique == Technique::LightWarping && !self.enhancement.estimator.has_direction() {
            return Err(Error::usage(format!(
                "--technique light-warping turns the light along the curvature's direction, which --estimator {} does not give; use hessian, rs, divergence, shape-operator or blend",
                value_name(self.enhancement.estimator)
            )));
        }
        if self.technique == Technique::Exaggerated {
            self.exaggerated.validate(self.style.style)?;
        }
        if self.technique.post_shades() && !self.style.style.lights() {
            return Err(Error::usage(format!(
                "--technique {} works on the shaded radiance, and --style {} is a view of a buffer; use phong, toon or gooch",
                value_name(self.technique),
                value_name(self.style.style)
            )));
        }
        if self.technique == Technique::Gradient && self.tile != [0, 0] {
            return Err(Error::usage(GRADIENT_UNTILED.to_string()));
        }
        // The values the passes run with under --supersample (checked as they are made).
        self.supersampled()
    }

    /// The parameters the passes run with under `--supersample N` (these, when N is 1):
    /// the image N times as wide and as high, and every length in pixels N times as long so
    /// the filtered-down image keeps the look it has at N = 1: the blur's sigma, the
    /// derivative filter's support (r becomes N (r - 1) + 1 taps, at most MAX_KERNEL) and
    /// the curvature scale s_k (k_u + k_v are per pixel: N times smaller at N times the
    /// resolution, so s_k N keeps k = tanh(s_k (k_u + k_v)) the same). Errors when a scaled
    /// value leaves its range.
    pub fn supersampled(&self) -> Result<RenderParams> {
        let n = self.supersample.max(1);
        let mut p = self.clone();
        if n == 1 {
            return Ok(p);
        }
        p.supersample = 1;
        p.width = self.width * n;
        p.height = self.height * n;
        if p.width > MAX_IMAGE_SIDE || p.height > MAX_IMAGE_SIDE {
            return Err(Error::usage(format!(
                "--supersample {n} renders {}x{}; allowed: up to {MAX_IMAGE_SIDE} pixels a side",
                p.width, p.height
            )));
        }
        let e = &mut p.enhancement;
        e.sigma = self.enhancement.sigma * n as f32;
        if e.sigma > MAX_SIGMA {
            return Err(Error::usage(format!(
                "--supersample {n} with --sigma {} blurs with sigma {} pixels; allowed: up to {MAX_SIGMA} (lower --sigma or --supersample)",
                self.enhancement.sigma, e.sigma
            )));
        }
        e.kernel = (n * (self.enhancement.kernel - 1) + 1).min(MAX_KERNEL);
        e.curvature_scale = self.enhancement.curvature_scale * n as f32;
        if self.technique == Technique::Exaggerated {
            p.exaggerated = self.exaggerated.supersampled(n)?;
        }
        p.unsharp.sigma = self.unsharp.sigma * n as f32;
        if self.technique == Technique::UnsharpRadiance && p.unsharp.sigma > MAX_SIGMA {
            return Err(Error::usage(format!(
                "--supersample {n} with --unsharp-sigma {} blurs with sigma {} pixels; allowed: up to {MAX_SIGMA} (lower --unsharp-sigma or --supersample)",
                self.unsharp.sigma, p.unsharp.sigma
            )));
        }
        Ok(p)
    }
}

/// Binomial smoothing and derivative taps of the size-r derivative filter (SPEC section
/// 4): the derivative is a central difference [-1, 0, 1] convolved with a binomial of
/// length r - 2, scaled so that a ramp of slope 1 gives 1; the smoothing across it is a
/// binomial of length r summing to 1. Tap i sits at offset i - r / 2. r = 3 is Sobel.
pub fn derivative_filter(r: u32) -> (Vec<f32>, Vec<f32>) {
    let binomial = |n: usize| -> Vec<f64> {
        let mut row = vec![1.0f64];
        for _ in 1..n {
            let mut next = vec![1.0; row.len() + 1];
            for k in 1..row.len() {
                next[k] = row[k - 1] + row[k];
            }
            row = next;
        }
        row
    };
    let r = r as usize;
    let smooth = binomial(r);
    let total: f64 = smooth.iter().sum();
    let base = binomial(r - 2);
    let mut diff = vec![0.0f64; r];
    for (k, b) in base.iter().enumerate() {
        diff[k] -= b; // [-1, 0, 1] * base: -b at k, +b at k + 2
        diff[k + 2] += b;
    }
    let half = (r / 2) as f64;
    let slope: f64 = diff.iter().enumerate().map(|(i, d)| d * (i as f64 - half)).sum();
    (smooth.iter().map(|v| (v / total) as f32).collect(), diff.iter().map(|v| (v / slope) as f32).collect())
}

/// Parses "WxH", as in `--size 800x600`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) =
        text.split_once(['x', 'X']).ok_or_else(|| format!("{text:?} is not WIDTHxHEIGHT (for example 800x600)"))?;
    let side = |s: &str| -> Result<u32, String> {
        // Parsed wide, so that a negative side (--size=-800x600) is out of range, not "not a number".
        let v: i64 = s.trim().parse().map_err(|_| format!("{s:?} is not a whole number of pixels"))?;
        if v < 1 || v > MAX_IMAGE_SIDE as i64 {
            return Err(format!("{v} pixels; allowed: 1 to {MAX_IMAGE_SIDE}"));
        }
        Ok(v as u32)
    };
    Ok((side(w)?, side(h)?))
}

/// Parses "X,Y,Z" into three finite numbers.
pub fn parse_vec3(text: &str) -> Result<[f32; 3], String> {
    parse_numbers(text, "three numbers X,Y,Z")
}

/// Parses N comma-separated finite numbers; `what` names them for the message
/// ("three numbers X,Y,Z").
pub fn parse_numbers<const N: usize>(text: &str, what: &str) -> Result<[f32; N], String> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != N {
        return Err(format!("{text:?} is not {what}"));
    }
    let mut out = [0.0f32; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_finite(p)?;
    }
    Ok(out)
}

/// Parses a light direction "X,Y,Z" (toward the light, view space) into a unit vector.
pub fn parse_direction(text: &str) -> Result<[f32; 3], String> {
    let v = Vec3::from(parse_vec3(text)?);
    if v.length() < 1e-6 {
        return Err(format!("{text:?} has no direction (it is zero)"));
    }
    // A direction already of unit length is kept as written: normalizing it again moves
    // its last bits, and a printed command (`gbshade view`'s C key) must read back exactly.
    if (v.length() - 1.0).abs() < 1e-6 {
        return Ok(v.to_array());
    }
    Ok(v.normalize().to_array())
}

/// Parses a light `X,Y,Z[:R,G,B]`: the direction toward it (made unit) and its linear RGB
/// colour, white when absent (the colour's range is checked by validation).
pub fn parse_light(text: &str) -> Result<DirectionalLight, String> {
    let (direction, color) = match text.split_once(':') {
        Some((_, c)) if c.split(',').count() != 3 => {
            return Err(format!("light colour {c:?} is not three numbers R,G,B"))
        }
        Some((d, c)) => (d, parse_vec3(c).map_err(|e| format!("light colour: {e}"))?),
        None => (text, [1.0; 3]),
    };
    Ok(DirectionalLight { direction: parse_direction(direction)?, color })
}

/// Parses a background `R,G,B[,A]`; the alpha is 1 (opaque) when absent.
pub fn parse_background(text: &str) -> Result<[f32; 4], String> {
    match text.split(',').count() {
        3 => {
            let [r, g, b] = parse_vec3(text)?;
            Ok([r, g, b, 1.0])
        }
        4 => {
            let (rgb, a) = text.rsplit_once(',').expect("four parts");
            let [r, g, b] = parse_vec3(rgb)?;
            Ok([r, g, b, parse_finite(a)?])
        }
        _ => Err(format!("{text:?} is not R,G,B or R,G,B,A")),
    }
}

/// Parses a finite number.
pub fn parse_finite(text: &str) -> Result<f32, String> {
    let v: f32 = text.trim().parse().map_err(|_| format!("{text:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{text:?} is not a finite number"));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        RenderParams::default().validate().unwrap();
    }

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("800x600"), Ok((800, 600)));
        assert!(parse_size("0x600").unwrap_err().contains("allowed"));
        assert!(parse_size("800").is_err());
        // Fails if a negative side reads as "not a whole number" instead of out of range.
        assert_eq!(parse_size("-800x600"), Err("-800 pixels; allowed: 1 to 16384".to_string()));
    }

    #[test]
    fn derivative_filters_differentiate_ramps_exactly() {
        for r in (3..=MAX_KERNEL).step_by(2) {
            let (smooth, diff) = derivative_filter(r);
            let half = (r / 2) as f32;
            let sum: f32 = smooth.iter().sum();
            let ramp: f32 = diff.iter().enumerate().map(|(i, d)| d * (i as f32 - half)).sum();
            let constant: f32 = diff.iter().sum();
            assert!((sum - 1.0).abs() < 1e-6 && (ramp - 1.0).abs() < 1e-6 && constant.abs() < 1e-6, "r = {r}");
        }
        let (smooth, diff) = derivative_filter(3);
        assert_eq!(smooth, vec![0.25, 0.5, 0.25]);
        assert_eq!(diff, vec![-0.5, 0.0, 0.5]);
    }

    #[test]
    fn even_and_large_kernels_are_refused() {
        for kernel in [1, 4, 17] {
            let mut p = RenderParams::default();
            p.enhancement.kernel = kernel;
            assert!(p.validate().unwrap_err().to_string().contains("odd size from 3 to 15"));
        }
    }

    #[test]
    fn nan_is_refused() {
        assert!(parse_finite("NaN").is_err());
        assert!(parse_vec3("1,inf,0").is_err());
        let mut p = RenderParams::default();
        p.camera.zoom = f32::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("allowed"));
    }
}
