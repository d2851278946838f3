//! The `gbshade` command line: parse arguments, call the library, map errors to exit
//! codes (0 success, 2 usage error, 1 any other failure).

mod cli;

use clap::{Args, Parser, Subcommand};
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
    /// Render one scene with several techniques or parameter sets into a labelled montage.
    Compare(cli::compare::CompareArgs),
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
    /// Print each pass's GPU milliseconds and the frame's.
    #[arg(long)]
    timings: bool,
    /// Print the frame as recorded: each pass with the images it read and wrote and the
    /// barriers before it (stage / access / layout, from -> to).
    #[arg(long)]
    print_frame: bool,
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
        Command::Compare(args) => cli::compare::run(args),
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
