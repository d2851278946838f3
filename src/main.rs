//! The `gbshade` command line: parse arguments, call the library, map errors to exit
//! codes (0 success, 2 usage error, 1 any other failure).

mod cli;

use clap::parser::ValueSource;
use clap::{ArgMatches, CommandFactory, FromArgMatches, Parser, Subcommand};
use cli::args::SceneArgs;
use cli::stdout;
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
    /// No progress bar, no "wrote" lines, no batch summary and no compare tables, for scripts
    /// (warnings and errors still print; render --timings and --print-frame still print).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render models to images: PNG (8 or 16 bits), EXR, or a turntable as APNG or GIF.
    Render(cli::render::RenderArgs),
    /// Render one scene with several techniques or parameter sets into a labelled montage
    /// (each variant timed over 5 frames after 2 warm-up frames unless --frames/--warmup say).
    Compare(cli::compare::CompareArgs),
    /// Benchmark sweeps: the paper's Table 1 and cost-growth charts.
    Bench(cli::bench::BenchArgs),
    /// Curvature estimators against analytic ground truth: errors, sign, GPU time; CSV,
    /// JSON, markdown and charts (full sweep about 4 minutes on lavapipe, --quick 20 s).
    Accuracy(cli::accuracy::AccuracyArgs),
    /// Render the jobs of a TOML or JSON file in one process, with a summary at the end
    /// (`gbshade batch --help` lists the job-file keys).
    // The keys come from the definitions the batch parser reads.
    #[command(after_long_help = cli::batch::keys_help())]
    Batch(cli::batch::BatchArgs),
    /// Compare two images with FLIP: mean, percentiles, share of pixels over a threshold,
    /// largest channel difference, a heat map; exit code 3 beyond --max-mean/--max-p99.
    Diff(cli::diff::DiffArgs),
    /// Render a manifest's renders in one process, compare each with its reference image
    /// by FLIP and write a report (Markdown and HTML); exit code 3 on any regression or
    /// missing reference; --bless writes the references.
    Check(cli::check::CheckArgs),
    /// Show a model live in a window: the same frame as render, with orbit (left drag), pan
    /// (right or middle drag, shift+left), zoom (wheel), R reset, O orthographic/perspective,
    /// 1-9 style, C print the render command, S screenshot, Q or Esc quit.
    View(cli::view::ViewArgs),
    /// List the built-in models (builtin:NAME, for --model or as MODEL) and what each is.
    Models,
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

/// The command line's definition, each option's help one line under `-h` and whole under
/// `--help` (cli/help.rs).
fn command() -> clap::Command {
    cli::help::split(Cli::command())
}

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
    let parsed = command().try_get_matches().and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    let (cli, matches) = match parsed {
        Ok(parsed) => parsed,
        Err(e) => {
            // --help and --version go to stdout, through the one place that prints there;
            // a usage error to stderr in the voice of every other error.
            if e.use_stderr() {
                gbshade::error::eprint_text(&format!("{}", usage_error(&e)));
            } else {
                stdout::print(&e.render().to_string());
                if let Err(e) = stdout::finish() {
                    return failure(&e);
                }
            }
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
        Command::Bench(args) => cli::bench::run(args, cli.quiet),
        Command::Batch(args) => cli::batch::command(args, cli.quiet),
        Command::Diff(args) => cli::diff::run(args, cli.quiet),
        Command::Check(args) => cli::check::run(args, cli.quiet),
        Command::Accuracy(args) => cli::accuracy::run(args, cli.quiet),
        Command::Models => {
            stdout::print(&cli::args::builtin_list());
            Ok(())
        }
        Command::Devices { json } => devices(json),
        Command::Completions { shell } => {
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut command(), "gbshade", &mut script);
            stdout::print(&String::from_utf8_lossy(&script));
            Ok(())
        }
        Command::Man { command } => man(command.as_deref()),
    };
    // The command's own failure first; else a failure to print (a full disk, not a
    // closed reader: see cli/stdout.rs).
    match result.and_then(|()| stdout::finish()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => failure(&e),
    }
}

/// clap's message for a usage error, beginning `gbshade: error:` as every other error does
/// (clap's own begins `error:`).
fn usage_error(e: &clap::Error) -> String {
    let text = e.render().to_string();
    match text.strip_prefix("error: ") {
        Some(rest) => format!("gbshade: error: {rest}"),
        // Not an error: the help clap shows for a command given without its subcommand.
        None => text,
    }
}

/// Prints `e` on stderr and returns its exit code: 2 for usage errors, 3 for images that
/// differ beyond their bounds (diff, check), 1 for the others.
fn failure(e: &Error) -> ExitCode {
    gbshade::error::eprint_line(&format!("gbshade: error: {e}"));
    ExitCode::from(match () {
        _ if e.is_usage() => 2,
        _ if e.is_difference() => 3,
        _ => 1,
    })
}

fn devices(json: bool) -> Result<(), Error> {
    let devices = gbshade::gpu::list_devices()?;
    if json {
        stdout::println(&serde_json::to_string_pretty(&devices).map_err(|e| Error::Output(e.to_string()))?);
        return Ok(());
    }
    for d in devices {
        let status = d.unusable.map(|u| format!("unusable: {u}")).unwrap_or_else(|| "usable".into());
        // A 1.2 device's extensions that carry the 1.3 features (gpu/api.rs), where it takes them.
        let with = d.vulkan.as_deref().and_then(|v| v.split_once(" with ")).map(|(_, e)| format!(" with {e}"));
        let api = format!("Vulkan {}{}", d.api_version, with.unwrap_or_default());
        stdout::println(&format!("{}  [{}, {api}, {}]  {}", d.name, d.kind, d.driver, status));
    }
    Ok(())
}

