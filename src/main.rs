//! The `gbshade` command line: parse arguments, call the library, map errors to exit
//! codes (0 success, 2 usage error, 1 any other failure).

use clap::{Args, Parser, Subcommand};
use gbshade::params::{
    self, Enhancement, Lobe, Material, NormalMode, RenderParams, Style, StyleParams, Technique,
    ToonOrder,
};
use gbshade::scene::{self, builtin, CameraParams, DirectionalLight, Projection};
use gbshade::{output, Error, GpuOptions, Renderer, RunOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gbshade",
    version,
    about = "Geometry-based Shading: curvature-aware shape depiction, rendered headless on Vulkan"
)]
#[command(
    after_help = "Set GBSHADE_VALIDATION=1 to run with the Vulkan validation layer (synchronization validation on)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a model to a PNG (and optionally dump the G-buffer and timings).
    Render(RenderArgs),
    /// List the Vulkan devices and whether gbshade can use them.
    Devices,
}

#[derive(Args)]
struct RenderArgs {
    /// A .gltf or .glb file, or builtin:NAME (relief, sphere, torus, cylinder, plane).
    #[arg(long, value_name = "PATH|builtin:NAME", default_value_t = format!("builtin:{}", builtin::DEFAULT))]
    model: String,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = params::parse_size)]
    size: (u32, u32),
    /// Camera projection; both frame the model's bounding sphere.
    #[arg(long, value_enum, default_value_t = Projection::Perspective)]
    camera: Projection,
    /// Orbit around the model's vertical axis, degrees (any finite value).
    #[arg(long, default_value_t = 0.0, value_parser = params::parse_finite, allow_hyphen_values = true)]
    yaw: f32,
    /// Orbit above (+) or below (-) the model, degrees, -89 to 89.
    #[arg(long, default_value_t = 0.0, value_parser = params::parse_finite, allow_hyphen_values = true)]
    pitch: f32,
    /// Magnification, 0.01 to 100; 1 fits the model with a margin.
    #[arg(long, default_value_t = 1.0, value_parser = params::parse_finite)]
    zoom: f32,
    /// A directional light toward X,Y,Z in view space (x right, y up, z toward the eye);
    /// repeat for up to 8 lights. Default: -0.4,0.6,1.
    #[arg(long, value_name = "X,Y,Z", value_parser = params::parse_direction, allow_hyphen_values = true)]
    light: Vec<[f32; 3]>,
    /// Ambient term k_a L_a, linear RGB in [0, 1].
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3)]
    ambient: Option<[f32; 3]>,
    /// Diffuse colour k_d, linear RGB in [0, 1].
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3)]
    diffuse: Option<[f32; 3]>,
    /// Specular colour k_s, linear RGB in [0, 1].
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3)]
    specular: Option<[f32; 3]>,
    /// Blinn-Phong exponent f, 1 to 10000.
    #[arg(long, value_parser = params::parse_finite)]
    shininess: Option<f32>,
    #[command(flatten)]
    technique: TechniqueArgs,
    /// Output PNG.
    #[arg(long, value_name = "FILE.png", default_value = "gbshade.png")]
    out: PathBuf,
    /// Also write normal.exr (view-space normal, linear depth) and frame.json here.
    #[arg(long, value_name = "DIR")]
    dump: Option<PathBuf>,
    /// Print each pass's GPU milliseconds and the frame's.
    #[arg(long)]
    timings: bool,
    /// Frames to render and measure (the image is the last one).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100000))]
    frames: u32,
    /// Frames to render before measuring.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u32).range(0..=100000))]
    warmup: u32,
    /// Use the first Vulkan device whose name contains this (see `gbshade devices`).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
}

