//! Command-line options: negative numbers reach validation, flags that the chosen
//! technique, mode or style does not read are warned about, and lights have colours and
//! the background an alpha. Every render runs with GBSHADE_VALIDATION=1.

use crate::common;

use common::{assert_exit, stderr};

use common::{gbshade, srgb_encode};
use std::collections::BTreeSet;
use std::process::Output;

/// The flags named by the warnings on stderr, each as "FLAG" or "VARIANT: FLAG", and
/// checks that every warning is one line of the form "gbshade: warning: ... has no effect: WHY".
fn warned(out: &Output) -> BTreeSet<String> {
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(out));
    let text = stderr(out);
    text.lines()
        .filter_map(|l| l.strip_prefix("gbshade: warning: "))
        .map(|w| {
            let (what, why) = w.split_once(" has no effect").unwrap_or_else(|| panic!("warning {w:?}"));
            assert!(why.len() > 10, "warning without a reason: {w:?}");
            match what.strip_prefix("--variant ") {
                Some(v) => {
                    let (label, flag) = v.split_once(": ").unwrap();
                    format!("{}: {flag}", label.trim_matches('"'))
                }
                None => what.to_string(),
            }
        })
        .collect()
}

fn set(flags: &[&str]) -> BTreeSet<String> {
    flags.iter().map(|f| f.to_string()).collect()
}

/// A tiny render with `extra` flags (the warnings come before the GPU work, but the run
/// must still succeed).
fn render_tiny(name: &str, extra: &[&str]) -> Output {
    let png = common::output_dir("cli_options").join(format!("{name}.png"));
    let args = [&["render", "--size", "8x8", "--out", png.to_str().unwrap()], extra].concat();
    gbshade(&args)
}

#[test]
fn negative_numbers_reach_validation() {
    let cases: &[(&[&str], &str)] = &[
        (&["--kernel", "-3"], "--kernel is -3; allowed: an odd size from 3 to 15"),
        (&["--zoom", "-1"], "--zoom is -1; allowed: a number from 0.01 to 100"),
        (&["--sigma", "-1"], "--sigma is -1; allowed: a number from 0.3 to 16"),
        (&["--rs-gamma", "-2"], "--rs-gamma is -2; allowed: a number from 0 to 100"),
        (&["--sharpen", "-0.5"], "--sharpen is -0.5; allowed: a number from 0 to 20"),
        (&["--pitch", "-95"], "--pitch is -95; allowed: a number from -89 to 89"),
        (&["--toon-levels", "-2"], "--toon-levels is -2; allowed: 1 to 64"),
        (&["--max-triangles", "-1"], "--max-triangles is -1; allowed: 1 to"),
        (&["--frames", "-1"], "1..=100000"),
        (&["--ambient", "-1,0,0"], "--ambient is -1; allowed: a number from 0 to 1"),
        // A negative value, then a real flag: the flag is parsed as one (--zoom's
        // message, not "unexpected argument" or --yaw taking "--zoom" as its value).
        (&["--yaw", "-30", "--zoom", "-1"], "--zoom is -1"),
        (&["--kernel", "-3", "--timings"], "--kernel is -3"),
        // An option without its value still says so, rather than taking the next flag.
        (&["--zoom", "--timings"], "a value is required for '--zoom"),
        // Whole numbers no u32 holds name the range too.
        (&["--kernel", "99999999999"], "allowed: an odd size from 3 to 15"),
        (&["--kernel", "3.5"], "is not a whole number"),
    ];
    for (flags, message) in cases {
        let out = gbshade(&[&["render"], *flags].concat());
        assert_exit(&out, 2, message);
        assert!(!stderr(&out).contains("unexpected argument"), "{flags:?}: {}", stderr(&out));
    }
    assert_exit(&gbshade(&["compare", "--variant", "x: --kernel -3"]), 2, "--variant \"x\"");
    assert_exit(&gbshade(&["compare", "--variant", "x: --kernel -3"]), 2, "allowed: an odd size from 3 to 15");
    assert_exit(&gbshade(&["compare", "--variant", "x: --rs-gamma -2"]), 2, "--rs-gamma is -2; allowed");
    // A valid negative number renders.
    assert_eq!(render_tiny("negative_pitch", &["--pitch", "-20", "--yaw", "-30"]).status.code(), Some(0));
}

