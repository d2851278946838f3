//! `gbshade bench`: the paper's Table 1 sweep (`--table1`), the cost-growth sweeps with
//! their charts (`--growth`), full or reduced (`--quick`), and the level-of-detail sweep
//! (`--lod`), written into one folder. Table 1 and growth measure the models as loaded
//! (their triangle counts are what they measure); `--lod` measures the simplification.

use clap::Args;
use gbshade::bench::conditions::Conditions;
use gbshade::bench::{growth, lod, models, peer, table1};
use gbshade::{output, Error, GpuOptions, Renderer};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// The paper's Table 1: the models x 800x600, 1024x768 x kernel 3, 5, 7 x RS, GBS, and
    /// the original shading per model and size; writes table1.json, table1.csv, table1.md.
    #[arg(long)]
    pub table1: bool,
    /// Cost growth against triangle count, pixel count and kernel size, and the per-pass
    /// breakdown of each Table 1 cell (from this run's --table1 or DIR/table1.json):
    /// CSV, PNG and SVG.
    #[arg(long)]
    pub growth: bool,
    /// Level of detail: the relief, dragon, bunny, armadillo, elephant and the Table 1
    /// stand-ins (or --model) at 800x600 and 1024x768, each as loaded, under --lod auto and
    /// at 75, 50 and 25 % of the triangles, the cells of a model and size timed in one
    /// interleaved run: triangles kept, G-buffer and frame GPU ms with the G-buffer's
    /// speed-up over off, FLIP and k's sign flips against the full mesh beside what a
    /// quarter-pixel camera move changes (the bound); writes lod.csv, lod.json, lod.md,
    /// lod.png and lod.svg.
    #[arg(long)]
    pub lod: bool,
    /// The viewer's frame rate against render's, in one run at 800x600 (needs a display;
    /// under xvfb-run without one): the viewer's window (present included, fifo) for
    /// --warmup then --frames frames, then render of the same state --frames times back
    /// to back (recorded and waited, nothing copied to the host); prints both and the
    /// ratio, writes viewer.csv. The model: the first --model, or builtin:relief.
    #[arg(long)]
    pub viewer: bool,
    /// With --viewer: the viewer's panel shown (on, the default: the case, the
    /// panel and its live timing drawn every frame) or hidden.
    #[arg(long, value_name = "on|off", default_value = "on", value_parser = super::view::on_off,
        action = clap::ArgAction::Set, requires = "viewer")]
    pub panel: bool,
    /// A reduced sweep: the real elephant only, both sizes, kernels 3 and 7 (growth: the
    /// elephant at five levels of detail, five sizes, kernels 3, 7, 11, 15).
    #[arg(long)]
    pub quick: bool,
    /// Output folder (created with its missing parents).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Frames measured per cell (with --table1: rounds, each cell of a model and size once a
    /// round, interleaved).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub frames: u32,
    /// Frames rendered before measuring, per cell.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(0..=100000))]
    pub warmup: u32,
    /// A model to sweep instead of the Table 1 models (.glb, .gltf or builtin:NAME);
    /// repeat for more. For --growth the first gives the levels of detail and the second
    /// (or the first) the pixel and kernel sweeps.
    #[arg(long, value_name = "PATH")]
    pub model: Vec<String>,
    /// Use the first Vulkan device whose name contains this (see `gbshade devices`).
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
    /// With --table1: how long each model and size's interleaved cells are measured.
    #[command(flatten)]
    pub measure: super::args::MeasureArgs,
    /// The pass layout of every Table 1 cell (see `render --help`). [default: the render default]
    #[arg(long, value_enum)]
    pub passes: Option<gbshade::params::PassLayout>,
    /// With --table1: the techniques of each kernel's cells, comma-separated [default:
    /// rs,gbs, the paper's]; any other adds its column beside them (FPS, and the ratio to
    /// GBS's), e.g. rs,gbs,exaggerated,light-warping,unsharp-radiance,gradient.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST", requires = "table1")]
    pub techniques: Vec<gbshade::params::Technique>,
    /// With --table1: also run the numpy + OpenCV peer (tools/peer-opencv) on the G-buffer
    /// of each model's GBS k=5 cell at each size, and compare it with gbshade's passes after
    /// the G-buffer (table1.md's last section). Needs python3; its first run installs numpy
    /// and OpenCV from PyPI into target/peer-venv. Adds k=5 to the sweep if missing.
    #[arg(long)]
    pub peer: bool,
    /// The peer's command (run as COMMAND GBUFFER.exr --runs N --warmup W --out PNG).
    #[arg(long, value_name = "COMMAND", requires = "peer")]
    pub peer_command: Option<PathBuf>,
    /// With --table1: count each cell's passes with pipeline statistics queries (as
    /// render --stats), written as each pass's `counters` in table1.json and as counter
    /// columns in table1.csv.
    #[arg(long, requires = "table1")]
    pub stats: bool,
}

