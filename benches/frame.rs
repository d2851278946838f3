//! `cargo bench`: the quick Table 1 sweep (`gbshade bench --table1 --quick`: the real
//! elephant at 800x600 and 1024x768, the original shading, Radiance Scaling and
//! Geometry-based Shading at kernels 3 and 7, Blinn-Phong, one light), then prints its
//! table1.md: our FPS beside the paper's. Without the fetched models (tools/fetch-models)
//! it says so and sweeps the builtin relief model instead, so it runs on a fresh clone.
//!
//! Environment: GBSHADE_BENCH_FRAMES (default 30), GBSHADE_BENCH_WARMUP (default 5),
//! GBSHADE_DEVICE (a device name substring; default: the preferred device),
//! GBSHADE_BENCH_OUT (a folder to keep table1.json, .csv and .md in; default: none kept).

use gbshade::bench::models::{self, ModelSpec};
use gbshade::bench::table1::{self, Sweep};
use gbshade::scene::builtin;
use gbshade::{GpuOptions, Renderer};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() -> Result<(), gbshade::Error> {
    // `cargo bench` runs from the package root; the models are relative to it.
    let frames = env_u32("GBSHADE_BENCH_FRAMES", 30).max(1);
    let warmup = env_u32("GBSHADE_BENCH_WARMUP", 5);
    let (label, path) = models::QUICK_MODEL;
    let (model, note) = if Path::new(path).is_file() {
        (ModelSpec { label: label.into(), path: path.into() }, String::new())
    } else {
        let fallback = format!("builtin:{}", builtin::DEFAULT);
        let note = format!(
            "{path} is missing (run tools/fetch-models): this run sweeps {fallback} instead, which is not a Table 1 model."
        );
        eprintln!("{note}");
        (models::spec_for_path(&fallback), note)
    };
    let options = GpuOptions { device: std::env::var("GBSHADE_DEVICE").ok(), ..GpuOptions::default() };
    let mut renderer = Renderer::new(&options)?;
    let sweep = Sweep::quick(vec![model], frames, warmup);
    eprintln!(
        "quick Table 1 sweep on {}: {} cells, {frames} frames after {warmup} warm-up frames each",
        renderer.device_name(),
        sweep.cell_count()
    );
    let started = Instant::now();
    let (records, conditions) = table1::run(&mut renderer, &sweep)?;
    let note = format!("`cargo bench` (the quick sweep). {note}");
    println!("{}", table1::markdown(&records, note.trim()));
    eprintln!("quick sweep: {:.1} s", started.elapsed().as_secs_f64());
    if let Ok(dir) = std::env::var("GBSHADE_BENCH_OUT") {
        let dir = PathBuf::from(dir);
        gbshade::output::prepare_dir(&dir)?;
        for written in table1::write(&dir, &records, &conditions, note.trim(), &[])? {
            eprintln!("wrote {}", written.display());
        }
    }
    Ok(())
}
