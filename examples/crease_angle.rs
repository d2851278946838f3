//! How the crease angle (scene::normals, `--crease-angle`) changes renders of scanned
//! models loaded without their normals: each model's positions and triangles as loaded,
//! its normals recomputed and split at each angle, rendered with the defaults (800x600,
//! GBS, blend), against the unsplit normals (180). Prints, per model and angle, the
//! vertices added by the split and the share of pixels whose colour differs by more than
//! 1/255 in any channel (the default must keep that at 0.5 % or less).
//!
//!   cargo run --release --example crease_angle -- [MODEL.glb ...]

use gbshade::params::RenderParams;
use gbshade::scene::{self, normals, Mesh};
use gbshade::{GpuOptions, Renderer, RunOptions};

fn main() {
    let mut models: Vec<String> = std::env::args().skip(1).collect();
    if models.is_empty() {
        models = ["dragon", "bunny", "armadillo"].iter().map(|m| format!("models/{m}.glb")).collect();
    }
    let angles = [10.0f32, 20.0, 30.0, 40.0, 50.0, 60.0, 75.0, 89.0];
    let mut renderer = Renderer::new(&GpuOptions::from_env(None)).expect("a Vulkan device");
    let params = RenderParams::default();
    let run = RunOptions::default();
    println!("{:<28} {:>6} {:>9} {:>11} {:>10}", "model", "angle", "vertices", "+vertices", "px > 1/255");
    for model in &models {
        let loaded = scene::load_model(model).expect("model");
        let with = |angle: f32| -> Mesh {
            let (positions, normals, indices) = normals::split_at_crease(&loaded.positions, &loaded.indices, angle);
            Mesh { positions, normals, indices, origin: loaded.origin }
        };
        let draw = |renderer: &mut Renderer, mesh: &Mesh| {
            let gpu = renderer.upload(mesh).expect("upload");
            renderer.render(&gpu, &params, &run).expect("render").color
        };
        let smooth = with(180.0);
        let reference = draw(&mut renderer, &smooth);
        for &angle in &angles {
            let mesh = with(angle);
            let color = draw(&mut renderer, &mesh);
            let pixels = reference.len() / 4;
            let differ = reference
                .chunks_exact(4)
                .zip(color.chunks_exact(4))
                .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 1))
                .count();
            println!(
                "{model:<28} {angle:>6} {:>9} {:>11} {:>9.3}%",
                mesh.positions.len(),
                mesh.positions.len() - smooth.positions.len(),
                100.0 * differ as f64 / pixels as f64
            );
        }
    }
}
