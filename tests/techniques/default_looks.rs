//! Each style's default render uses its range (issue 19): Gooch's tone lies on both sides
//! of the mid tone, a quarter of the covered pixels or more on each, and every one of the
//! cartoon's bands is on screen; explicit lights still replace the style's default. On the
//! builtin sphere at the defaults (the scans are not in CI; examples/default_looks.rs
//! measures those).

use crate::common;

use common::looks;
use gbshade::params::{default_lights, RenderParams, Style};
use gbshade::scene::{self, DirectionalLight};
use gbshade::RunOptions;
use glam::Vec3;

#[test]
fn default_lights_use_each_styles_range_and_given_lights_win() {
    let mut renderer = common::renderer();
    let mesh = scene::load_model("builtin:sphere").unwrap();
    let gpu_mesh = renderer.upload(&mesh).unwrap();
    let run = RunOptions { read_buffers: true, ..Default::default() };
    let at_defaults = |style: Style| {
        let mut p = RenderParams::default();
        p.style.style = style;
        p
    };

    // Gooch: measured 31.8 % cool, 68.2 % warm at the default (under the paper's frontal
    // key light: 0.2 % cool).
    let gooch = at_defaults(Style::Gooch);
    let out = renderer.render(&gpu_mesh, &gooch, &run).unwrap();
    let (cool, warm) = looks::gooch_sides(&out, &gooch);
    assert!(
        cool >= 0.25 && warm >= 0.25,
        "Gooch at its default light: {:.1} % cool, {:.1} % warm",
        100.0 * cool,
        100.0 * warm
    );

    // The cartoon: measured 6.1, 12.6, 22.3, 35.0, 24.0 % (a frontal light, 0,0,1, leaves
    // the darkest band to a rim of under 2 %).
    let toon = at_defaults(Style::Toon);
    let out = renderer.render(&gpu_mesh, &toon, &run).unwrap();
    let bands = looks::toon_bands(&out, &toon);
    assert_eq!(bands.len(), toon.style.toon_levels as usize + 1);
    assert!(bands.iter().all(|&b| b >= 0.02), "toon bands at the default light (darkest first): {bands:?}");

    // A given light replaces the style's default: a frontal one puts Gooch back on the
    // warm side.
    let mut frontal = gooch.clone();
    frontal.lights = vec![DirectionalLight::white(Vec3::new(-0.4, 0.6, 1.0))];
    let out = renderer.render(&gpu_mesh, &frontal, &run).unwrap();
    let (cool, _) = looks::gooch_sides(&out, &frontal);
    assert!(cool < 0.05, "an explicit frontal light: {:.1} % cool", 100.0 * cool);
    drop(gpu_mesh);
    common::finish(renderer);
}

#[test]
fn the_cli_keeps_explicit_lights_and_frame_json_names_the_lights_drawn_with() {
    let dir = common::output_dir("default_looks_cli");
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["render", "-q", "--size", "32x24", "--style", "gooch", "--device"];
        let device = common::test_device();
        args.push(&device);
        let out_png = dir.join("g.png");
        args.extend(["--out", out_png.to_str().unwrap(), "--dump", dir.to_str().unwrap()]);
        args.extend(extra);
        let out = common::gbshade(&args);
        assert_eq!(out.status.code(), Some(0), "stderr: {}", common::stderr(&out));
        serde_json::from_slice(&std::fs::read(dir.join("frame.json")).unwrap()).unwrap()
    };
    let direction = |v: &serde_json::Value| -> Vec<f64> {
        v["params"]["lights"][0]["direction"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
    };
    let expected = default_lights(Style::Gooch)[0].direction;
    let d = direction(&json(&[]));
    assert!(d.iter().zip(expected).all(|(a, b)| (a - b as f64).abs() < 1e-6), "{d:?} against {expected:?}");
    let given = json(&["--light", "0,0,1"]);
    assert_eq!(direction(&given), vec![0.0, 0.0, 1.0]);
    assert_eq!(given["params"]["lights"].as_array().unwrap().len(), 1);
}
