//! Command-line options: negative numbers reach validation. Every render runs with
//! GBSHADE_VALIDATION=1.

mod common;

use common::gbshade;
use std::process::Output;

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn assert_exit(out: &Output, code: i32, message: &str) {
    assert_eq!(out.status.code(), Some(code), "stderr: {}", stderr(out));
    assert!(stderr(out).contains(message), "expected {message:?} in stderr: {}", stderr(out));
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
