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

/// Fails if a flag outside the parameter table goes unwarned where it does nothing:
/// --light under a buffer view, --frame-ms without an animation (as --fov under ortho,
/// a table row, always warned).
#[test]
fn hand_written_flags_without_effect_warn_as_the_tables_do() {
    let cases: &[(&[&str], &str)] = &[
        (&["--camera", "ortho", "--fov", "30"], "--fov"),
        (&["--style", "curvature", "--light", "0,0,1"], "--light"),
        (&["--frame-ms", "50"], "--frame-ms"),
        (&["--turntable", "2", "--frame-ms", "50"], "--frame-ms"),
    ];
    for (flags, flag) in cases {
        assert_eq!(warned(&render_tiny("hand_written", flags)), set(&[flag]), "{flags:?}");
    }
    let out = render_tiny("light_view", &["--style", "curvature", "--light", "0,0,1"]);
    assert!(
        stderr(&out).contains("--light has no effect: --style curvature is a view of a buffer"),
        "{}",
        stderr(&out)
    );
    // Where they are read, nothing is said.
    assert_eq!(warned(&render_tiny("lit", &["--style", "toon", "--light", "0,0,1"])), set(&[]));
    let gif = common::output_dir("cli_options").join("spin.gif");
    let out =
        gbshade(&["render", "--size", "8x8", "--turntable", "2", "--frame-ms", "50", "--out", gif.to_str().unwrap()]);
    assert_eq!(warned(&out), set(&[]));
}

/// Fails if a usage error from the argument parser keeps clap's bare "error:" (README says
/// every error starts "gbshade: error:"), or if its exit code changes from 2.
#[test]
fn every_usage_error_speaks_in_one_voice() {
    let cases: &[&[&str]] = &[
        &["render", "--kernal", "3"],
        &["render", "--kernel", "4"],
        &["render", "--style", "cartoon"],
        &["render", "--size", "0x600"],
        &["render", "--size", "-800x600"],
        &["renderr"],
        &["compare", "--columns", "0"],
        &["batch"],
    ];
    for args in cases {
        let out = gbshade(args);
        assert_exit(&out, 2, "gbshade: error: ");
        assert!(stderr(&out).starts_with("gbshade: error: "), "{args:?}: {}", stderr(&out));
    }
}

/// Fails if `--size -800x600` is read as an unknown flag "-8" (clap's "unexpected
/// argument '-8'", whose tip would make -8 a model) instead of --size's value.
#[test]
fn a_negative_size_names_the_flag_and_the_value() {
    for args in [["render", "--size", "-800x600"], ["render", "--size", "800x-600"]] {
        let out = gbshade(&args);
        assert_exit(&out, 2, "for '--size <WxH>'");
        assert!(stderr(&out).contains(args[2]) && stderr(&out).contains("allowed: 1 to 16384"), "{}", stderr(&out));
        assert!(!stderr(&out).contains("unexpected argument"), "{}", stderr(&out));
    }
}

