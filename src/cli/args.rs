//! Command-line arguments shared by the subcommands. The parameters of the table
//! (library params/table.rs: camera, technique, style, material, each with its default,
//! range, help and what reads it) become options through `ParamArgs`; what has a syntax of
//! its own (model, size, lights, background, frames, device, limits) is declared here.

use clap::{ArgMatches, Args, Command, FromArgMatches};
use gbshade::checks::check_whole;
use gbshade::params::table::{self, heading};
use gbshade::params::{self, Limits, Reads, RenderParams};
use gbshade::scene::{builtin, DirectionalLight};

/// What is rendered and from where: the model, image, camera, lights, frames, device.
#[derive(Args)]
pub struct SceneArgs {
    // The help names the built-ins from their list (scene::builtin::NAMES).
    #[arg(help_heading = heading::INPUT, long, short = 'm', value_name = "PATH|builtin:NAME", help = model_help())]
    pub model: Vec<String>,
    /// Image size in pixels. [default: 800x600; for `compare`, 400x300 per tile]
    // A value that starts with a dash (-800x600) is --size's, refused by parse_size with the
    // flag named, not an unknown flag "-8".
    #[arg(help_heading = heading::CAMERA, long, short = 's', value_name = "WxH", value_parser = params::parse_size, allow_hyphen_values = true)]
    pub size: Option<(u32, u32)>,
    /// A directional light toward X,Y,Z in view space (x right, y up, z toward the eye),
    /// with its linear RGB colour R,G,B, each 0 to 100 (default 1,1,1, white); repeat for
    /// up to 8 lights. [default: -0.4,0.6,1; for --style gooch -1,0.3,0.1, from the side]
    #[arg(help_heading = heading::STYLE, long, value_name = "X,Y,Z[:R,G,B]", value_parser = params::parse_light, allow_hyphen_values = true)]
    pub light: Vec<DirectionalLight>,
    /// Colour where no surface is, linear RGB in [0, 1], and its alpha A in [0, 1] (0: the
    /// PNG is transparent there; surfaces stay opaque). [default: 0.18,0.18,0.18,1, middle grey]
    #[arg(help_heading = heading::STYLE, long, value_name = "R,G,B[,A]", value_parser = params::parse_background, allow_hyphen_values = true)]
    pub background: Option<[f32; 4]>,
    /// Frames to render and measure (the image is the last one), 1 to 100000.
    #[arg(
        help_heading = heading::TIMING,
        long,
        default_value_t = 1,
        value_parser = clap::value_parser!(u32).range(1..=100000),
        allow_negative_numbers = true
    )]
    pub frames: u32,
    /// Frames to render before measuring, 0 to 100000.
    #[arg(
        help_heading = heading::TIMING,
        long,
        default_value_t = 0,
        value_parser = clap::value_parser!(u32).range(0..=100000),
        allow_negative_numbers = true
    )]
    pub warmup: u32,
    /// Use the first Vulkan device whose name contains this (see `gbshade devices`).
    #[arg(help_heading = heading::INPUT, long, value_name = "NAME")]
    pub device: Option<String>,
    /// Refuse models with more triangles than this (counted before the data is read).
    #[arg(
        help_heading = heading::LIMITS,
        long,
        value_name = "N",
        default_value_t = Limits::default().max_triangles,
        value_parser = whole::<u64>(|v| check_whole("--max-triangles", v, 1, Limits::MAX_TRIANGLES.into())),
        allow_negative_numbers = true
    )]
    pub max_triangles: u64,
    /// Refuse model files, external buffers and data URIs larger than this, MiB.
    #[arg(
        help_heading = heading::LIMITS,
        long,
        value_name = "MIB",
        default_value_t = Limits::default().max_file_mib,
        value_parser = whole::<u64>(|v| check_whole("--max-model-size", v, 1, Limits::MAX_MIB.into())),
        allow_negative_numbers = true
    )]
    pub max_model_size: u64,
    /// GPU memory a run may take, MiB (and never more than the device's largest heap): a
    /// frame whose targets exceed it renders in tiles that fit (`render`; `compare` refuses
    /// it), and a mesh that leaves no room for a 64x64 tile is refused.
    #[arg(
        help_heading = heading::LIMITS,
        long,
        value_name = "MIB",
        default_value_t = Limits::default().max_gpu_memory_mib,
        value_parser = whole::<u64>(|v| check_whole("--max-gpu-memory", v, 1, Limits::MAX_MIB.into())),
        allow_negative_numbers = true
    )]
    pub max_gpu_memory: u64,
}

