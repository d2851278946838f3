//! `gbshade diff` (two PNGs by FLIP: figures, heat map, exit code by bound) and `gbshade
//! check` (a manifest of renders against references: the repository's own figures'
//! manifest, regressions, --bless, manifest errors).

use crate::common;

use common::{assert_exit, gbshade, stderr};
use std::path::Path;

/// A 120x80 grey image with a 20x20 white square whose left edge is at `x`.
fn square_at(path: &Path, x: u32) {
    let image = image::RgbaImage::from_fn(120, 80, |i, j| {
        if (x..x + 20).contains(&i) && (20..40).contains(&j) {
            image::Rgba([240, 240, 240, 255])
        } else {
            image::Rgba([60, 60, 60, 255])
        }
    });
    image.save(path).unwrap();
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

/// Identical images give 0 everywhere and exit 0, even under bounds of 0; a square moved by
/// 4 pixels gives a heat map whose error lies where it moved (around columns 20 to 44 and
/// rows 20 to 40) and is the zero colour far from it; a bound it exceeds exits 3 with the
/// bound named; images of two sizes are refused (exit 2).
///
/// Mutation run: `exceeded` ignoring --max-p99 fails here (exit 0 where 3 is expected).
/// Written to catch, not run: the heat map written from the reference compared with itself
/// (no error where the square moved), its rows and columns swapped, the size check removed
/// (nv-flip would then see mismatched buffers).
#[test]
fn diff_gives_zero_for_identical_images_and_a_heat_map_where_a_square_moved() {
    let dir = common::output_dir("cli_diff");
    let (a, b, c) = (dir.join("a.png"), dir.join("b.png"), dir.join("small.png"));
    square_at(&a, 20);
    square_at(&b, 24);
    image::RgbaImage::new(60, 40).save(&c).unwrap();
    let (p, q, s) = (a.to_str().unwrap(), b.to_str().unwrap(), c.to_str().unwrap());
    let zero_heat = dir.join("zero-heat.png");
    let same = gbshade(&[
        "diff",
        p,
        p,
        "--json",
        "--max-mean",
        "0",
        "--max-p99",
        "0",
        "--heatmap",
        zero_heat.to_str().unwrap(),
    ]);
    assert_exit(&same, 0, "");
    let figures = json(&same);
    for key in ["mean", "p50", "p95", "p99", "max", "share_above"] {
        assert_eq!(figures[key], 0.0, "{key}: {figures}");
    }
    assert_eq!(figures["max_channel_difference"], 0);

    let heat = dir.join("heat.png");
    let moved = gbshade(&["diff", p, q, "--heatmap", heat.to_str().unwrap(), "--json"]);
    assert_exit(&moved, 0, "");
    let figures = json(&moved);
    assert_eq!(figures["max_channel_difference"], 180, "{figures}");
    assert!(figures["mean"].as_f64().unwrap() > 0.0 && figures["max"].as_f64().unwrap() > 0.5, "{figures}");
    let heat = image::open(&heat).unwrap().to_rgb8();
    let zero = image::open(&zero_heat).unwrap().to_rgb8();
    assert_eq!(heat.dimensions(), (120, 80));
    let differs = |x: u32, y: u32| {
        let (h, z) = (heat.get_pixel(x, y).0, zero.get_pixel(x, y).0);
        h.iter().zip(z).map(|(a, b)| a.abs_diff(b)).max().unwrap()
    };
    // Where the square moved: its left edge columns 20..24 and right edge 40..44 changed.
    for (x, y) in [(21, 30), (22, 25), (41, 30), (42, 35)] {
        assert!(differs(x, y) > 40, "no error at ({x}, {y}) where the square moved");
    }
    // Far from it: exactly the colour of no error.
    for y in 0..80 {
        for x in 0..120 {
            if x >= 70 || y >= 65 {
                assert_eq!(differs(x, y), 0, "error at ({x}, {y}), far from the square");
            }
        }
    }

    let bounded = gbshade(&["diff", p, q, "--max-p99", "0.01"]);
    assert_exit(&bounded, 3, "FLIP p99");
    assert!(stderr(&bounded).contains("--max-p99") && !stderr(&bounded).contains("--max-mean"), "{}", stderr(&bounded));
    let sized = gbshade(&["diff", p, s]);
    assert_exit(&sized, 2, "120x80 and 60x40");
}

/// A manifest of two small renders in a fresh folder: check without references exits 3
/// saying --bless; --bless writes them; check then passes, twice (a rerun on lavapipe
/// never trips the default tolerances); with one render's kernel changed it exits 3, and
/// the printed summary, report.md and index.html name that render as regressed and the
/// other as passing.
///
/// Mutation run: check's verdict ignoring both tolerances (`exceeded(None, None)`) fails
/// here (the changed kernel exits 0). Written to catch, not run: --bless not writing the
/// references (the second check says "no reference"), the tolerance compared with `<`
/// instead of `>` (every render regressed), the report marking every row regressed (the
/// unchanged render's row must pass).
#[test]
fn check_blesses_passes_on_a_rerun_and_fails_when_a_kernel_changes() {
    let dir = common::output_dir("cli_check_bless");
    let _ = std::fs::remove_dir_all(dir.join("refs"));
    let manifest = dir.join("renders.toml");
    let write = |kernel: u32| {
        let text = format!(
            "[[render]]\nname = \"torus\"\nargs = [\"--model\", \"builtin:torus\", \"--size\", \"64x48\"]\nreference = \"refs/torus.png\"\n\n\
             [[render]]\nname = \"relief\"\nargs = [\"--size\", \"64x48\", \"--kernel\", \"{kernel}\"]\nreference = \"refs/relief.png\"\n"
        );
        std::fs::write(&manifest, text).unwrap();
    };
    write(5);
    let (m, report) = (manifest.to_str().unwrap(), dir.join("report"));
    let r = report.to_str().unwrap();
    let device = common::test_device();
    let check = |extra: &[&str]| {
        let mut args = vec!["check", m, "--report", r, "--device", &device];
        args.extend(extra);
        gbshade(&args)
    };
    assert_exit(&check(&[]), 3, "--bless");
    assert_exit(&check(&["--bless"]), 0, "blessed");
    assert!(dir.join("refs/torus.png").exists() && dir.join("refs/relief.png").exists());
    for run in 0..2 {
        let out = check(&[]);
        assert_exit(&out, 0, "wrote");
        assert!(String::from_utf8_lossy(&out.stdout).contains("2 of 2 renders pass"), "run {run}");
    }
    write(3);
    let out = check(&[]);
    assert_exit(&out, 3, "relief");
    let printed = String::from_utf8_lossy(&out.stdout);
    let line = |name: &str| printed.lines().find(|l| l.starts_with(name)).unwrap_or_default().to_string();
    assert!(line("relief").contains("REGRESSED") && line("torus").ends_with("pass"), "{printed}");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.lines().any(|l| l.starts_with("| relief | REGRESSED")), "{md}");
    assert!(md.lines().any(|l| l.starts_with("| torus | pass")), "{md}");
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    for image in ["reference/relief.png", "new/relief.png", "heat/relief.png"] {
        assert!(html.contains(&format!("src=\"{image}\"")) && report.join(image).exists(), "{image}");
    }
}

