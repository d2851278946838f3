//! Command-line arguments shared by the subcommands, and their conversion into
//! `RenderParams` (whose defaults, ranges and validation live in the library's params.rs).

use clap::Args;
use gbshade::frame::FramePlan;
use gbshade::params::{
    self, Enhancement, GoochOrder, Limits, Lobe, Material, NormalMode, RenderParams, Style, StyleParams, Technique,
    ToonOrder,
};
use gbshade::scene::{builtin, CameraParams, DirectionalLight, Projection};

/// What is rendered and from where: the model, image, camera, lights, frames, device.
#[derive(Args)]
pub struct SceneArgs {
    /// A .gltf or .glb file, or builtin:NAME (relief, sphere, torus, cylinder, plane).
    #[arg(long, value_name = "PATH|builtin:NAME", default_value_t = format!("builtin:{}", builtin::DEFAULT))]
    pub model: String,
    /// Image size in pixels. [default: 800x600; for `compare`, 400x300 per tile]
    #[arg(long, value_name = "WxH", value_parser = params::parse_size)]
    pub size: Option<(u32, u32)>,
    /// Camera projection; both frame the model's bounding sphere.
    #[arg(long, value_enum, default_value_t = Projection::Perspective)]
    pub camera: Projection,
    /// Orbit around the model's vertical axis, degrees, -3600 to 3600.
    #[arg(long, default_value_t = 0.0, value_parser = params::parse_finite, allow_negative_numbers = true)]
    pub yaw: f32,
    /// Orbit above (+) or below (-) the model, degrees, -89 to 89.
    #[arg(long, default_value_t = 0.0, value_parser = params::parse_finite, allow_negative_numbers = true)]
    pub pitch: f32,
    /// Magnification, 0.01 to 100; 1 fits the model with a margin.
    #[arg(long, default_value_t = 1.0, value_parser = params::parse_finite, allow_negative_numbers = true)]
    pub zoom: f32,
    /// A directional light toward X,Y,Z in view space (x right, y up, z toward the eye),
    /// with its linear RGB colour R,G,B, each 0 to 100 (default 1,1,1, white); repeat for
    /// up to 8 lights. [default: -0.4,0.6,1]
    #[arg(long, value_name = "X,Y,Z[:R,G,B]", value_parser = params::parse_light, allow_hyphen_values = true)]
    pub light: Vec<DirectionalLight>,
    /// Colour where no surface is, linear RGB in [0, 1], and its alpha A in [0, 1] (0: the
    /// PNG is transparent there; surfaces stay opaque). [default: 1,1,1,1]
    #[arg(long, value_name = "R,G,B[,A]", value_parser = params::parse_background, allow_hyphen_values = true)]
    pub background: Option<[f32; 4]>,
    /// Frames to render and measure (the image is the last one), 1 to 100000.
    #[arg(
        long,
        default_value_t = 1,
        value_parser = clap::value_parser!(u32).range(1..=100000),
        allow_negative_numbers = true
    )]
    pub frames: u32,
    /// Frames to render before measuring, 0 to 100000.
    #[arg(
        long,
        default_value_t = 0,
        value_parser = clap::value_parser!(u32).range(0..=100000),
        allow_negative_numbers = true
    )]
    pub warmup: u32,
    /// Use the first Vulkan device whose name contains this (see `gbshade devices`).
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
    /// Refuse models with more triangles than this (counted before the data is read).
    #[arg(
        long,
        value_name = "N",
        default_value_t = Limits::default().max_triangles,
        value_parser = whole::<u64>(|v| params::check_whole("--max-triangles", v, 1, Limits::MAX_TRIANGLES.into())),
        allow_negative_numbers = true
    )]
    pub max_triangles: u64,
    /// Refuse model files, external buffers and data URIs larger than this, MiB.
    #[arg(
        long,
        value_name = "MIB",
        default_value_t = Limits::default().max_file_mib,
        value_parser = whole::<u64>(|v| params::check_whole("--max-model-size", v, 1, Limits::MAX_MIB.into())),
        allow_negative_numbers = true
    )]
    pub max_model_size: u64,
    /// Refuse runs whose mesh and targets would take more GPU memory than this, MiB.
    #[arg(
        long,
        value_name = "MIB",
        default_value_t = Limits::default().max_gpu_memory_mib,
        value_parser = whole::<u64>(|v| params::check_whole("--max-gpu-memory", v, 1, Limits::MAX_MIB.into())),
        allow_negative_numbers = true
    )]
    pub max_gpu_memory: u64,
}