/// Fails if `-h` goes back to paragraphs (135 lines, 27 over 160 characters) or loses the
/// short flags -o, -s, -m; fails if `--help` loses the paragraphs `-h` leaves out; fails if
/// --size leaves the camera's heading or --tile the output's.
#[test]
fn short_help_fits_a_screen_and_long_help_keeps_the_paragraphs() {
    let short = String::from_utf8(gbshade(&["render", "-h"]).stdout).unwrap();
    let long = String::from_utf8(gbshade(&["render", "--help"]).stdout).unwrap();
    let widest = short.lines().map(|l| l.chars().count()).max().unwrap();
    assert!(widest <= 160, "a -h line of {widest} characters:\n{short}");
    assert!(short.lines().count() * 2 < long.lines().count(), "-h is not shorter than --help");
    for flag in ["-o, --out", "-s, --size", "-m, --model", "-q, --quiet"] {
        assert!(short.contains(flag), "no {flag} in -h:\n{short}");
    }
    // The paragraph of --dump, cut from -h, in --help.
    assert!(long.contains("sharpen_difference.exr") && !short.contains("sharpen_difference.exr"));
    let heading_of = |flag: &str| {
        let at = long.find(flag).unwrap_or_else(|| panic!("no {flag}"));
        long[..at].lines().filter(|l| l.ends_with(':') && !l.starts_with(' ')).last().unwrap().to_string()
    };
    assert_eq!(heading_of("--size <WxH>"), "Camera:");
    assert_eq!(heading_of("--tile <WxH>"), "Output:");
    // -s, -o and -m work.
    let png = common::output_dir("cli_options").join("short.png");
    let out = gbshade(&["render", "-s", "8x6", "-m", "builtin:torus", "-o", png.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(image::open(&png).unwrap().width(), 8);
}

/// Fails if the help and the program disagree: a built-in missing from --model's list
/// (golf-ball was), --dump naming three EXRs where five are written, --max-gpu-memory
/// saying it refuses where render tiles, --technique's summary leaving out a technique.
#[test]
fn help_says_what_runs() {
    let long = String::from_utf8(gbshade(&["render", "--help"]).stdout).unwrap();
    let models = String::from_utf8(gbshade(&["models"]).stdout).unwrap();
    for name in ["relief", "sphere", "torus", "cylinder", "plane", "golf-ball"] {
        assert!(long.contains(&format!("{name}")), "--help does not name builtin {name}");
        assert!(models.lines().any(|l| l.starts_with(&format!("builtin:{name} "))), "gbshade models: {models}");
    }
    for exr in ["normal.exr", "enhanced_normal.exr", "blurred_normal.exr", "sharpen_difference.exr", "curvature.exr"] {
        assert!(long.contains(exr), "--dump does not name {exr}");
    }
    assert!(long.contains("renders in tiles that fit"), "--max-gpu-memory");
    for technique in ["gbs", "none", "normal", "rs", "light-warping", "exaggerated", "unsharp-radiance", "gradient"] {
        assert!(long.contains(&format!("- {technique}:")), "--technique's values lack {technique}");
    }
}

/// Fails if compare refuses the positional model that render and view take.
#[test]
fn compare_takes_the_model_as_render_does() {
    let png = common::output_dir("cli_options").join("compare-positional.png");
    let out = gbshade(&[
        "compare",
        "builtin:torus",
        "--size",
        "16x12",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--variant",
        "a: --technique none",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("builtin:torus on "), "the tile shows the model given");
    let out = gbshade(&["compare", "builtin:torus", "--model", "builtin:sphere"]);
    assert_exit(&out, 2, "2 models given; compare renders one");
}

/// An ASCII STL of a box `w` x `d` x `h` (x, y, z), centred: a Z-up file's tall block.
fn box_stl(w: f32, d: f32, h: f32) -> String {
    let c = |i: u32| {
        [
            if i & 1 == 0 { -w / 2.0 } else { w / 2.0 },
            if i & 2 == 0 { -d / 2.0 } else { d / 2.0 },
            if i & 4 == 0 { -h / 2.0 } else { h / 2.0 },
        ]
    };
    // Each face's corners counter-clockwise from outside, as two triangles.
    let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut text = String::from("solid box\n");
    for f in faces {
        for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            text += "facet normal 0 0 0\nouter loop\n";
            for v in t {
                let [x, y, z] = c(v);
                text += &format!("vertex {x} {y} {z}\n");
            }
            text += "endloop\nendfacet\n";
        }
    }
    text + "endsolid box\n"
}

/// The covered pixels' bounding box (width, height) of a transparent-background PNG.
fn covered_extent(png: &std::path::Path) -> (u32, u32) {
    let image = image::open(png).unwrap().to_rgba8();
    let covered: Vec<(u32, u32)> =
        image.enumerate_pixels().filter(|(_, _, p)| p.0[3] > 0).map(|(x, y, _)| (x, y)).collect();
    let (xs, ys): (Vec<u32>, Vec<u32>) = covered.into_iter().unzip();
    (xs.iter().max().unwrap() - xs.iter().min().unwrap() + 1, ys.iter().max().unwrap() - ys.iter().min().unwrap() + 1)
}

/// Fails if --up does not stand a Z-up file upright (a 1 x 1 x 3 block along z is seen end
/// on without it), or if -z, a value starting with a dash, is taken for a flag.
#[test]
fn up_z_stands_a_z_up_stl_upright() {
    let dir = common::output_dir("cli_options/up");
    let stl = dir.join("tower.stl");
    std::fs::write(&stl, box_stl(1.0, 1.0, 3.0)).unwrap();
    let extent = |up: &str| {
        let png = dir.join(format!("tower{up}.png"));
        let out = gbshade(&[
            "render",
            stl.to_str().unwrap(),
            "--camera",
            "ortho",
            "--size",
            "96x96",
            "--background",
            "0,0,0,0",
            "--up",
            up,
            "--out",
            png.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "--up {up}: {}", stderr(&out));
        covered_extent(&png)
    };
    let (w, h) = extent("y");
    assert!((w as f32 / h as f32 - 1.0).abs() < 0.1, "as the file is, the block is seen end on: {w}x{h}");
    for up in ["z", "-z"] {
        let (w, h) = extent(up);
        assert!(h as f32 > 2.5 * w as f32, "--up {up}: the block stands {w}x{h}");
    }
    let (w, h) = extent("x");
    assert!((w as f32 / h as f32 - 1.0).abs() < 0.1, "--up x: x up, the block still end on: {w}x{h}");
}
