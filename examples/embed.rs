//! gbshade as a library: load a mesh, render it with chosen parameters, and read back the
//! image, the float buffers and the per-pass GPU timings.
//!
//! `cargo run --example embed -- [MODEL] [OUT.png]` (default: builtin:torus, embed.png);
//! MODEL is anything `gbshade render --model` takes (.gltf, .glb, .obj, .ply, .stl, builtin:NAME).

use gbshade::params::{NormalMode, RenderParams, Style, Technique};
use gbshade::{output, scene, GpuOptions, Renderer, RunOptions};
use std::path::Path;

fn main() -> Result<(), gbshade::Error> {
    let mut args = std::env::args().skip(1);
    let model = args.next().unwrap_or_else(|| "builtin:torus".into());
    let out = args.next().unwrap_or_else(|| "embed.png".into());

    // Loading validates the mesh: nothing that reaches the GPU can read out of bounds.
    let mesh = scene::load_model(&model)?;
    // GBSHADE_VALIDATION=1 turns on the validation layer, as for the command line.
    let mut renderer = Renderer::new(&GpuOptions::from_env(None))?;
    let gpu_mesh = renderer.upload(&mesh)?;

    // Every parameter starts at the command line's default (params/table.rs).
    let mut params = RenderParams { width: 320, height: 240, ..Default::default() };
    params.technique = Technique::Gbs;
    params.style.style = Style::Phong;
    params.enhancement.normal_mode = NormalMode::Sharpen;
    params.enhancement.kernel = 7;
    params.camera.yaw = 30.0;
    // The same checks as the command line's, with the same messages.
    params.validate()?;

    // read_buffers: also read back the G-buffer, n' and the curvature (RGBA32F each).
    let run = RunOptions { warmup: 1, frames: 3, read_buffers: true, stats: false };
    let frame = renderer.render(&gpu_mesh, &params, &run)?;

    // The image: RGBA8, sRGB-encoded, rows top to bottom.
    output::write_png(Path::new(&out), frame.width, frame.height, &frame.color)?;

    // The float buffers: curvature holds (k, k_u, k_v, w) per pixel, k < 0 convex.
    let curvature = frame.curvature.as_deref().expect("GBS runs the curvature pass");
    let k: Vec<f32> = curvature.chunks_exact(4).map(|texel| texel[0]).collect();
    let convex = k.iter().filter(|&&k| k < -0.05).count();
    let concave = k.iter().filter(|&&k| k > 0.05).count();
    let normals = frame.normal_depth.as_deref().expect("read_buffers reads the G-buffer");
    let covered = normals.chunks_exact(4).filter(|texel| texel[3] > 0.0).count();

    println!("{model}: {} triangles on {}", mesh.triangle_count(), renderer.device_name());
    println!(
        "wrote {out}: {}x{}, {covered} pixels covered, {convex} convex, {concave} concave",
        frame.width, frame.height
    );
    // The per-pass GPU timings: median, p5 and p95 over the measured frames.
    for (pass, stats) in &frame.timings.passes {
        println!("  {pass:<16} {:8.3} ms", stats.median);
    }
    println!("  {:<16} {:8.3} ms", "frame", frame.timings.frame.median);
    renderer.check_validation()
}