impl SceneArgs {
    /// The load and memory ceilings, validated.
    pub fn limits(&self) -> Result<Limits, gbshade::Error> {
        let limits = Limits {
            max_triangles: self.max_triangles,
            max_gpu_memory_mib: self.max_gpu_memory,
            max_file_mib: self.max_model_size,
        };
        limits.validate()?;
        Ok(limits)
    }

    /// The parameters these arguments give, with `default_size` when --size is absent
    /// (not yet validated: the caller applies overrides, then validates once).
    pub fn params(&self, default_size: (u32, u32)) -> RenderParams {
        let (width, height) = self.size.unwrap_or(default_size);
        RenderParams {
            width,
            height,
            camera: CameraParams {
                projection: self.camera,
                yaw: self.yaw,
                pitch: self.pitch,
                zoom: self.zoom,
                ..Default::default()
            },
            lights: if self.light.is_empty() { vec![DirectionalLight::default()] } else { self.light.clone() },
            background: self.background.unwrap_or(RenderParams::default().background),
            ..Default::default()
        }
    }
}

/// The technique and style (SPEC sections 3 to 6); unset values take params.rs defaults.
#[derive(Args)]
pub struct TechniqueArgs {
    /// gbs: Geometry-based Shading; none: the original shading (enhancement passes
    /// skipped); normal: normal enhancement only (eq. 6, no scaling); rs: Radiance
    /// Scaling (Vergne et al.). [default: gbs]
    #[arg(long, value_enum)]
    technique: Option<Technique>,
    /// A lighting style, or a view of a buffer (normals, enhanced-normals, curvature,
    /// depth). [default: phong]
    #[arg(long, value_enum)]
    style: Option<Style>,
    /// How n' is made from n: none, smooth (eq. 5) or sharpen (eq. 6); --technique gbs
    /// only (normal always sharpens). [default: smooth]
    #[arg(long, value_enum)]
    normal_mode: Option<NormalMode>,
    /// Gaussian blur scale of the normal field, pixels, 0.3 to 16; read when the normals
    /// are blurred (--technique normal, or gbs with a --normal-mode other than none). [default: 1]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    sigma: Option<f32>,
    /// Sharpening strength lambda_n of eq. 6, 0 to 20; read with --normal-mode sharpen
    /// (gbs) or --technique normal. [default: 1]
    #[arg(long, value_name = "LAMBDA_N", value_parser = params::parse_finite, allow_negative_numbers = true)]
    sharpen: Option<f32>,
    /// Blur only within one surface (no mixing across depth jumps); read when the normals
    /// are blurred. [default: true]
    #[arg(long, value_name = "BOOL")]
    depth_aware_blur: Option<bool>,
    /// Derivative filter size R for the curvature (odd, 3 to 15; 3 is Sobel); this and
    /// the next two are read when the curvature pass runs (--technique gbs or rs, or
    /// --style curvature). [default: 5]
    #[arg(long, value_name = "R", value_parser = whole::<u32>(params::check_kernel), allow_negative_numbers = true)]
    kernel: Option<u32>,
    /// s_k in k = tanh(s_k (k_u + k_v)), curvature per pixel; 0.01 to 1000. [default: 8]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    curvature_scale: Option<f32>,
    /// Grazing-normal threshold: pixels and taps with n'_z below this are not
    /// differentiated across (D = -n'_xy / n'_z explodes there), 0.001 to 0.5. [default: 0.05]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    nz_min: Option<f32>,
    /// Relative depth jump |z_tap - z| / z treated as a discontinuity, 0.001 to 1; read
    /// by the curvature pass and the depth-aware blur. [default: 0.04]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    depth_threshold: Option<f32>,
    /// lambda_k of the diffuse lobe, 0 to 1000; this and the next three are read by
    /// --technique gbs only. [default: 2]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    diffuse_lambda: Option<f32>,
    /// alpha of the diffuse lobe, 0.05 to 10 (< 1 exaggerates). [default: 0.7]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    diffuse_alpha: Option<f32>,
    /// lambda_k of the specular lobe, 0 to 1000. [default: 2]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    specular_lambda: Option<f32>,
    /// alpha of the specular lobe, 0.05 to 10. [default: 0.7]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    specular_alpha: Option<f32>,
    /// Radiance Scaling's fixed point a, 0.01 to 0.99 (reflectance left unchanged); this
    /// and the next two are read by --technique rs only. [default: 0.5]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    rs_alpha: Option<f32>,
    /// Radiance Scaling's enhancement gamma, 0 to 100. [default: 2]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    rs_gamma: Option<f32>,
    /// Radiance Scaling with MeshLab's softened slope -n_xy / n_z^0.4. [default: false]
    #[arg(long, value_name = "BOOL")]
    rs_soften: Option<bool>,
    /// Ambient term k_a L_a, linear RGB in [0, 1]. [default: 0.08,0.08,0.08]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3, allow_hyphen_values = true)]
    ambient: Option<[f32; 3]>,
    /// Diffuse colour k_d, linear RGB in [0, 1]. [default: 0.72,0.72,0.72]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3, allow_hyphen_values = true)]
    diffuse: Option<[f32; 3]>,
    /// Specular colour k_s, linear RGB in [0, 1]. [default: 0.25,0.25,0.25]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3, allow_hyphen_values = true)]
    specular: Option<[f32; 3]>,
    /// Blinn-Phong exponent f, 1 to 10000. [default: 40]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    shininess: Option<f32>,
    /// Cartoon bands Q_L, 1 to 64; this and the next two are read by --style toon
    /// only. [default: 4]
    #[arg(
        long,
        value_parser = whole::<u32>(|v| params::check_whole("--toon-levels", v, 1, params::MAX_TOON_LEVELS.into())),
        allow_negative_numbers = true
    )]
    toon_levels: Option<u32>,
    /// Cartoon power r on rho_d, 0.01 to 1. [default: 1]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    toon_power: Option<f32>,
    /// Quantize before the scaling (eq. 13) or after it. [default: quantize-first]
    #[arg(long, value_enum)]
    toon_order: Option<ToonOrder>,
    /// The cartoon's hard specular highlight, scaled like Blinn-Phong's. [default: true]
    #[arg(long, value_name = "BOOL")]
    toon_specular: Option<bool>,
    /// warm-lit: warm toward the light, cool away (Gooch et al. 1998); eq14-as-printed:
    /// the paper's printed order, cool at full light; read by --style gooch only. [default: warm-lit]
    #[arg(long, value_enum)]
    gooch_order: Option<GoochOrder>,
    /// Gooch cool base colour (0, 0, b), linear RGB in [0, 1]; this and the next three are
    /// read by --style gooch only. [default: 0,0,0.4]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3, allow_hyphen_values = true)]
    gooch_cool: Option<[f32; 3]>,
    /// Gooch warm base colour (y, y, 0), linear RGB in [0, 1]. [default: 0.4,0.4,0]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3, allow_hyphen_values = true)]
    gooch_warm: Option<[f32; 3]>,
    /// Share alpha_g of k_d in the cool colour, 0 to 1. [default: 0.2]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    gooch_alpha: Option<f32>,
    /// Share beta_g of k_d in the warm colour, 0 to 1. [default: 0.6]
    #[arg(long, value_parser = params::parse_finite, allow_negative_numbers = true)]
    gooch_beta: Option<f32>,
}

