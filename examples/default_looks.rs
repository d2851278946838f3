//! How much of its range each style's default render uses (the measurement behind
//! params::default_lights): for each model, Gooch's share of covered pixels on the cool and
//! on the warm side of the mid tone, and the cartoon's share of pixels per band, at the
//! defaults (800x600, GBS), under the style's default light and under each --light given.
//!
//!   cargo run --release --example default_looks -- [--light X,Y,Z ...] [MODEL ...]
//!
//! Default models: the builtin ones but the plane (one normal: one tone, one band).

#[path = "../tests/common/looks.rs"]
mod looks;

use gbshade::params::{self, RenderParams, Style};
use gbshade::scene::{self, DirectionalLight};
use gbshade::{GpuOptions, Renderer, RunOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut lights: Vec<Option<DirectionalLight>> = vec![None];
    let mut models = Vec::new();
    let mut i = 0;
    while i < args.len() {
        if args[i] == "--light" {
            lights.push(Some(params::parse_light(&args[i + 1]).expect("--light X,Y,Z")));
            i += 2;
        } else {
            models.push(args[i].clone());
            i += 1;
        }
    }
    if models.is_empty() {
        models = ["relief", "sphere", "torus", "cylinder"].iter().map(|n| format!("builtin:{n}")).collect();
    }
    let mut renderer = Renderer::new(&GpuOptions::default()).expect("a Vulkan device");
    let run = RunOptions { read_buffers: true, ..Default::default() };
    println!("| model | light | Gooch: cool side, warm side | toon: bands, darkest first |");
    println!("|---|---|---|---|");
    for model in &models {
        let mesh = scene::load_model(model).expect("model");
        let gpu_mesh = renderer.upload(&mesh).expect("upload");
        for light in &lights {
            let with = |style: Style| {
                let mut p = RenderParams::default();
                p.style.style = style;
                p.lights = light.iter().copied().collect();
                p
            };
            let gooch = with(Style::Gooch);
            let out = renderer.render(&gpu_mesh, &gooch, &run).expect("render");
            let (cool, warm) = looks::gooch_sides(&out, &gooch);
            let toon = with(Style::Toon);
            let out = renderer.render(&gpu_mesh, &toon, &run).expect("render");
            let bands: Vec<String> =
                looks::toon_bands(&out, &toon).iter().map(|b| format!("{:.1}", 100.0 * b)).collect();
            let name = match light {
                None => "default".to_string(),
                Some(l) => format!("{:.2},{:.2},{:.2}", l.direction[0], l.direction[1], l.direction[2]),
            };
            println!(
                "| {} | {name} | {:.1} %, {:.1} % | {} % |",
                model.rsplit('/').next().unwrap(),
                100.0 * cool,
                100.0 * warm,
                bands.join(", ")
            );
        }
    }
}
