//! Command-line options: negative numbers reach validation, and flags that the chosen
//! technique, mode or style does not read are warned about. Every render runs with
//! GBSHADE_VALIDATION=1.

mod common;

use common::gbshade;
use std::collections::BTreeSet;
use std::process::Output;

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn assert_exit(out: &Output, code: i32, message: &str) {
    assert_eq!(out.status.code(), Some(code), "stderr: {}", stderr(out));
    assert!(stderr(out).contains(message), "expected {message:?} in stderr: {}", stderr(out));
}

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
        "--rs-soften",
        "true",
    ];
    assert_eq!(
        warned(&render_tiny("none", &none)),
        set(&["--kernel", "--curvature-scale", "--nz-min", "--depth-threshold", "--rs-alpha", "--rs-soften"])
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