/// The technique and style (SPEC sections 3 to 6); unset values take params.rs defaults.
#[derive(Args)]
struct TechniqueArgs {
    /// gbs: Geometry-based Shading; none: the original shading (enhancement passes skipped).
    #[arg(long, value_enum, default_value_t = Technique::Gbs)]
    technique: Technique,
    /// A lighting style, or a view of a buffer (normals, enhanced-normals, curvature, depth).
    #[arg(long, value_enum, default_value_t = Style::Phong)]
    style: Style,
    /// How n' is made from n: none, smooth (eq. 5) or sharpen (eq. 6). [default: smooth]
    #[arg(long, value_enum)]
    normal_mode: Option<NormalMode>,
    /// Gaussian blur scale of the normal field, pixels, 0.3 to 16. [default: 1]
    #[arg(long, value_parser = params::parse_finite)]
    sigma: Option<f32>,
    /// Sharpening strength lambda_n of eq. 6, 0 to 20. [default: 1]
    #[arg(long, value_name = "LAMBDA_N", value_parser = params::parse_finite)]
    sharpen: Option<f32>,
    /// Blur only within one surface (no mixing across depth jumps). [default: true]
    #[arg(long, value_name = "BOOL")]
    depth_aware_blur: Option<bool>,
    /// Derivative filter size R for the curvature (odd, 3 to 15; 3 is Sobel). [default: 5]
    #[arg(long, value_name = "R", value_parser = parse_whole)]
    kernel: Option<u32>,
    /// s_k in k = tanh(s_k (k_u + k_v)), curvature per pixel; 0.01 to 1000. [default: 8]
    #[arg(long, value_parser = params::parse_finite)]
    curvature_scale: Option<f32>,
    /// Lower clamp of n'_z before D = -n'_xy / n'_z, 0.001 to 0.5. [default: 0.05]
    #[arg(long, value_parser = params::parse_finite)]
    nz_min: Option<f32>,
    /// Relative depth jump |z_tap - z| / z treated as a discontinuity, 0.001 to 1. [default: 0.04]
    #[arg(long, value_parser = params::parse_finite)]
    depth_threshold: Option<f32>,
    /// lambda_k of the diffuse lobe, 0 to 1000. [default: 2]
    #[arg(long, value_parser = params::parse_finite)]
    diffuse_lambda: Option<f32>,
    /// alpha of the diffuse lobe, 0.05 to 10 (< 1 exaggerates). [default: 0.7]
    #[arg(long, value_parser = params::parse_finite)]
    diffuse_alpha: Option<f32>,
    /// lambda_k of the specular lobe, 0 to 1000. [default: 2]
    #[arg(long, value_parser = params::parse_finite)]
    specular_lambda: Option<f32>,
    /// alpha of the specular lobe, 0.05 to 10. [default: 0.7]
    #[arg(long, value_parser = params::parse_finite)]
    specular_alpha: Option<f32>,
    /// Cartoon bands Q_L, 1 to 64. [default: 4]
    #[arg(long, value_parser = parse_whole)]
    toon_levels: Option<u32>,
    /// Cartoon power r on rho_d, 0.01 to 1. [default: 1]
    #[arg(long, value_parser = params::parse_finite)]
    toon_power: Option<f32>,
    /// Quantize before the scaling (eq. 13) or after it. [default: quantize-first]
    #[arg(long, value_enum)]
    toon_order: Option<ToonOrder>,
    /// Gooch cool base colour, linear RGB. [default: 0,0,0.55]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3)]
    gooch_cool: Option<[f32; 3]>,
    /// Gooch warm base colour, linear RGB. [default: 0.3,0.3,0]
    #[arg(long, value_name = "R,G,B", value_parser = params::parse_vec3)]
    gooch_warm: Option<[f32; 3]>,
    /// Share of k_d in the cool colour, 0 to 1. [default: 0.25]
    #[arg(long, value_parser = params::parse_finite)]
    gooch_alpha: Option<f32>,
    /// Share of k_d in the warm colour, 0 to 1. [default: 0.5]
    #[arg(long, value_parser = params::parse_finite)]
    gooch_beta: Option<f32>,
}

impl TechniqueArgs {
    fn apply(&self, params: &mut RenderParams) {
        params.technique = self.technique;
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
        let st: &mut StyleParams = &mut params.style;
        st.style = self.style;
        if let Some(levels) = self.toon_levels {
            st.toon_levels = levels;
        }
        set(&mut st.toon_power, self.toon_power);
        if let Some(order) = self.toon_order {
            st.toon_order = order;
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

fn parse_whole(text: &str) -> Result<u32, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a whole number"))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(e.exit_code() as u8);
        }
    };
    let result = match cli.command {
        Command::Render(args) => render(args),
        Command::Devices => devices(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gbshade: error: {e}");
            ExitCode::from(if e.is_usage() { 2 } else { 1 })
        }
    }
}