/// The options declared here that a run may not read, with what must hold for it to read
/// them (the table's rows say theirs in params/table.rs): `SceneArgs::ignored` warns of them
/// as the table's flags are warned of.
const SCENE_READS: &[(&str, Reads)] = &[("--light", Reads::Lit)];

/// --model's help: the formats, and the built-ins by name from their list.
fn model_help() -> String {
    let names: Vec<&str> = builtin::NAMES.iter().map(|(n, _)| *n).collect();
    format!(
        "A .gltf, .glb, .obj, .ply or .stl file, or builtin:NAME ({}; `gbshade models` says what each is); \
         `render` takes several (repeat it, or list them after the options). [default: builtin:{}]",
        names.join(", "),
        builtin::DEFAULT
    )
}

/// `gbshade models`: each built-in model, what it is, and which is the default.
pub fn builtin_list() -> String {
    let width = builtin::NAMES.iter().map(|(n, _)| n.len()).max().unwrap_or(0) + gbshade::scene::BUILTIN_PREFIX.len();
    let mut text = String::new();
    for (name, what) in builtin::NAMES {
        let full = format!("{}{name}", gbshade::scene::BUILTIN_PREFIX);
        text += &format!("{full:<width$}  {what}\n");
    }
    text
}

impl SceneArgs {
    /// The options given here that a run with `params` does not read, each with the reason.
    pub fn ignored(&self, params: &RenderParams) -> Vec<(&'static str, String)> {
        SCENE_READS
            .iter()
            .filter(|(flag, _)| match *flag {
                "--light" => !self.light.is_empty(),
                _ => false,
            })
            .filter_map(|(flag, reads)| reads.unread_because(params).map(|why| (*flag, why)))
            .collect()
    }

    /// The one model of a command that renders one (`compare`): the default when none is given.
    pub fn single_model(&self) -> Result<String, gbshade::Error> {
        match self.model.as_slice() {
            [] => Ok(format!("{}{}", gbshade::scene::BUILTIN_PREFIX, builtin::DEFAULT)),
            [one] => Ok(one.clone()),
            many => Err(gbshade::Error::usage(format!("{} models given; this command renders one", many.len()))),
        }
    }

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
            lights: self.light.clone(), // none: the style's default (params::default_lights)
            background: self.background.unwrap_or(RenderParams::default().background),
            ..Default::default()
        }
    }
}

/// Every parameter of the table as an option; the values given override the defaults.
#[derive(Clone, Debug, Default)]
pub struct ParamArgs {
    matches: ArgMatches,
}

impl FromArgMatches for ParamArgs {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        Ok(ParamArgs { matches: matches.clone() })
    }
    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        self.matches = matches.clone();
        Ok(())
    }
}

impl Args for ParamArgs {
    fn augment_args(cmd: Command) -> Command {
        cmd.args(table::args())
    }
    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl ParamArgs {
    /// Overrides the values given on the command line, leaving the others; returns the
    /// flags given.
    pub fn apply(&self, params: &mut RenderParams) -> Vec<&'static str> {
        table::apply(params, &self.matches)
    }

    /// The flags given here that a run with `params` does not read, each with the reason.
    pub fn ignored(&self, params: &RenderParams) -> Vec<(&'static str, String)> {
        table::unread(&table::given(&self.matches), params)
    }
}

/// Starts collecting the timeline `--trace` asks for (src/gpu/trace.rs), once its folder is
/// checked (before any GPU work, like every output path); nothing without one.
pub fn start_trace(path: Option<&std::path::Path>, process: &str) -> Result<(), gbshade::Error> {
    if let Some(path) = path {
        gbshade::output::prepare_file(path)?;
        gbshade::trace::start(process);
    }
    Ok(())
}