#[test]
fn flags_without_effect_warn_once_each() {
    // The default run, and flags that the run reads, warn of nothing.
    assert_eq!(warned(&render_tiny("default", &[])), set(&[]));
    let read = [
        "--sigma",
        "2",
        "--depth-aware-blur",
        "true",
        "--kernel",
        "3",
        "--depth-threshold",
        "0.1",
        "--diffuse-lambda",
        "1",
        "--normal-mode",
        "smooth",
    ];
    assert_eq!(warned(&render_tiny("read", &read)), set(&[]));

    // The normal mode is smooth, so nothing sharpens.
    assert_eq!(warned(&render_tiny("sharpen", &["--sharpen", "2"])), set(&["--sharpen"]));
    let out = render_tiny("sharpen", &["--sharpen", "2"]);
    assert!(stderr(&out).contains("gbshade: warning: --sharpen has no effect: --normal-mode is smooth"));
    // Radiance Scaling: no normal enhancement, no GBS lobes, but curvature (so --kernel is read).
    let rs = [
        "--technique",
        "rs",
        "--sigma",
        "2",
        "--depth-aware-blur",
        "false",
        "--normal-mode",
        "sharpen",
        "--diffuse-alpha",
        "0.5",
        "--specular-lambda",
        "1",
        "--kernel",
        "3",
        "--rs-gamma",
        "3",
    ];
    assert_eq!(
        warned(&render_tiny("rs", &rs)),
        set(&["--sigma", "--depth-aware-blur", "--normal-mode", "--diffuse-alpha", "--specular-lambda"])
    );
    // The original shading: no curvature pass, no blur.
    let none = [
        "--technique",
        "none",
        "--kernel",
        "3",
        "--curvature-scale",
        "4",
        "--nz-min",
        "0.1",
        "--depth-threshold",
        "0.1",
        "--rs-alpha",
        "0.3",
    ];
    assert_eq!(
        warned(&render_tiny("none", &none)),
        set(&["--kernel", "--curvature-scale", "--nz-min", "--depth-threshold", "--rs-alpha"])
    );
    // --style curvature runs the curvature pass under any technique.
    assert_eq!(
        warned(&render_tiny("curv", &["--technique", "none", "--style", "curvature", "--kernel", "3"])),
        set(&[])
    );
    // Normal enhancement reads the threshold through its depth-aware blur only.
    let normal = ["--technique", "normal", "--depth-threshold", "0.1", "--sharpen", "2", "--sigma", "2"];
    assert_eq!(warned(&render_tiny("normal", &normal)), set(&[]));
    let normal_plain_blur = ["--technique", "normal", "--depth-aware-blur", "false", "--depth-threshold", "0.1"];
    assert_eq!(warned(&render_tiny("normal_blur", &normal_plain_blur)), set(&["--depth-threshold"]));
    // Style parameters of the style not chosen.
    let gooch = ["--style", "gooch", "--toon-levels", "3", "--toon-order", "scale-first", "--gooch-alpha", "0.3"];
    assert_eq!(warned(&render_tiny("gooch", &gooch)), set(&["--toon-levels", "--toon-order"]));
    let toon = ["--style", "toon", "--toon-power", "0.5", "--gooch-cool", "0,0,0.4", "--gooch-beta", "0.2"];
    assert_eq!(warned(&render_tiny("toon", &toon)), set(&["--gooch-cool", "--gooch-beta"]));
}

#[test]
fn compare_warns_per_variant_and_of_base_flags_no_variant_reads() {
    let png = common::output_dir("cli_options").join("compare.png");
    let out = gbshade(&[
        "compare",
        "--size",
        "8x8",
        "--out",
        png.to_str().unwrap(),
        // Read by variant c only: no warning. Read by no variant: one warning.
        "--rs-gamma",
        "3",
        "--toon-power",
        "0.5",
        "--variant",
        "a: --technique none --kernel 3",
        "--variant",
        "b: --technique normal --sharpen 2",
        "--variant",
        "c: --technique rs --diffuse-lambda 1",
    ]);
    assert_eq!(warned(&out), set(&["a: --kernel", "c: --diffuse-lambda", "--toon-power"]));
    assert!(stderr(&out).contains("--toon-power has no effect in any variant"), "{}", stderr(&out));
    // The default variants, no flags: nothing to warn of.
    let out = gbshade(&["compare", "--size", "8x8", "--out", png.to_str().unwrap()]);
    assert_eq!(warned(&out), set(&[]));
}

/// The 8-bit sRGB value the target stores for a linear value.
fn srgb8(linear: f32) -> u8 {
    (srgb_encode(linear) * 255.0).round() as u8
}

fn assert_near(actual: u8, expected: u8, what: &str) {
    assert!(actual.abs_diff(expected) <= 1, "{what}: {actual}, expected {expected} (within 1)");
}

