//! The command line: exit codes, messages, outputs. Every render here runs with
//! GBSHADE_VALIDATION=1, and the CLI exits 1 on any validation message.

use crate::common;

use common::{assert_exit, stderr};

use common::gbshade;

use std::process::Command;

#[test]
fn render_writes_png_dump_and_timings() {
    let dir = common::output_dir("cli_render");
    let png = dir.join("out.png");
    let dump = dir.join("dump");
    let _ = std::fs::remove_dir_all(&dump);
    let device = common::test_device();
    let out = gbshade(&[
        "render",
        "--size",
        "96x64",
        "--out",
        png.to_str().unwrap(),
        "--dump",
        dump.to_str().unwrap(),
        "--timings",
        "--device",
        &device,
        "--frames",
        "3",
        "--warmup",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    for pass in ["gbuffer", "curvature_h", "curvature_v+shade", "frame"] {
        assert!(stdout.lines().any(|l| l.starts_with(pass)), "no {pass} line in:\n{stdout}");
    }
    let image = image::open(&png).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (96, 64));
    let exr = image::open(dump.join("normal.exr")).unwrap().to_rgba32f();
    assert_eq!(exr.dimensions(), (96, 64));
    // Centre pixel: the default model faces the camera there (n_z > 0, depth > 0).
    let centre = exr.get_pixel(48, 32).0;
    assert!(centre[2] > 0.0 && centre[3] > 0.0, "centre texel {centre:?}");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dump.join("frame.json")).unwrap()).unwrap();
    assert_eq!(json["image"]["width"], 96);
    assert!(json["device"].as_str().unwrap().to_lowercase().contains(&device.to_lowercase()));
    assert_eq!(json["timings_ms"]["frames"], 3);
    assert_eq!(json["timings_ms"]["passes"][0][0], "gbuffer");
    assert!(json["camera"]["view"].is_array() && json["params"]["material"]["shininess"].is_number());
    assert!(json["camera"]["view_units_per_pixel"].is_null(), "perspective has no pixel size");
    // No temporary files left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dump)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn gbs_dump_writes_enhanced_normals_and_curvature() {
    let dir = common::output_dir("cli_gbs_dump");
    let out = gbshade(&[
        "render",
        "--size",
        "80x60",
        "--kernel",
        "7",
        "--normal-mode",
        "sharpen",
        "--sharpen",
        "0.5",
        "--out",
        dir.join("g.png").to_str().unwrap(),
        "--dump",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let enhanced = image::open(dir.join("enhanced_normal.exr")).unwrap().to_rgba32f();
    let curvature = image::open(dir.join("curvature.exr")).unwrap().to_rgba32f();
    assert_eq!(curvature.dimensions(), (80, 60));
    let c = curvature.get_pixel(40, 30).0;
    assert!((-1.0..=1.0).contains(&c[0]) && c[1] <= c[2] && (0.0..=1.0).contains(&c[3]), "curvature texel {c:?}");
    assert!(enhanced.get_pixel(40, 30).0[3] > 0.0);
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("frame.json")).unwrap()).unwrap();
    assert_eq!(json["params"]["enhancement"]["kernel"], 7);
    assert_eq!(json["params"]["enhancement"]["normal_mode"], "sharpen");
    assert_eq!(json["passes_run"]["curvature"], true);
    let passes: Vec<&str> =
        json["timings_ms"]["passes"].as_array().unwrap().iter().map(|p| p[0].as_str().unwrap()).collect();
    assert_eq!(passes, ["gbuffer", "blur_h", "blur_v+enhance", "curvature_h", "curvature_v+shade"]);
}

