//! `gbshade accuracy`: every curvature estimator against the analytic scenes' ground
//! truth, with the GPU time of its passes; CSV, JSON, a markdown summary and charts.

use super::progress::Progress;
use super::stdout;
use clap::Args;
use gbshade::accuracy::{charts, report, scans, sweep};
use gbshade::{Error, GpuOptions, Renderer};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct AccuracyArgs {
    /// Output folder (created with its missing parents).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The reduced sweep: 320x240 only, fewer views, noise levels and fields of view
    /// (under half a minute on lavapipe; the full sweep takes about 4).
    #[arg(long)]
    pub quick: bool,
    /// Instead of the analytic sweep: the real scans (tools/fetch-models) against the
    /// mesh's own curvature, the sign agreement per estimator by n_z and by distance to
    /// the silhouette (scans.md, scans.csv, scans.json).
    #[arg(long)]
    pub scans: bool,
    /// With --scans: the models, LABEL=PATH each (default: dragon, armadillo, elephant).
    #[arg(long = "scan", value_name = "LABEL=PATH")]
    pub scan: Vec<String>,
    /// With --scans: also write each scan as DIR/LABEL-curvature.ply, its per-vertex
    /// k1 + k2 as `quality` (MeshLab colours by it; tools/check-mesh-curvature compares it
    /// with libigl's).
    #[arg(long)]
    pub ply: bool,
    /// Use the first Vulkan device whose name contains this (see `gbshade devices`).
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
}

pub fn run(args: AccuracyArgs, quiet: bool) -> Result<(), Error> {
    gbshade::output::prepare_dir(&args.out)?;
    if args.scans {
        return run_scans(&args, quiet);
    }
    let started = Instant::now();
    let plan = sweep::Plan::new(args.quick);
    let mut renderer = Renderer::new(&GpuOptions::from_env(args.device.clone()))?;
    let progress = Progress::new(plan.jobs.len() as u64, quiet);
    let (rows, costs) = sweep::run(&mut renderer, &plan, steps(&progress))?;
    progress.step();
    progress.finish();
    renderer.check_validation()?;
    let info = report::RunInfo {
        device: renderer.device_name().to_string(),
        quick: args.quick,
        seconds: started.elapsed().as_secs_f64(),
        margin: plan.margin,
        costs,
    };
    let mut written = report::write(&args.out, &rows, &info)?;
    written.extend(charts::all(&args.out, &rows)?);
    for path in written {
        progress.note(&format!("wrote {}", path.display()));
    }
    Ok(())
}

/// `--scans`: the real scans' sign agreement, 800x600 orthographic, kernel 5.
fn run_scans(args: &AccuracyArgs, quiet: bool) -> Result<(), Error> {
    let scans: Vec<(String, String)> = if args.scan.is_empty() {
        scans::SCANS.iter().map(|&(l, p)| (l.to_string(), p.to_string())).collect()
    } else {
        args.scan
            .iter()
            .map(|s| match s.split_once('=') {
                Some((l, p)) if !l.is_empty() && !p.is_empty() => Ok((l.to_string(), p.to_string())),
                _ => Err(Error::usage(format!("--scan {s:?}: expected LABEL=PATH"))),
            })
            .collect::<Result<_, _>>()?
    };
    let mut renderer = Renderer::new(&GpuOptions::from_env(args.device.clone()))?;
    let progress = Progress::new((scans.len() * (gbshade::params::Estimator::ALL.len() + 1)) as u64, quiet);
    let export = args.ply.then_some(args.out.as_path());
    let rows = scans::run(&mut renderer, &scans, (800, 600, 5), export, steps(&progress))?;
    progress.step();
    progress.finish();
    renderer.check_validation()?;
    let table = scans::markdown(&rows);
    let files = [
        ("scans.md", format!("# Real scans: sign of k1 + k2 against the mesh's own curvature\n\n800x600, orthographic, kernel 5, normal mode smooth; share of pixels with the right sign (pixels counted), where |truth| is in the upper half.\n\n{table}")),
        ("scans.csv", scans::csv(&rows)),
        ("scans.json", serde_json::to_string_pretty(&rows).map_err(|e| Error::usage(e.to_string()))?),
    ];
    let mut written = Vec::new();
    for (name, text) in files {
        let path = args.out.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
        written.push(path);
    }
    written.extend(charts::scans(&args.out, &rows)?);
    for path in written {
        progress.note(&format!("wrote {}", path.display()));
    }
    if !quiet {
        stdout::print(&table);
    }
    Ok(())
}

/// The callback a sweep calls with what it starts: each call after the first ends a step.
fn steps(progress: &Progress) -> impl FnMut(&str) + '_ {
    let mut first = true;
    move |what| {
        if !first {
            progress.step();
        }
        first = false;
        progress.doing(what);
    }
}
