//! `gbshade accuracy`: every curvature estimator against the analytic scenes' ground
//! truth, with the GPU time of its passes; CSV, JSON, a markdown summary and charts.

use super::progress::Progress;
use clap::Args;
use gbshade::accuracy::{charts, report, sweep};
use gbshade::{Error, GpuOptions, Renderer};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct AccuracyArgs {
    /// Output folder (created if missing; its parent must exist).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The reduced sweep: 320x240 only, fewer views, noise levels and fields of view
    /// (about a minute on lavapipe).
    #[arg(long)]
    pub quick: bool,
    /// Use the first Vulkan device whose name contains this (see `gbshade devices`).
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
}

pub fn run(args: AccuracyArgs, quiet: bool) -> Result<(), Error> {
    if !args.out.is_dir() {
        std::fs::create_dir(&args.out).map_err(|e| Error::io(&args.out, e))?;
    }
    let started = Instant::now();
    let plan = sweep::Plan::new(args.quick);
    let mut renderer = Renderer::new(&GpuOptions::from_env(args.device.clone()))?;
    let progress = Progress::new(plan.jobs.len() as u64, quiet);
    let mut first = true;
    let (rows, costs) = sweep::run(&mut renderer, &plan, |what| {
        if !first {
            progress.step();
        }
        first = false;
        progress.doing(what);
    })?;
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