#[test]
fn every_style_and_technique_renders_under_validation() {
    let dir = common::output_dir("cli_styles");
    for style in ["phong", "toon", "gooch", "normals", "enhanced-normals", "curvature", "depth"] {
        for technique in ["none", "normal", "rs", "gbs"] {
            let png = dir.join(format!("{style}-{technique}.png"));
            // The first style at the default --lod auto, so that its check renders every
            // technique under validation too (technique none has no curvature to compare);
            // the others draw the mesh as loaded, which is all this loop tests.
            let lod = if style == "phong" { "auto" } else { "off" };
            let out = gbshade(&[
                "render",
                "--size",
                "48x36",
                "--lod",
                lod,
                "--style",
                style,
                "--technique",
                technique,
                "--out",
                png.to_str().unwrap(),
            ]);
            assert_eq!(out.status.code(), Some(0), "{style} / {technique}: {}", stderr(&out));
        }
    }
    // Radiance Scaling with MeshLab's softened slope.
    let png = dir.join("rs-soft.png");
    let out = gbshade(&[
        "render",
        "--size",
        "48x36",
        "--technique",
        "rs",
        "--estimator",
        "rs",
        "--rs-gamma",
        "4",
        "--rs-alpha",
        "0.3",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // The toon variant that scales before quantizing, and two lights.
    let png = dir.join("toon-scale-first.png");
    let out = gbshade(&[
        "render",
        "--size",
        "48x36",
        "--style",
        "toon",
        "--toon-order",
        "scale-first",
        "--light",
        "1,1,1",
        "--light",
        "-1,0,1",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn compare_writes_a_montage_and_its_timings() {
    let dir = common::output_dir("cli_compare");
    let png = dir.join("cmp.png");
    let out = gbshade(&[
        "compare",
        "--size",
        "64x48",
        "--out",
        png.to_str().unwrap(),
        "--variant",
        "a: --technique none",
        "--variant",
        "b: --style curvature --kernel 3",
        "--variant",
        "c: --style gooch",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let montage = image::open(&png).unwrap().to_rgba8();
    assert!(montage.width() > 3 * 64 && montage.height() > 48);
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("cmp.json")).unwrap()).unwrap();
    let variants = json["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 3);
    assert_eq!(variants[1]["params"]["style"]["style"], "curvature");
    assert_eq!(variants[1]["params"]["enhancement"]["kernel"], 3);
    assert_eq!(variants[0]["params"]["technique"], "none");
    assert!(variants[2]["timings_ms"]["frame"]["median"].as_f64().unwrap() > 0.0);
    // The level of detail drawn, checked against every variant's view (auto by default;
    // caught: the record left out, or the check run for the first variant alone).
    assert_eq!(json["lod"]["lod"], "auto", "{}", json["lod"]);
    assert_eq!(json["lod"]["triangles_before"], 307_200);
    assert_eq!(json["triangles"], json["lod"]["triangles_after"]);
    if let Some(check) = json["lod"]["check"].as_object() {
        assert_eq!(check["views"], 3, "{check:?}");
    }
    // stdout: one block per variant, in order, headed by its label and size, listing the
    // passes that variant ran (the original technique skips the enhancement passes; the
    // curvature view and Gooch under GBS run all five).
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    let all = ["gbuffer", "blur_h", "blur_v+enhance", "curvature_h", "curvature_v+shade"];
    let expected: [(&str, &[&str]); 3] = [("a", &["gbuffer", "shade"]), ("b", &all), ("c", &all)];
    let mut at = 0;
    for (label, passes) in expected {
        let header = format!("{label}: 64x48");
        let found = lines[at..].iter().position(|l| *l == header);
        let start = at + found.unwrap_or_else(|| panic!("no line {header:?} after line {at} of:\n{stdout}")) + 1;
        assert_eq!(lines.iter().filter(|l| **l == header).count(), 1, "{header:?} more than once:\n{stdout}");
        let end = lines[start..].iter().position(|l| l.starts_with("frame ")).map(|e| start + e);
        let end = end.unwrap_or_else(|| panic!("no frame line after {header:?}:\n{stdout}"));
        // The table's header line, then one line per pass.
        let names: Vec<&str> = lines[start + 1..end].iter().map(|l| l.split_whitespace().next().unwrap()).collect();
        assert_eq!(names, passes, "variant {label}'s passes in:\n{stdout}");
        at = end;
    }
}

#[test]
fn compare_warms_every_variant_before_timing_any_whatever_their_order() {
    // A variant's first render builds its pipelines; compare renders every variant once,
    // untimed, first, so no timed render builds one, whichever variant comes first.
    let dir = common::output_dir("cli_compare_warm");
    let variants = ["plain: --technique none", "gbs: --technique gbs --kernel 7", "rs: --technique rs --kernel 3"];
    for (name, order) in [("forward", [0, 1, 2]), ("backward", [2, 1, 0])] {
        let png = dir.join(format!("{name}.png"));
        let mut args =
            vec!["compare", "--size", "32x24", "--frames", "1", "--warmup", "0", "--out", png.to_str().unwrap()];
        for k in order {
            args.extend(["--variant", variants[k]]);
        }
        args.push("-q");
        let out = gbshade(&args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert_eq!(String::from_utf8_lossy(&out.stdout), "", "-q silences the timing tables too");
        assert_eq!(stderr(&out), "", "-q: no progress, no wrote line");
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(png.with_extension("json")).unwrap()).unwrap();
        let made: Vec<(String, u64)> = json["variants"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| (v["label"].as_str().unwrap().to_string(), v["pipelines_made_while_timed"].as_u64().unwrap()))
            .collect();
        assert!(made.iter().all(|(_, n)| *n == 0), "{name}: a timed render built pipelines: {made:?}");
        assert_eq!(made.len(), 3);
    }
}

#[test]
fn ortho_dump_records_the_pixel_size() {
    let dir = common::output_dir("cli_ortho");
    let out = gbshade(&[
        "render",
        "--model",
        "builtin:torus",
        "--camera",
        "ortho",
        "--size",
        "64x64",
        "--yaw",
        "-30",
        "--pitch",
        "20",
        "--light",
        "0,0,1",
        "--light",
        "1,1,0.5",
        "--out",
        dir.join("t.png").to_str().unwrap(),
        "--dump",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("frame.json")).unwrap()).unwrap();
    assert!(json["camera"]["view_units_per_pixel"].as_f64().unwrap() > 0.0);
    assert_eq!(json["params"]["lights"].as_array().unwrap().len(), 2);
}

#[test]
fn usage_errors_exit_2_and_say_what_is_allowed() {
    assert_exit(&gbshade(&["render", "--size", "0x10"]), 2, "allowed: 1 to");
    assert_exit(&gbshade(&["render", "--size", "banana"]), 2, "WIDTHxHEIGHT");
    assert_exit(&gbshade(&["render", "--zoom", "NaN"]), 2, "not a finite number");
    assert_exit(&gbshade(&["render", "--zoom", "1000"]), 2, "from 0.01 to 100");
    assert_exit(&gbshade(&["render", "--pitch", "95"]), 2, "from -89 to 89");
    assert_exit(&gbshade(&["render", "--camera", "fisheye"]), 2, "perspective");
    assert_exit(&gbshade(&["render", "--light", "0,0,0"]), 2, "no direction");
    assert_exit(&gbshade(&["render", "--model", "builtin:nope"]), 2, "builtin:sphere");
    assert_exit(&gbshade(&["render", "--model", "mesh.3ds"]), 2, ".gltf, .glb, .obj, .ply or .stl");
    assert_exit(&gbshade(&["render", "--out", "picture.jpg"]), 2, ".png");
    let lights: Vec<&str> = std::iter::repeat_n(["--light", "0,0,1"], 9).flatten().collect();
    assert_exit(&gbshade(&[&["render"], lights.as_slice()].concat()), 2, "allowed: 1 to 8");
    assert_exit(&gbshade(&["frobnicate"]), 2, "unrecognized subcommand");
    assert_exit(&gbshade(&["render", "--kernel", "4"]), 2, "odd size from 3 to 15");
    assert_exit(&gbshade(&["render", "--kernel", "17"]), 2, "odd size from 3 to 15");
    assert_exit(&gbshade(&["render", "--sigma", "0"]), 2, "from 0.3 to 16");
    assert_exit(&gbshade(&["render", "--sharpen", "inf"]), 2, "not a finite number");
    assert_exit(&gbshade(&["render", "--diffuse-alpha", "0"]), 2, "--diffuse-alpha is 0");
    assert_exit(&gbshade(&["render", "--toon-levels", "0"]), 2, "allowed: 1 to 64");
    assert_exit(&gbshade(&["render", "--style", "watercolour"]), 2, "phong");
    assert_exit(&gbshade(&["render", "--technique", "magic"]), 2, "gbs");
    assert_exit(&gbshade(&["render", "--normal-mode", "blur"]), 2, "sharpen");
    assert_exit(&gbshade(&["render", "--rs-alpha", "1"]), 2, "from 0.01 to 0.99");
    assert_exit(&gbshade(&["render", "--depth-aware-blur", "maybe"]), 2, "true");
    assert_exit(&gbshade(&["render", "--estimator", "guess"]), 2, "shape-operator");
    assert_exit(&gbshade(&["compare", "--variant", "no colon"]), 2, "LABEL: FLAGS");
    assert_exit(&gbshade(&["compare", "--variant", "x: --kernel 8"]), 2, "odd size");
    assert_exit(&gbshade(&["compare", "--variant", "x: --bogus"]), 2, "--bogus");
}

#[test]
fn other_failures_exit_1_with_a_message() {
    assert_exit(&gbshade(&["render", "--model", "does/not/exist.glb"]), 1, "does/not/exist.glb");
    assert_exit(&gbshade(&["render", "--device", "no-such-gpu"]), 1, "no Vulkan device matches");
    // An unwritable output folder fails before any GPU work.
    assert_exit(&gbshade(&["render", "--out", "/proc/gbshade/x.png"]), 1, "/proc/gbshade");
}

#[test]
fn without_a_driver_the_message_says_how_to_install_one() {
    let out = Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(["render", "--out", common::output_dir("cli_nodriver").join("x.png").to_str().unwrap()])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert_exit(&out, 1, "mesa-vulkan-drivers");
}

#[test]
fn devices_lists_the_test_device_and_help_explains_options() {
    let out = gbshade(&["devices"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout).to_lowercase();
    assert!(text.contains(&common::test_device().to_lowercase()) && text.contains("usable"), "{text}");
    let help = gbshade(&["render", "--help"]);
    assert_eq!(help.status.code(), Some(0), "{}", stderr(&help));
    let help = String::from_utf8_lossy(&help.stdout);
    for flag in [
        "--model",
        "--size",
        "--camera",
        "--light",
        "--out",
        "--dump",
        "--timings",
        "--yaw",
        "--pitch",
        "--zoom",
        "--device",
    ] {
        assert!(help.contains(flag), "--help lacks {flag}");
    }
    // The help states the defaults of params.rs, the one place they live.
    let defaults = gbshade::params::Enhancement::default();
    for (flag, default) in [
        ("--kernel <R>", defaults.kernel.to_string()),
        ("--sigma <SIGMA>", defaults.sigma.to_string()),
        ("--curvature-scale <CURVATURE_SCALE>", defaults.curvature_scale.to_string()),
        ("--sharpen <LAMBDA_N>", defaults.sharpen.to_string()),
        ("--nz-min <NZ_MIN>", defaults.nz_min.to_string()),
        ("--depth-threshold <DEPTH_THRESHOLD>", defaults.depth_threshold.to_string()),
        ("--depth-aware-blur <BOOL>", defaults.depth_aware_blur.to_string()),
    ] {
        let entry =
            help.split(&format!("      {flag}\n")).nth(1).unwrap_or_else(|| panic!("no {flag} entry in:\n{help}"));
        let entry = entry.split("\n\n").next().unwrap();
        assert!(
            entry.contains(&format!("[default: {default}]")),
            "{flag}: {entry:?} does not give the default {default}"
        );
    }
}

/// docs/frame.md's frame listing ("GBS at the defaults") is what `--print-frame` prints at the
/// defaults, line for line: a pass, image or barrier added to the frame without the
/// listing following fails here (the blend estimator's mesh_curvature attachment once did).
#[test]
fn the_documented_frame_listing_is_what_print_frame_prints() {
    let dir = common::output_dir("cli_print_frame");
    let png = dir.join("frame.png");
    let device = common::test_device();
    let out =
        gbshade(&["render", "--size", "64x48", "--print-frame", "--out", png.to_str().unwrap(), "--device", &device]);
    assert_exit(&out, 0, "wrote ");
    let printed = String::from_utf8(out.stdout).unwrap();
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/frame.md")).unwrap();
    let start = page.find("GBS at the defaults").expect("docs/frame.md's frame listing");
    let block = &page[start..];
    let block = &block[block.find("```text\n").unwrap() + "```text\n".len()..];
    let block = &block[..block.find("```").unwrap()];
    let listed: Vec<&str> = block.lines().filter(|l| !l.trim().is_empty()).collect();
    let printed: Vec<&str> = printed.lines().filter(|l| !l.trim().is_empty() && !l.starts_with("wrote ")).collect();
    assert_eq!(listed, printed, "docs/frame.md's frame listing differs from --print-frame's");
    // Fails if the barriers before pass 1 lose their label (13 bare barrier lines opened the listing).
    assert!(printed[0].contains("before pass 1") && printed[1].trim_start().starts_with("barrier"), "{printed:#?}");
}

/// compare measures its variants in interleaved rounds: compare.json gives every median a
/// 95 % interval, every variant after the first its frame against the first's from the
/// pairs, the rounds' stop reason and the run's conditions; --precision that the frames
/// cannot reach stops at --max-seconds and says which figures were short.
///
/// Caught: `ratio_to_first` for the first variant too (it would read 1 against itself),
/// the interval not serialized with the timings, the stop reason not recorded (tried each).
#[test]
fn compare_reports_intervals_ratios_and_conditions() {
    let dir = common::output_dir("cli_compare_intervals");
    let png = dir.join("pair.png");
    let args = [
        "compare",
        "--size",
        "48x36",
        "--frames",
        "6",
        "--precision",
        "0.1",
        "--max-seconds",
        "1",
        "--variant",
        "RS: --technique rs",
        "--variant",
        "GBS: --technique gbs",
        "--out",
        png.to_str().unwrap(),
    ];
    let out = gbshade(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(png.with_extension("json")).unwrap()).unwrap();
    let variants = json["variants"].as_array().unwrap();
    for v in variants {
        let frame = &v["timings_ms"]["frame"];
        let (lo, hi, median) =
            (frame["ci95"][0].as_f64().unwrap(), frame["ci95"][1].as_f64().unwrap(), frame["median"].as_f64().unwrap());
        assert!(lo <= median && median <= hi, "{frame}");
        assert!(v["timings_ms"]["passes"][0][1]["ci95"].is_array(), "{v}");
    }
    assert!(variants[0]["ratio_to_first"].is_null());
    let ratio = &variants[1]["ratio_to_first"];
    let estimate = ratio["estimate"].as_f64().unwrap();
    assert!(
        ratio["ci95"][0].as_f64().unwrap() <= estimate && estimate <= ratio["ci95"][1].as_f64().unwrap(),
        "{ratio}"
    );
    assert!(ratio["resolved"].is_boolean(), "{ratio}");
    let measurement = &json["measurement"];
    assert_eq!(measurement["stop"]["reason"], "limit", "{measurement}");
    assert!(!measurement["stop"]["short"].as_array().unwrap().is_empty(), "{measurement}");
    assert!(json["conditions"]["cpus"].as_u64().unwrap() >= 1 && json["conditions"]["load_after"].is_array());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("frame against \"RS\": "), "{stdout}");
    assert!(stdout.contains("precision ±0.1 % not reached"), "{stdout}");
    assert!(stdout.contains("conditions: load "), "{stdout}");
    // Out of range: a usage error before any GPU work.
    let bad = gbshade(&["compare", "--precision", "0", "--out", png.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("0.1 to 50"), "{}", stderr(&bad));
}