/// A manifest's mistakes are usage errors (exit 2) before anything renders: an unknown
/// key with the key it resembles, an argument render refuses, an `--out` of its own.
///
/// Mutations it is written to catch (not yet run): unknown keys accepted (the misspelt tolerance silently defaulted), and the
/// did-you-mean given the top-level names instead of a render's keys (not yet run).
#[test]
fn a_manifests_mistakes_are_usage_errors() {
    let dir = common::output_dir("cli_check_errors");
    let manifest = dir.join("bad.toml");
    for (body, expected) in [
        ("name = \"a\"\nargs = []\nreference = \"a.png\"\nmax_maen = 0.1\n", "did you mean \"max_mean\"?"),
        ("name = \"a\"\nargs = [\"--kernel\", \"4\"]\nreference = \"a.png\"\n", "render \"a\""),
        ("name = \"a\"\nargs = [\"--out\", \"x.png\"]\nreference = \"a.png\"\n", "--out"),
        ("name = \"a\"\nargs = [\"--kernal\", \"3\"]\nreference = \"a.png\"\n", "--kernel"),
    ] {
        std::fs::write(&manifest, format!("[[render]]\n{body}")).unwrap();
        let out = gbshade(&["check", manifest.to_str().unwrap(), "--report", dir.join("r").to_str().unwrap()]);
        assert_exit(&out, 2, expected);
    }
}

/// The repository's manifest (docs/figures/check.toml: the default scene and the golf
/// ball of the user study, at the figures' own sizes) passes against the committed
/// references, in one process.
///
/// Mutations it is written to catch (not yet run): a figure's render changed without its reference (the default kernel
/// 5 -> 7 in params/table.rs made "default" regress).
#[test]
fn the_repositorys_figures_pass_their_check() {
    let dir = common::output_dir("cli_check_figures");
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/figures/check.toml");
    let device = common::test_device();
    let out = gbshade(&["check", manifest, "--report", dir.to_str().unwrap(), "--device", &device]);
    assert_exit(&out, 0, "wrote");
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.contains("5 of 5 renders pass"), "{printed}");
}
