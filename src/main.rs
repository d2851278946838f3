//! The `gbshade` command line: parse arguments, call the library, map errors to exit
//! codes (0 success, 2 usage error, 1 any other failure).

mod cli;

use clap::parser::ValueSource;
use clap::{ArgMatches, CommandFactory, FromArgMatches, Parser, Subcommand};
use cli::args::SceneArgs;
use gbshade::Error;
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
    /// No progress bar and no "wrote" lines, for scripts (warnings and errors still print).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render models to images: PNG (8 or 16 bits), EXR, or a turntable as APNG or GIF.
    Render(cli::render::RenderArgs),
    /// Show a model live in a window: the same frame as render, with orbit (left drag), pan
    /// (right or middle drag, shift+left), zoom (wheel), R reset, O orthographic/perspective,
    /// 1-9 style, C print the render command, S screenshot, Q or Esc quit.
    View(cli::view::ViewArgs),
    /// Render one scene with several techniques or parameter sets into a labelled montage
    /// (each variant timed over 5 frames after 2 warm-up frames unless --frames/--warmup say).
    Compare(cli::compare::CompareArgs),
    /// Benchmark sweeps: the paper's Table 1 and cost-growth charts.
    Bench(cli::bench::BenchArgs),
    /// Curvature estimators against analytic ground truth: errors, sign, GPU time; CSV,
    /// JSON, markdown and charts (full sweep about 4 minutes on lavapipe, --quick 20 s).
    Accuracy(cli::accuracy::AccuracyArgs),
    /// Render the jobs of a TOML or JSON file in one process, with a summary at the end.
    Batch(cli::batch::BatchArgs),
    /// List the Vulkan devices and whether gbshade can use them.
    Devices {
        /// Print them as a JSON list (name, kind, api_version, driver, unusable).
        #[arg(long)]
        json: bool,
    },
    /// Print a shell completion script (for example: gbshade completions bash > gbshade.bash).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff): gbshade man > gbshade.1, or one command's: gbshade man render.
    Man {
        /// A subcommand, for its own page (gbshade-render.1).
        command: Option<String>,
    },
}

/// Frames when timings are shown and --frames/--warmup are not given: a single cold frame
/// pays for first-use costs (pipeline and shader compilation on first dispatch, page
/// faults in fresh targets), which made the first tile of `compare` look slower.
const TIMED_WARMUP: u32 = 2;
const TIMED_FRAMES: u32 = 5;

/// Whether `id` was given on the command line (not just its default).
fn given(matches: &ArgMatches, id: &str) -> bool {
    matches.value_source(id) == Some(ValueSource::CommandLine)
}

/// Sets the timed defaults on a subcommand's scene arguments unless they were given.
fn timed_defaults(scene: &mut SceneArgs, matches: &ArgMatches) {
    if !given(matches, "frames") {
        scene.frames = TIMED_FRAMES;
    }
    if !given(matches, "warmup") {
        scene.warmup = TIMED_WARMUP;
    }
}

fn main() -> ExitCode {
    // Parsed in two steps to see which flags were given: the timed defaults apply only
    // where --frames and --warmup were not.
    let parsed = Cli::command().try_get_matches().and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    let (cli, matches) = match parsed {
        Ok(parsed) => parsed,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(e.exit_code() as u8);
        }
    };
    let sub = matches.subcommand().map(|(_, m)| m.clone()).unwrap_or_default();
    let result = match cli.command {
        Command::Render(mut args) => {
            if args.timings || args.timings_out.is_some() {
                timed_defaults(&mut args.scene, &sub);
            }
            cli::render::command(args, cli.quiet)
        }
        Command::View(args) => cli::view::command(args, cli.quiet),
        Command::Compare(mut args) => {
            timed_defaults(&mut args.scene, &sub);
            cli::compare::run(args, cli.quiet)
        }
        Command::Bench(args) => cli::bench::run(args),
        Command::Batch(args) => cli::batch::command(args, cli.quiet),
        Command::Accuracy(args) => cli::accuracy::run(args, cli.quiet),
        Command::Devices { json } => devices(json),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "gbshade", &mut std::io::stdout());
            Ok(())
        }
        Command::Man { command } => man(command.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gbshade: error: {e}");
            ExitCode::from(if e.is_usage() { 2 } else { 1 })
        }
    }
}

fn devices(json: bool) -> Result<(), Error> {
    let devices = gbshade::gpu::list_devices()?;
    if json {
        println!("{}", serde_json::to_string_pretty(&devices).map_err(|e| Error::Output(e.to_string()))?);
        return Ok(());
    }
    for d in devices {
        let status = d.unusable.map(|u| format!("unusable: {u}")).unwrap_or_else(|| "usable".into());
        println!("{}  [{}, Vulkan {}, {}]  {}", d.name, d.kind, d.api_version, d.driver, status);
    }
    Ok(())
}

/// The man page of gbshade, or of one subcommand, generated from the clap definitions.
fn man(command: Option<&str>) -> Result<(), Error> {
    let cli = Cli::command();
    let page = match command {
        None => cli,
        Some(name) => {
            let names: Vec<String> = cli.get_subcommands().map(|c| c.get_name().to_string()).collect();
            let sub = cli
                .find_subcommand(name)
                .ok_or_else(|| Error::usage(format!("no command {name:?}; the commands are {}", names.join(", "))))?;
            let title = format!("gbshade-{name}");
            sub.clone().name(title.clone()).display_name(title).version(env!("CARGO_PKG_VERSION"))
        }
    };
    clap_mangen::Man::new(page).render(&mut std::io::stdout()).map_err(|e| Error::io("standard output", e))
}
