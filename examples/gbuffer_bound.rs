//! What bounds the G-buffer pass: experiments that change only the mesh or the image, not
//! the frame. For each model given (default: the elephant and the Armadillo stand-in):
//!   (a) the index order as loaded against meshoptimizer's vertex-cache order, and that
//!       plus overdraw and vertex-fetch order, interleaved round by round (the machine is
//!       shared, so a slow spell hits every variant), with each order's ACMR;
//!   (b) the G-buffer time against triangles at fixed pixels (levels of detail, as the
//!       growth sweep makes them), against pixels at fixed triangles (image size), and
//!       against covered pixels at fixed triangles and image size (camera zoom).
//! Technique none (G-buffer and shading only), Blinn-Phong.
//!
//!   cargo run --release --example gbuffer_bound -- [--frames N] [MODEL ...]

use gbshade::bench::growth::simplify;
use gbshade::params::{RenderParams, Technique};
use gbshade::scene::{self, Mesh};
use gbshade::{GpuOptions, Renderer, RunOptions};

fn gbuffer_ms(
    renderer: &mut Renderer,
    mesh: &gbshade::passes::GpuMesh,
    params: &RenderParams,
    frames: u32,
) -> Vec<f64> {
    let run = RunOptions { warmup: 1, frames, read_buffers: false, stats: false };
    let out = renderer.render(mesh, params, &run).expect("render");
    out.frame_times.iter().map(|f| f.passes.iter().find(|p| p.name == "gbuffer").expect("gbuffer pass").ms).collect()
}

fn covered_pixels(renderer: &mut Renderer, mesh: &gbshade::passes::GpuMesh, params: &RenderParams) -> usize {
    let out = renderer.render(mesh, params, &RunOptions { read_buffers: true, ..Default::default() }).expect("render");
    out.normal_depth.expect("read back").chunks_exact(4).filter(|t| t[3] > 0.0).count()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn acmr(mesh: &Mesh) -> f32 {
    meshopt::analyze_vertex_cache(&mesh.indices, mesh.positions.len(), 16, 0, 0).acmr
}

fn main() {
    let mut frames = 5;
    let mut models = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--frames" {
            frames = args.next().and_then(|n| n.parse().ok()).expect("--frames N");
        } else {
            models.push(a);
        }
    }
    if models.is_empty() {
        models = vec!["models/elephant.glb".into(), "models/table1-armadillo.glb".into()];
    }
    let mut renderer = Renderer::new(&GpuOptions::from_env(None)).expect("a Vulkan device");
    let base = |w, h| RenderParams { width: w, height: h, technique: Technique::None, ..Default::default() };
    for path in &models {
        let stored = scene::load_model_in_stored_order(path, &Default::default()).expect("load");
        let loaded = scene::load_model(path).expect("load"); // vertex-cache order
        let started = std::time::Instant::now();
        let _ = scene::mesh::vertex_cache_order(&stored, false);
        println!(
            "\n{path}: {} triangles, {} vertices (vertex-cache order: {:.0} ms on the CPU)",
            loaded.triangle_count(),
            loaded.positions.len(),
            started.elapsed().as_secs_f64() * 1e3
        );

        // (a) index orders.
        let variants = [
            ("stored order", stored.clone()),
            ("vertex cache (loader)", loaded.clone()),
            ("cache+overdraw+fetch", scene::mesh::vertex_cache_order(&stored, true)),
        ];
        let gpu: Vec<_> = variants.iter().map(|(_, m)| renderer.upload(m).expect("upload")).collect();
        let params = base(800, 600);
        let mut samples = vec![Vec::new(); variants.len()];
        for _round in 0..3 {
            for (i, g) in gpu.iter().enumerate() {
                samples[i].extend(gbuffer_ms(&mut renderer, g, &params, frames));
            }
        }
        println!("  (a) 800x600, {} frames per variant in 3 interleaved rounds:", 3 * frames);
        for ((name, mesh), s) in variants.iter().zip(samples) {
            println!("    {name:<22} ACMR(16) {:.3}  gbuffer median {:.2} ms", acmr(mesh), median(s));
        }
        drop(gpu);

        // (b) triangles at fixed pixels.
        println!("  (b) triangles at 800x600:");
        for fraction in [1.0, 0.5, 0.25, 0.125, 0.0625] {
            let lod = simplify(&loaded, fraction);
            let g = renderer.upload(&lod).expect("upload");
            let ms = median(gbuffer_ms(&mut renderer, &g, &params, frames));
            println!(
                "    {:>8} triangles  gbuffer {:.2} ms  {:.2} Mtri/s",
                lod.triangle_count(),
                ms,
                lod.triangle_count() as f64 / ms * 1e-3
            );
        }
        // Pixels at fixed triangles: the image size, then the zoom at 800x600.
        let g = renderer.upload(&loaded).expect("upload");
        println!("  (b) pixels at {} triangles:", loaded.triangle_count());
        for (w, h) in [(320, 240), (800, 600), (1600, 1200)] {
            let p = base(w, h);
            let covered = covered_pixels(&mut renderer, &g, &p);
            let ms = median(gbuffer_ms(&mut renderer, &g, &p, frames));
            println!("    {w}x{h}  covered {covered:>8}  gbuffer {ms:.2} ms");
        }
        for zoom in [0.1, 0.5, 1.0, 2.0] {
            let mut p = base(800, 600);
            p.camera.zoom = zoom;
            let covered = covered_pixels(&mut renderer, &g, &p);
            let ms = median(gbuffer_ms(&mut renderer, &g, &p, frames));
            println!("    800x600 zoom {zoom:<4} covered {covered:>8}  gbuffer {ms:.2} ms");
        }
    }
    renderer.check_validation().expect("no validation messages");
}