impl TechniqueArgs {
    /// Overrides the values given on the command line, leaving the others.
    pub fn apply(&self, params: &mut RenderParams) {
        if let Some(t) = self.technique {
            params.technique = t;
        }
        let e: &mut Enhancement = &mut params.enhancement;
        let set = |target: &mut f32, value: Option<f32>| {
            if let Some(v) = value {
                *target = v;
            }
        };
        if let Some(mode) = self.normal_mode {
            e.normal_mode = mode;
        }
        set(&mut e.sigma, self.sigma);
        set(&mut e.sharpen, self.sharpen);
        if let Some(b) = self.depth_aware_blur {
            e.depth_aware_blur = b;
        }
        if let Some(k) = self.kernel {
            e.kernel = k;
        }
        set(&mut e.curvature_scale, self.curvature_scale);
        set(&mut e.nz_min, self.nz_min);
        set(&mut e.depth_threshold, self.depth_threshold);
        let lobe = |lobe: &mut Lobe, lambda: Option<f32>, alpha: Option<f32>| {
            set(&mut lobe.lambda, lambda);
            set(&mut lobe.alpha, alpha);
        };
        lobe(&mut e.diffuse, self.diffuse_lambda, self.diffuse_alpha);
        lobe(&mut e.specular, self.specular_lambda, self.specular_alpha);
        let rs = &mut params.radiance_scaling;
        set(&mut rs.alpha, self.rs_alpha);
        set(&mut rs.gamma, self.rs_gamma);
        if let Some(b) = self.rs_soften {
            rs.soften = b;
        }
        let m: &mut Material = &mut params.material;
        for (target, value) in
            [(&mut m.ambient, self.ambient), (&mut m.diffuse, self.diffuse), (&mut m.specular, self.specular)]
        {
            if let Some(v) = value {
                *target = v;
            }
        }
        set(&mut m.shininess, self.shininess);
        let st: &mut StyleParams = &mut params.style;
        if let Some(style) = self.style {
            st.style = style;
        }
        if let Some(levels) = self.toon_levels {
            st.toon_levels = levels;
        }
        set(&mut st.toon_power, self.toon_power);
        if let Some(order) = self.toon_order {
            st.toon_order = order;
        }
        if let Some(b) = self.toon_specular {
            st.toon_specular = b;
        }
        if let Some(order) = self.gooch_order {
            st.gooch_order = order;
        }
        if let Some(c) = self.gooch_cool {
            st.gooch_cool = c;
        }
        if let Some(c) = self.gooch_warm {
            st.gooch_warm = c;
        }
        set(&mut st.gooch_alpha, self.gooch_alpha);
        set(&mut st.gooch_beta, self.gooch_beta);
    }
}