/// Runs the sweeps asked for; with `quiet` (`gbshade -q bench`), no progress bar and no
/// line of what is being done or was written (warnings and errors still print).
pub fn run(args: BenchArgs, quiet: bool) -> Result<(), Error> {
    let say = |line: &str| {
        if !quiet {
            gbshade::error::eprint_line(line);
        }
    };
    if !args.table1 && !args.growth && !args.lod && !args.viewer {
        return Err(Error::usage("bench: choose --table1, --growth, --lod, --viewer, or several"));
    }
    if args.viewer {
        let model = args.model.first().map(String::as_str).unwrap_or("builtin:relief");
        super::view::bench::run(model, args.device.clone(), args.frames, args.warmup, args.panel, &args.out)?;
        if !args.table1 && !args.growth && !args.lod {
            return Ok(());
        }
    }
    if args.peer && !args.table1 {
        return Err(Error::usage("bench: --peer compares with the Table 1 cells: add --table1"));
    }
    let (frames, warmup) = (args.frames, args.warmup);
    let overrides: Option<Vec<models::ModelSpec>> =
        (!args.model.is_empty()).then(|| args.model.iter().map(|p| models::spec_for_path(p)).collect());

    let table1_sweep = args.table1.then(|| {
        let models = overrides.clone().unwrap_or_else(|| {
            if args.quick {
                let (label, path) = models::QUICK_MODEL;
                vec![models::ModelSpec { label: label.into(), path: path.into() }]
            } else {
                models::default_models()
            }
        });
        let mut sweep = if args.quick {
            table1::Sweep::quick(models, frames, warmup)
        } else {
            table1::Sweep::full(models, frames, warmup)
        };
        if let Some(passes) = args.passes {
            sweep.passes = passes;
        }
        sweep.quiet = quiet;
        sweep.settings = args.measure.settings(warmup, frames);
        if !args.techniques.is_empty() {
            sweep.techniques = args.techniques.clone();
        }
        if args.peer && !sweep.kernels.contains(&peer::PEER_KERNEL) {
            say(&format!("--peer: adding k={} (the peer's kernel) to the sweep", peer::PEER_KERNEL));
            sweep.kernels.push(peer::PEER_KERNEL);
            sweep.kernels.sort();
        }
        sweep
    });
    let growth_sweep = args.growth.then(|| {
        let mut sweep = if args.quick {
            growth::GrowthSweep::quick(overrides.as_deref(), frames, warmup)
        } else {
            growth::GrowthSweep::full(overrides.as_deref(), frames, warmup)
        };
        sweep.settings = args.measure.settings(warmup, frames);
        sweep.quiet = quiet;
        sweep
    });
    let lod_sweep = args.lod.then(|| lod::LodSweep { quiet, ..lod::LodSweep::new(overrides.clone(), frames, warmup) });
    // Everything that can fail without the GPU fails first.
    if let Some(s) = &lod_sweep {
        models::check_models(&s.models)?;
    }
    if let Some(s) = &table1_sweep {
        models::check_models(&s.models)?;
    }
    if let Some(s) = &growth_sweep {
        models::check_models(&[s.lod_model.clone(), s.model.clone()])?;
    }
    output::prepare_dir(&args.out)?;

    let mut renderer = Renderer::new(&GpuOptions::from_env(args.device.clone()))?;
    say(&format!(
        "gbshade bench on {} ({}): {frames} frames after {warmup} warm-up frames per cell",
        renderer.device_name(),
        renderer.gpu().properties.driver
    ));
    let started = Instant::now();
    let mut table1_records = None;
    let mut table1_sweep = table1_sweep;
    if let Some(sweep) = table1_sweep.as_mut() {
        sweep.run.stats = super::args::stats_on(&renderer, args.stats);
    }
    if let Some(sweep) = &table1_sweep {
        say(&format!("table1: {} cells ({} model(s))", sweep.cell_count(), sweep.models.len()));
        let t = Instant::now();
        let (records, conditions) = table1::run(&mut renderer, sweep)?;
        for c in &conditions {
            for w in &c.warnings {
                super::args::warn(w);
            }
        }
        let mut peers = Vec::new();
        if args.peer {
            let command = args.peer_command.clone().unwrap_or_else(peer::default_command);
            match peer::run(&mut renderer, &sweep.peer_cells(), &command, &args.out)? {
                peer::PeerOutcome::Ran(records) => peers = records,
                peer::PeerOutcome::Unavailable(why) => super::args::warn(&format!(
                    "the peer could not run, so table1.md has no peer section and table1.json no \
                     peer records: {why}"
                )),
            }
        }
        let mut note = String::from(if args.quick { "Quick sweep (--quick): a reduced set of cells." } else { "" });
        if args.peer && peers.is_empty() {
            note += " --peer was given but the peer could not run (see the bench's stderr).";
        }
        for path in table1::write(&args.out, &records, &conditions, note.trim(), &peers)? {
            say(&format!("wrote {}", path.display()));
        }
        say(&format!("table1: {:.1} s", t.elapsed().as_secs_f64()));
        table1_records = Some(records);
    }
    if let Some(sweep) = &growth_sweep {
        say(&format!("growth: {} cells", sweep.cell_count()));
        let t = Instant::now();
        let results = growth::run(&mut renderer, sweep)?;
        let saved = args.out.join("table1.json");
        let earlier = match &table1_records {
            Some(_) => None,
            None if saved.is_file() => Some(growth::read_table1(&saved)?),
            None => {
                super::args::warn(&format!(
                    "no Table 1 records for the per-pass chart: run with --table1 too, or first `gbshade bench --table1 --out {}`",
                    args.out.display()
                ));
                None
            }
        };
        for path in growth::write(&args.out, &results, table1_records.as_deref().or(earlier.as_deref()))? {
            say(&format!("wrote {}", path.display()));
        }
        say(&format!("growth: {:.1} s", t.elapsed().as_secs_f64()));
    }
    if let Some(sweep) = &lod_sweep {
        say(&format!("lod: up to {} cells", sweep.cell_count()));
        let t = Instant::now();
        let began = Conditions::begin(renderer.gpu());
        let records = lod::run(&mut renderer, sweep)?;
        let conditions = began.end(t.elapsed().as_secs_f64(), None);
        for path in lod::write(&args.out, &records, &conditions, &sweep.run)? {
            say(&format!("wrote {}", path.display()));
        }
        say(&format!("lod: {:.1} s", t.elapsed().as_secs_f64()));
    }
    say(&format!("bench: {:.1} s in all", started.elapsed().as_secs_f64()));
    renderer.check_validation()
}
