//! The `gbshade` command line: parse arguments, call the library, map errors to exit
//! codes (0 success, 2 usage error, 1 any other failure).

mod cli;

use clap::parser::ValueSource;
use clap::{ArgMatches, Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use cli::args::{ParamArgs, SceneArgs};
use gbshade::params::{self, RenderParams};
use gbshade::scene;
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
    /// Render one scene with several techniques or parameter sets into a labelled montage
    /// (each variant timed over 5 frames after 2 warm-up frames unless --frames/--warmup say).
    Compare(cli::compare::CompareArgs),
    /// Benchmark sweeps: the paper's Table 1 and cost-growth charts.
    Bench(cli::bench::BenchArgs),
    /// List the Vulkan devices and whether gbshade can use them.
    Devices,
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    technique: ParamArgs,
    /// Output PNG.
    #[arg(long, value_name = "FILE.png", default_value = "gbshade.png")]
    out: PathBuf,
    /// Also write normal.exr, enhanced_normal.exr, curvature.exr and frame.json here.
    #[arg(long, value_name = "DIR")]
    dump: Option<PathBuf>,
    /// Print each pass's GPU milliseconds and the frame's (over 5 frames after 2 warm-up
    /// frames unless --frames/--warmup say).
    #[arg(long)]
    timings: bool,
    /// Print the frame as recorded: each pass with the images it read and wrote and the
    /// barriers before it (stage / access / layout, from -> to).
    #[arg(long)]
    print_frame: bool,
    /// Write every measured frame's pass, frame and CPU wall milliseconds and their
    /// statistics here (as --timings, 5 frames after 2 warm-up frames by default).
    #[arg(long, value_name = "FILE.json|FILE.csv")]
    timings_out: Option<PathBuf>,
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
            render(args)
        }
        Command::Compare(mut args) => {
            timed_defaults(&mut args.scene, &sub);
            cli::compare::run(args)
        }
        Command::Bench(args) => cli::bench::run(args),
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
        let status = d.unusable.map(|u| format!("unusable: {u}")).unwrap_or_else(|| "usable".into());
        println!("{}  [{}, Vulkan {}, {}]  {}", d.name, d.kind, d.api_version, d.driver, status);
    }
    Ok(())
}

fn render(args: RenderArgs) -> Result<(), Error> {
    let mut params = args.scene.params((params::DEFAULT_WIDTH, params::DEFAULT_HEIGHT));
    args.technique.apply(&mut params);
    params.validate()?;
    for (flag, why) in args.technique.ignored(&params) {
        cli::args::warn(&format!("{flag} has no effect: {why}"));
    }
    let limits = args.scene.limits()?;
    // Output locations are checked before any GPU work.
    output::prepare_png(&args.out)?;
    if let Some(path) = &args.timings_out {
        gbshade::bench::samples::Format::of(path)?;
        output::prepare_dir(&output::parent_dir(path), false)?;
    }
    if let Some(dir) = &args.dump {
        output::prepare_dir(dir, true)?;
    }

    let model = &args.scene.model;
    let mesh = scene::load_model_with_limits(model, &limits)?;
    let mut renderer = Renderer::new(&GpuOptions::from_env(args.scene.device.clone()))?;
    renderer.check_memory(&mesh, params.width, params.height, &limits)?;
    let gpu_mesh = renderer.upload(&mesh)?;
    let run = RunOptions { warmup: args.scene.warmup, frames: args.scene.frames, read_buffers: args.dump.is_some() };
    let out = renderer.render(&gpu_mesh, &params, &run)?;

    output::write_png(&args.out, out.width, out.height, &out.color)?;
    if let Some(dir) = &args.dump {
        write_dump(dir, model, &params, &out, renderer.device_name())?;
    }
    if args.print_frame {
        print!("{}", out.listing);
    }
    if args.timings {
        println!(
            "{} on {}: {} triangles, {}x{}",
            model,
            renderer.device_name(),
            mesh.triangle_count(),
            out.width,
            out.height
        );
        print!("{}", out.timings.table());
    }
    eprintln!("wrote {}", args.out.display());
    if let Some(path) = &args.timings_out {
        let driver = renderer.gpu().properties.driver.clone();
        let context = gbshade::bench::samples::Context {
            model,
            triangles: mesh.triangle_count(),
            device: renderer.device_name(),
            driver: &driver,
            warmup: run.warmup,
        };
        gbshade::bench::samples::write(path, &out, &context)?;
        eprintln!("wrote {}", path.display());
    }
    renderer.check_validation()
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
    output::write_exr(&dir.join("normal.exr"), w, h, out.normal_depth.as_ref().expect("requested with --dump"))?;
    output::write_exr(&dir.join("enhanced_normal.exr"), w, h, out.enhanced.as_ref().expect("requested with --dump"))?;
    if let Some(blurred) = &out.blurred {
        output::write_exr(&dir.join("blurred_normal.exr"), w, h, blurred)?;
        let lambda = params.enhancement.sharpen;
        let normals = out.normal_depth.as_ref().expect("requested with --dump");
        output::write_exr(
            &dir.join("sharpen_difference.exr"),
            w,
            h,
            &output::sharpen_difference(normals, blurred, lambda),
        )?;
        written.extend(["blurred_normal.exr", "sharpen_difference.exr"]);
    }
    if let Some(curvature) = &out.curvature {
        output::write_exr(&dir.join("curvature.exr"), w, h, curvature)?;
        written.push("curvature.exr");
    }
    output::write_json(&dir.join("frame.json"), &output::frame_report(model, params, out, device))?;
    written.push("frame.json");
    eprintln!("wrote {} in {}", written.join(", "), dir.display());
    Ok(())
}