/// Writes the timeline `start_trace` collected to `path`, warns when its GPU frames could
/// not be calibrated to the CPU's clock, and says where it went unless `quiet`.
pub fn finish_trace(path: Option<&std::path::Path>, quiet: bool) -> Result<(), gbshade::Error> {
    let Some(path) = path else { return Ok(()) };
    if let Some(warning) = gbshade::trace::finish(path)? {
        warn(&warning);
    }
    if !quiet {
        gbshade::error::eprint_line(&format!("wrote {} (a trace: open it in https://ui.perfetto.dev)", path.display()));
    }
    Ok(())
}

/// Prints one warning line on stderr.
pub fn warn(message: &str) {
    gbshade::error::eprint_line(&format!("gbshade: warning: {message}"));
}

/// Whether `--stats` (when `asked`) counts on `renderer`'s device: one warning naming the
/// device when it has no pipeline statistics queries, and the run goes on with timings only.
pub fn stats_on(renderer: &gbshade::Renderer, asked: bool) -> bool {
    let on = asked && renderer.gpu().properties.pipeline_statistics;
    if asked && !on {
        warn(&no_stats(renderer.device_name()));
    }
    on
}

/// The warning `stats_on` gives.
pub fn no_stats(device: &str) -> String {
    format!(
        "--stats: {device} has no pipeline statistics queries (Vulkan's pipelineStatisticsQuery feature); \
         timings only"
    )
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

/// How long an interleaved measurement (compare, bench) goes on: the rounds --frames asks
/// for, or as many as --precision needs.
#[derive(Args, Clone, Copy, Debug)]
pub struct MeasureArgs {
    /// Keep measuring (after --frames rounds) until every reported 95 % interval, each
    /// median's and each ratio's, is within ±PCT % of its estimate, or --max-seconds ends
    /// the run; the figures that stopped short are named. 0.1 to 50.
    #[arg(help_heading = heading::TIMING, long, value_name = "PCT", value_parser = parse_percent)]
    pub precision: Option<f64>,
    /// With --precision: measure for at most this many seconds, 1 to 86400.
    #[arg(help_heading = heading::TIMING, long, value_name = "S", default_value_t = 120.0, value_parser = parse_seconds)]
    pub max_seconds: f64,
}

impl MeasureArgs {
    /// The interleaved measurement's settings with `warmup` and `frames` rounds.
    pub fn settings(&self, warmup: u32, frames: u32) -> gbshade::bench::interleave::Settings {
        gbshade::bench::interleave::Settings {
            warmup,
            frames,
            precision: self.precision.map(|p| p / 100.0),
            max_seconds: self.max_seconds,
            ..Default::default()
        }
    }
}

fn parse_percent(text: &str) -> Result<f64, String> {
    match text.trim().trim_end_matches('%').parse::<f64>() {
        Ok(v) if (0.1..=50.0).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is out of range: a precision is 0.1 to 50 (per cent)")),
        Err(_) => Err(format!("{text:?} is not a number of per cent")),
    }
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if (1.0..=86400.0).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is out of range: 1 to 86400 seconds")),
        Err(_) => Err(format!("{text:?} is not a number of seconds")),
    }
}

/// How `--print-frame` writes the recorded frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameFormat {
    /// The listing: each step with what it read and wrote and the barriers before it.
    Text,
    /// A Graphviz digraph (dot -Tsvg frame.dot > frame.svg).
    Dot,
    /// A Mermaid flowchart (GitHub draws it in a ```mermaid block).
    Mermaid,
}

impl FrameFormat {
    /// The frame written in this format.
    pub fn write(self, listing: &gbshade::gpu::recorder::FrameListing) -> String {
        match self {
            FrameFormat::Text => listing.to_string(),
            FrameFormat::Dot => gbshade::gpu::graph::dot(listing),
            FrameFormat::Mermaid => gbshade::gpu::graph::mermaid(listing),
        }
    }
}
