//! What a simplified mesh changes in the image, against the triangles it keeps: for one
//! model and size, the mesh as loaded and meshoptimizer's collapses stopped at several
//! triangle counts (auto's error bound, the normals weighed at several tolerances), each
//! compared by lod_check::image_diff (k's sign flips, the colour within 2/255) under GBS
//! and under technique none (the shading normals alone). The measurements behind
//! docs/performance.md's level-of-detail note.
//!
//!   cargo run --example lod_probe -- MODEL WxH

use gbshade::lod_check::image_diff;
use gbshade::params::{RenderParams, Technique};
use gbshade::scene::{self, lod};
use gbshade::{GpuOptions, Renderer, RunOptions};

/// The share of the pixels covered in either whose colour is within 2/255 (technique none
/// has no curvature to compare).
fn colour_within(a: &gbshade::RenderOutput, b: &gbshade::RenderOutput) -> f64 {
    let (ga, gb) = (a.normal_depth.as_ref().unwrap(), b.normal_depth.as_ref().unwrap());
    let (mut n, mut close) = (0usize, 0usize);
    for p in 0..a.color.len() / 4 {
        if ga[4 * p + 3] > 0.0 || gb[4 * p + 3] > 0.0 {
            n += 1;
            close += (0..3).all(|c| a.color[4 * p + c].abs_diff(b.color[4 * p + c]) <= 2) as usize;
        }
    }
    close as f64 / n.max(1) as f64
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model = args.first().map(String::as_str).unwrap_or("models/dragon.glb");
    let (w, h) = args
        .get(1)
        .and_then(|s| s.split_once('x'))
        .map(|(a, b)| (a.parse().unwrap(), b.parse().unwrap()))
        .unwrap_or((800, 600));
    let mesh = scene::load_model(model).expect("load");
    let mut renderer = Renderer::new(&GpuOptions::from_env(None)).expect("renderer");
    let run = RunOptions { warmup: 0, frames: 1, read_buffers: true, stats: false };
    let gbs = RenderParams { width: w, height: h, ..Default::default() };
    let none = RenderParams { technique: Technique::None, ..gbs.clone() };
    let full = renderer.upload(&mesh).unwrap();
    let (ref_gbs, ref_none) =
        (renderer.render(&full, &gbs, &run).unwrap(), renderer.render(&full, &none, &run).unwrap());
    drop(full);
    let pixel = gbs.lod_view().pixel_size(&mesh.bounds());
    let n = mesh.triangle_count();
    println!("{model} {w}x{h}: {n} triangles, 1 px = {pixel:.3e}");
    // The image's own sampling floor: the full mesh with the camera moved a quarter pixel
    // sideways (at the bounding sphere's centre) against the full mesh.
    let bounds = mesh.bounds();
    let camera = scene::Camera::framing(&bounds, &gbs.camera, w, h);
    let centre_depth = -(camera.view * glam::Vec3::from(bounds.center).extend(1.0)).z;
    let shift = 0.25 * camera.pixel_size(centre_depth, h) / bounds.radius;
    let moved = |p: &RenderParams| {
        let mut p = p.clone();
        p.camera.pan = [shift, 0.0];
        p
    };
    let full = renderer.upload(&mesh).unwrap();
    let (a, b) =
        (renderer.render(&full, &moved(&gbs), &run).unwrap(), renderer.render(&full, &moved(&none), &run).unwrap());
    drop(full);
    let dg = image_diff(&ref_gbs, &a).unwrap();
    println!(
        "full mesh moved 1/4 px: flips {:.3} %, colour within (gbs) {:.2} %, (none) {:.2} %, coverage mismatch {:.3} %",
        dg.sign_flips * 100.0,
        dg.colour_within * 100.0,
        colour_within(&ref_none, &b) * 100.0,
        dg.coverage_mismatch * 100.0
    );
    println!("tolerance  kept  kept%  flips%  colour%(gbs)  colour%(none)  coverage-mismatch%");
    for tolerance in [0.002f32, 0.0005] {
        for fraction in [0.0, 0.5, 0.8, 0.9, 0.95] {
            let target = (fraction * n as f64) as usize;
            let s = lod::simplify_weighted(&mesh, Some(target.max(1)), Some(0.5 * pixel), tolerance);
            let gpu = renderer.upload(&s.mesh).unwrap();
            let (a, b) = (renderer.render(&gpu, &gbs, &run).unwrap(), renderer.render(&gpu, &none, &run).unwrap());
            let (dg, dn) = (image_diff(&ref_gbs, &a).unwrap(), colour_within(&ref_none, &b));
            let t = s.mesh.triangle_count();
            println!(
                "{tolerance:9} {t:6} {:5.1} {:7.3} {:12.2} {:14.2} {:8.3}",
                100.0 * t as f64 / n as f64,
                dg.sign_flips * 100.0,
                dg.colour_within * 100.0,
                dn * 100.0,
                dg.coverage_mismatch * 100.0
            );
        }
    }
}