/// Examples for the man pages: (the command they belong to, what it does, the command).
/// The main page shows one of each command's.
const EXAMPLES: &[(&str, &str, &str)] = &[
    (
        "render",
        "Render a model with Geometry-based Shading (the default) in the toon style:",
        "gbshade render bunny.glb --style toon --out bunny.png",
    ),
    (
        "render",
        "A turntable of 36 views as one animated PNG:",
        "gbshade render dragon.glb --turntable 36 --size 400x300 --out dragon.apng",
    ),
    (
        "render",
        "Every model of a folder into out/ (created), with the passes' GPU times:",
        "gbshade render 'models/*.glb' --out out/ --timings",
    ),
    (
        "render",
        "The G-buffer, enhanced normals, curvature and frame.json beside the image:",
        "gbshade render builtin:torus --out torus.png --dump torus-buffers/",
    ),
    (
        "view",
        "Turn a model live in a window, starting in the toon style; C prints the render command of the view:",
        "gbshade view bunny.glb --style toon",
    ),
    ("compare", "The four techniques side by side, each timed:", "gbshade compare --model bunny.glb --out compare.png"),
    (
        "compare",
        "Two parameter sets of your own:",
        "gbshade compare --model bunny.glb --variant 'k3: --kernel 3' --variant 'k9: --kernel 9'",
    ),
    (
        "bench",
        "The reduced Table 1 sweep and its growth charts:",
        "gbshade bench --table1 --growth --quick --out bench/",
    ),
    ("accuracy", "The estimators against analytic truth, reduced sweep:", "gbshade accuracy --quick --out accuracy/"),
    (
        "batch",
        "The jobs of a file, split over two machines (this is the first):",
        "gbshade batch jobs.toml --shard 0/2",
    ),
    (
        "diff",
        "Two renders compared by FLIP, with a heat map, failing beyond a mean of 0.01:",
        "gbshade diff before.png after.png --heatmap heat.png --max-mean 0.01",
    ),
    (
        "check",
        "The renders of a manifest against their references, for CI:",
        "gbshade check renders.toml --report report/",
    ),
    ("models", "The built-in models, to render without a file:", "gbshade models"),
    ("devices", "The Vulkan devices as JSON:", "gbshade devices --json"),
    (
        "completions",
        "Completion for bash:",
        "gbshade completions bash > ~/.local/share/bash-completion/completions/gbshade",
    ),
    ("man", "Install the man pages:", "gbshade man > gbshade.1; gbshade man render > gbshade-render.1"),
];

/// The EXIT STATUS section, the same for every command.
const EXIT_STATUS: &str = "0: success (also when standard output's reader closed early, as with | head).\n\
    1: a failure of the model, the device, a file, or standard output (a full disk); in a batch, any job failed.\n\
    2: a usage error: an unknown option or key, a value out of its range, a malformed job file.\n\
    3: diff: the images differ beyond --max-mean or --max-p99; check: a render differs from its reference beyond its tolerances, or a reference is missing.";

/// The man page of gbshade, or of one subcommand, generated from the clap definitions,
/// with EXAMPLES and EXIT STATUS after them.
fn man(command: Option<&str>) -> Result<(), Error> {
    let cli = self::command();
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
    let mut roff = Vec::new();
    clap_mangen::Man::new(page).render(&mut roff).map_err(|e| Error::io("the man page", e))?;
    let mut seen = Vec::new();
    let examples = EXAMPLES.iter().filter(|(of, _, _)| match command {
        Some(name) => *of == name,
        None if seen.contains(of) => false,
        None => {
            seen.push(*of);
            true
        }
    });
    let mut extra = String::new();
    for (_, what, line) in examples {
        extra += &format!(".TP\n{}\n{}\n", roff_text(what), roff_text(line));
    }
    if !extra.is_empty() {
        extra = format!(".SH EXAMPLES\n{extra}");
    }
    extra += ".SH \"EXIT STATUS\"\n";
    for line in EXIT_STATUS.lines() {
        extra += &format!(".TP\n{}\n", roff_text(line.trim()).replacen(": ", "\n", 1));
    }
    stdout::print(&String::from_utf8_lossy(&roff));
    stdout::print(&extra);
    Ok(())
}

/// Text escaped for roff: backslashes and hyphens, and a leading dot or quote.
fn roff_text(text: &str) -> String {
    let escaped = text.replace('\\', "\\e").replace('-', "\\-");
    if escaped.starts_with(['.', '\'']) {
        format!("\\&{escaped}")
    } else {
        escaped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_man_page_example_parses_and_each_command_has_one() {
        for (command, _, line) in EXAMPLES {
            // The command itself, before any shell redirection or second command; quoted
            // words with spaces ('k3: --kernel 3') rejoin as one argument.
            let mut args: Vec<String> = Vec::new();
            let mut open = false;
            for raw in line.split([';', '>']).next().unwrap().split_whitespace() {
                let word = raw.trim_matches('\'');
                match args.last_mut() {
                    Some(last) if open => *last = format!("{last} {word}"),
                    _ => args.push(word.to_string()),
                }
                open ^= raw.matches('\'').count() % 2 == 1;
            }
            assert_eq!(args.get(1).map(String::as_str), Some(*command), "{line}");
            if let Err(e) = super::command().try_get_matches_from(&args) {
                panic!("{line}: {e}");
            }
        }
        for sub in command().get_subcommands() {
            assert!(EXAMPLES.iter().any(|(c, _, _)| *c == sub.get_name()), "no example of {}", sub.get_name());
        }
    }
}