/// What a run must do for a flag to change its image.
#[derive(Clone, Copy)]
enum Reads {
    /// The enhancement sharpens the normals (eq. 6).
    Sharpening,
    /// The normals are blurred (any effective normal mode but none).
    Blur,
    /// The technique is this one.
    Technique(Technique),
    /// The curvature pass runs.
    Curvature,
    /// The curvature pass or the depth-aware blur runs (both compare depths).
    CurvatureOrDepthAwareBlur,
    /// The style is this one.
    Style(Style),
}

/// A value-enum's command-line name, as the messages spell it.
fn name(value: impl clap::ValueEnum) -> String {
    value.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default()
}

impl Reads {
    /// Why a run with `p` does not read the flag, or None when it does.
    fn unread_because(self, p: &RenderParams) -> Option<String> {
        let plan = FramePlan::for_params(p);
        let (technique, style) = (name(p.technique), name(p.style.style));
        let no_enhancement = || match p.technique {
            Technique::Gbs => format!("--normal-mode is {}", name(p.enhancement.normal_mode)),
            _ => format!("--technique {technique} does not enhance the normals"),
        };
        let no_curvature = || {
            format!("the curvature pass does not run under --technique {technique} with --style {style} (it runs for gbs, rs or --style curvature)")
        };
        match self {
            Reads::Sharpening => (p.effective_normal_mode() != NormalMode::Sharpen).then(|| {
                format!(
                    "{}; sharpening needs --normal-mode sharpen under --technique gbs, or --technique normal",
                    no_enhancement()
                )
            }),
            Reads::Blur => (!plan.enhance).then(|| format!("{}, so the normals are not blurred", no_enhancement())),
            Reads::Technique(t) => (p.technique != t)
                .then(|| format!("only --technique {} reads it, and the technique is {technique}", name(t))),
            Reads::Curvature => (!plan.curvature).then(no_curvature),
            Reads::CurvatureOrDepthAwareBlur => {
                let aware_blur = plan.enhance && p.enhancement.depth_aware_blur;
                (!plan.curvature && !aware_blur).then(|| format!("{}, and no depth-aware blur runs", no_curvature()))
            }
            Reads::Style(s) => {
                (p.style.style != s).then(|| format!("only --style {} reads it, and the style is {style}", name(s)))
            }
        }
    }
}