fn devices() -> Result<(), Error> {
    for d in gbshade::gpu::list_devices()? {
        let status = d
            .unusable
            .map(|u| format!("unusable: {u}"))
            .unwrap_or_else(|| "usable".into());
        println!(
            "{}  [{}, Vulkan {}, {}]  {}",
            d.name, d.kind, d.api_version, d.driver, status
        );
    }
    Ok(())
}

fn render(args: RenderArgs) -> Result<(), Error> {
    let defaults = Material::default();
    let mut params = RenderParams {
        width: args.size.0,
        height: args.size.1,
        camera: CameraParams {
            projection: args.camera,
            yaw: args.yaw,
            pitch: args.pitch,
            zoom: args.zoom,
            ..Default::default()
        },
        lights: if args.light.is_empty() {
            vec![DirectionalLight::default()]
        } else {
            args.light
                .iter()
                .map(|&d| DirectionalLight {
                    direction: d,
                    color: [1.0; 3],
                })
                .collect()
        },
        material: Material {
            ambient: args.ambient.unwrap_or(defaults.ambient),
            diffuse: args.diffuse.unwrap_or(defaults.diffuse),
            specular: args.specular.unwrap_or(defaults.specular),
            shininess: args.shininess.unwrap_or(defaults.shininess),
        },
        ..Default::default()
    };
    args.technique.apply(&mut params);
    params.validate()?;
    // Output locations are checked before any GPU work.
    if args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
        != Some("png")
    {
        return Err(Error::usage(format!(
            "--out {:?}: the output must be a .png file",
            args.out
        )));
    }
    output::prepare_dir(&output::parent_dir(&args.out))?;
    if let Some(dir) = &args.dump {
        output::prepare_dir(dir)?;
    }

    let mesh = scene::load_model(&args.model)?;
    let mut renderer = Renderer::new(&GpuOptions::from_env(args.device.clone()))?;
    let gpu_mesh = renderer.upload(&mesh)?;
    let run = RunOptions {
        warmup: args.warmup,
        frames: args.frames,
        read_buffers: args.dump.is_some(),
    };
    let out = renderer.render(&gpu_mesh, &params, &run)?;

    output::write_png(&args.out, out.width, out.height, &out.color)?;
    if let Some(dir) = &args.dump {
        write_dump(dir, &args.model, &params, &out, renderer.device_name())?;
    }
    if args.timings {
        println!(
            "{} on {}: {} triangles, {}x{}",
            args.model,
            renderer.device_name(),
            mesh.triangle_count(),
            out.width,
            out.height
        );
        print!("{}", out.timings.table());
    }
    eprintln!("wrote {}", args.out.display());
    let messages = renderer.validation_messages();
    if !messages.is_empty() {
        return Err(Error::Device(format!(
            "{} validation message(s) reported (see above)",
            messages.len()
        )));
    }
    Ok(())
}

fn write_dump(
    dir: &Path,
    model: &str,
    params: &RenderParams,
    out: &gbshade::RenderOutput,
    device: &str,
) -> Result<(), Error> {
    let (w, h) = (out.width, out.height);
    let mut written = vec!["normal.exr", "enhanced_normal.exr"];
    output::write_exr(
        &dir.join("normal.exr"),
        w,
        h,
        out.normal_depth.as_ref().expect("requested with --dump"),
    )?;
    output::write_exr(
        &dir.join("enhanced_normal.exr"),
        w,
        h,
        out.enhanced.as_ref().expect("requested with --dump"),
    )?;
    if let Some(curvature) = &out.curvature {
        output::write_exr(&dir.join("curvature.exr"), w, h, curvature)?;
        written.push("curvature.exr");
    }
    output::write_json(
        &dir.join("frame.json"),
        &output::frame_report(model, params, out, device),
    )?;
    written.push("frame.json");
    eprintln!("wrote {} in {}", written.join(", "), dir.display());
    Ok(())
}
