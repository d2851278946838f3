//! The `gbshade` command line: parse arguments, call the library, map errors to exit
//! codes (0 success, 2 usage error, 1 any other failure).

mod cli;

use clap::{CommandFactory, Parser, Subcommand};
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
    /// Render one scene with several techniques or parameter sets into a labelled montage.
    Compare(cli::compare::CompareArgs),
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

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(e.exit_code() as u8);
        }
    };
    let result = match cli.command {
        Command::Render(args) => cli::render::command(args, cli.quiet),
        Command::Compare(args) => cli::compare::run(args, cli.quiet),
        Command::Batch(args) => cli::batch::command(args, cli.quiet),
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