#[test]
fn transparent_background_keeps_its_colour_and_surfaces_stay_opaque() {
    let png = common::output_dir("cli_options").join("transparent.png");
    let out = gbshade(&["render", "--size", "48x36", "--background", "0.2,0.4,0.6,0", "--out", png.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let image = image::open(&png).unwrap().to_rgba8();
    let corner = image.get_pixel(0, 0).0;
    let centre = image.get_pixel(24, 18).0;
    assert_eq!(corner[3], 0, "corner {corner:?} should be transparent");
    assert_eq!(centre[3], 255, "centre {centre:?} (the model) should be opaque");
    for (c, linear) in [0.2f32, 0.4, 0.6].into_iter().enumerate() {
        assert_near(corner[c], srgb8(linear), &format!("corner channel {c}"));
    }
}

#[test]
fn a_red_light_leaves_green_and_blue_at_the_ambient_level() {
    let png = common::output_dir("cli_options").join("red.png");
    // RGB background without alpha: opaque.
    let out = gbshade(&[
        "render",
        "--size",
        "48x36",
        "--light",
        "0,0,1:1,0,0",
        "--background",
        "0,0,0",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let image = image::open(&png).unwrap().to_rgba8();
    assert_eq!(image.get_pixel(0, 0).0, [0, 0, 0, 255], "background without alpha is opaque");
    // Blinn-Phong: k_a L_a + L (k_d Theta(rho_d) + k_s Theta(rho_s)); with L = (1, 0, 0)
    // the green and blue channels are the ambient term alone, whatever the scaling does.
    let ambient = gbshade::params::Material::default().ambient;
    let centre = image.get_pixel(24, 18).0;
    assert_eq!(centre[3], 255, "centre {centre:?} should be on the model");
    assert_near(centre[1], srgb8(ambient[1]), "green");
    assert_near(centre[2], srgb8(ambient[2]), "blue");
    // The light faces the model's centre, so red is well above the ambient level.
    assert!(centre[0] > srgb8(ambient[0]) + 60, "red {}", centre[0]);
}

#[test]
fn bad_light_colours_and_backgrounds_are_usage_errors() {
    assert_exit(&gbshade(&["render", "--light", "0,0,1:1,1"]), 2, "light colour \"1,1\" is not three numbers R,G,B");
    assert_exit(
        &gbshade(&["render", "--light", "0,0,1:-1,0,0"]),
        2,
        "light colour is -1; allowed: a number from 0 to 100",
    );
    assert_exit(&gbshade(&["render", "--light", "0,0,1:101,0,0"]), 2, "allowed: a number from 0 to 100");
    assert_exit(&gbshade(&["render", "--light", "0,0,1:nan,0,0"]), 2, "\"nan\" is not a finite number");
    assert_exit(&gbshade(&["render", "--light", "0,0,0:1,1,1"]), 2, "no direction");
    assert_exit(&gbshade(&["render", "--background", "1,1"]), 2, "is not R,G,B or R,G,B,A");
    assert_exit(
        &gbshade(&["render", "--background", "0,0,0,2"]),
        2,
        "--background is 2; allowed: a number from 0 to 1",
    );
    assert_exit(&gbshade(&["render", "--background", "-0.5,0,0"]), 2, "--background is -0.5; allowed");
    assert_exit(&gbshade(&["compare", "--light", "0,0,1:1,1"]), 2, "R,G,B");
    let help = gbshade(&["render", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("--light <X,Y,Z[:R,G,B]>") && help.contains("--background <R,G,B[,A]>"), "{help}");
}

#[test]
fn supersampled_renders_keep_their_size_and_dump_the_passes_buffers() {
    let dir = common::output_dir("cli_options");
    let png = dir.join("supersampled.png");
    let dump = dir.join("supersampled-dump");
    let args = ["render", "--size", "40x30", "--supersample", "2", "--out", png.to_str().unwrap()];
    let out = gbshade(&[&args[..], &["--dump", dump.to_str().unwrap()]].concat());
    assert_exit(&out, 0, "");
    let image = image::open(&png).unwrap();
    assert_eq!((image.width(), image.height()), (40, 30), "the image keeps the requested size");
    let normal = image::open(dump.join("normal.exr")).unwrap();
    assert_eq!((normal.width(), normal.height()), (80, 60), "the float buffers are the passes' size");
    let frame: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dump.join("frame.json")).unwrap()).unwrap();
    assert_eq!(frame["buffers_size"]["width"], 80);
    assert_eq!(frame["image"]["width"], 40);
    // A scaled value out of its range is a usage error that says why.
    assert_exit(&gbshade(&["render", "--supersample", "4", "--sigma", "5"]), 2, "blurs with sigma 20 pixels");
    assert_exit(&gbshade(&["render", "--supersample", "5"]), 2, "--supersample is 5; allowed: 1 to 4");
}