impl TechniqueArgs {
    /// The flags that only some runs read, whether each was given, and what reads it: the
    /// one table of these rules.
    fn conditional_flags(&self) -> [(&'static str, bool, Reads); 24] {
        use Reads as R;
        [
            ("--sharpen", self.sharpen.is_some(), R::Sharpening),
            ("--sigma", self.sigma.is_some(), R::Blur),
            ("--depth-aware-blur", self.depth_aware_blur.is_some(), R::Blur),
            ("--normal-mode", self.normal_mode.is_some(), R::Technique(Technique::Gbs)),
            ("--diffuse-lambda", self.diffuse_lambda.is_some(), R::Technique(Technique::Gbs)),
            ("--diffuse-alpha", self.diffuse_alpha.is_some(), R::Technique(Technique::Gbs)),
            ("--specular-lambda", self.specular_lambda.is_some(), R::Technique(Technique::Gbs)),
            ("--specular-alpha", self.specular_alpha.is_some(), R::Technique(Technique::Gbs)),
            ("--rs-alpha", self.rs_alpha.is_some(), R::Technique(Technique::Rs)),
            ("--rs-gamma", self.rs_gamma.is_some(), R::Technique(Technique::Rs)),
            ("--rs-soften", self.rs_soften.is_some(), R::Technique(Technique::Rs)),
            ("--kernel", self.kernel.is_some(), R::Curvature),
            ("--curvature-scale", self.curvature_scale.is_some(), R::Curvature),
            ("--nz-min", self.nz_min.is_some(), R::Curvature),
            ("--depth-threshold", self.depth_threshold.is_some(), R::CurvatureOrDepthAwareBlur),
            ("--toon-levels", self.toon_levels.is_some(), R::Style(Style::Toon)),
            ("--toon-power", self.toon_power.is_some(), R::Style(Style::Toon)),
            ("--toon-order", self.toon_order.is_some(), R::Style(Style::Toon)),
            ("--toon-specular", self.toon_specular.is_some(), R::Style(Style::Toon)),
            ("--gooch-order", self.gooch_order.is_some(), R::Style(Style::Gooch)),
            ("--gooch-cool", self.gooch_cool.is_some(), R::Style(Style::Gooch)),
            ("--gooch-warm", self.gooch_warm.is_some(), R::Style(Style::Gooch)),
            ("--gooch-alpha", self.gooch_alpha.is_some(), R::Style(Style::Gooch)),
            ("--gooch-beta", self.gooch_beta.is_some(), R::Style(Style::Gooch)),
        ]
    }

    /// The flags given here that a run with `params` does not read, each with the reason.
    pub fn ignored(&self, params: &RenderParams) -> Vec<(&'static str, String)> {
        self.conditional_flags()
            .into_iter()
            .filter(|&(_, given, _)| given)
            .filter_map(|(flag, _, reads)| reads.unread_because(params).map(|why| (flag, why)))
            .collect()
    }
}

/// Prints one warning line on stderr.
pub fn warn(message: &str) {
    eprintln!("gbshade: warning: {message}");
}

/// A parser of whole numbers into the unsigned type T. A whole number that T cannot hold
/// (a negative one, say) gets `check`'s message, the one validation gives, so that it
/// names the allowed range rather than saying "not a whole number".
fn whole<T: TryFrom<i128>>(
    check: fn(i128) -> Result<(), gbshade::Error>,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static {
    move |text| {
        let value: i128 = text.trim().parse().map_err(|_| format!("{text:?} is not a whole number"))?;
        T::try_from(value).map_err(|_| match check(value) {
            Err(e) => e.to_string(),
            Ok(()) => format!("{value} is out of range"),
        })
    }
}
