//! `cargo bench`: the default scene at 800x600 (and 1024x768), rendered for N frames after
//! W warm-up frames, printing each pass's median, p5 and p95 GPU milliseconds. The paper's
//! Table 1 sweep grows from this.
//!
//! Environment: GBSHADE_BENCH_FRAMES (default 50), GBSHADE_BENCH_WARMUP (default 5),
//! GBSHADE_DEVICE (a device name substring; default: the preferred device).

use gbshade::params::RenderParams;
use gbshade::scene::{self, builtin};
use gbshade::{GpuOptions, Renderer, RunOptions};

fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() -> Result<(), gbshade::Error> {
    let frames = env_u32("GBSHADE_BENCH_FRAMES", 50).max(1);
    let warmup = env_u32("GBSHADE_BENCH_WARMUP", 5);
    let model = format!("builtin:{}", builtin::DEFAULT);
    let mesh = scene::load_model(&model)?;
    let mut renderer = Renderer::new(&GpuOptions {
        device: std::env::var("GBSHADE_DEVICE").ok(),
        validation: false,
    })?;
    let gpu_mesh = renderer.upload(&mesh)?;
    println!(
        "{model}: {} triangles on {}",
        mesh.triangle_count(),
        renderer.device_name()
    );
    for (width, height) in [(800, 600), (1024, 768)] {
        let params = RenderParams {
            width,
            height,
            ..Default::default()
        };
        let out = renderer.render(
            &gpu_mesh,
            &params,
            &RunOptions {
                warmup,
                frames,
                read_normal_depth: false,
            },
        )?;
        println!("\n{width}x{height}, {warmup} warm-up frames:");
        print!("{}", out.timings.table());
    }
    Ok(())
}
