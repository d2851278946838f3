//! `cargo bench`: the default scene at 800x600 and 1024x768, the original shading, then
//! Radiance Scaling and Geometry-based Shading at kernels 3, 5 and 7 (Blinn-Phong, one
//! light: the paper's Table 1 sweep on one model), each rendered for N frames after W
//! warm-up frames, printing each pass's median, p5 and p95 GPU milliseconds.
//!
//! Environment: GBSHADE_BENCH_FRAMES (default 30), GBSHADE_BENCH_WARMUP (default 5),
//! GBSHADE_DEVICE (a device name substring; default: the preferred device).

use gbshade::params::{RenderParams, Technique};
use gbshade::scene::{self, builtin};
use gbshade::{GpuOptions, Renderer, RunOptions};

fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() -> Result<(), gbshade::Error> {
    let frames = env_u32("GBSHADE_BENCH_FRAMES", 30).max(1);
    let warmup = env_u32("GBSHADE_BENCH_WARMUP", 5);
    let model = format!("builtin:{}", builtin::DEFAULT);
    let mesh = scene::load_model(&model)?;
    let options = GpuOptions { device: std::env::var("GBSHADE_DEVICE").ok(), validation: false };
    let mut renderer = Renderer::new(&options)?;
    let gpu_mesh = renderer.upload(&mesh)?;
    println!(
        "{model}: {} triangles on {}; {frames} frames after {warmup} warm-up frames",
        mesh.triangle_count(),
        renderer.device_name()
    );
    let mut configs = vec![("original".to_string(), Technique::None, 3)];
    for kernel in [3, 5, 7] {
        configs.push((format!("RS k={kernel}"), Technique::Rs, kernel));
        configs.push((format!("GBS k={kernel}"), Technique::Gbs, kernel));
    }
    for (width, height) in [(800, 600), (1024, 768)] {
        for (label, technique, kernel) in &configs {
            let (technique, kernel) = (*technique, *kernel);
            let mut params = RenderParams { width, height, technique, ..Default::default() };
            params.enhancement.kernel = kernel;
            let out = renderer.render(&gpu_mesh, &params, &RunOptions { warmup, frames, read_buffers: false })?;
            println!("\n{width}x{height}, {label}:");
            print!("{}", out.timings.table());
        }
    }
    Ok(())
}
