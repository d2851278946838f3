//! The command line as scripts and shells use it: many models in one process, job files
//! (`batch`, with shards), --quiet, `devices --json`, shell completions and the man page.

use crate::common;

use common::{assert_exit, stderr};

use common::gbshade;
use std::path::Path;
use std::process::{Command, Output};

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn several_models_render_in_one_run_one_image_each() {
    let dir = common::output_dir("cli_tools/many");
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    std::fs::write(dir.join("p.obj"), obj).unwrap();
    std::fs::write(dir.join("q.obj"), obj.replace("v 1 1 0", "v 1 1 1")).unwrap();
    let images = dir.join("images");
    let _ = std::fs::remove_dir_all(&images);
    // A quoted glob is expanded by gbshade; the folder named DIR/ is made.
    let pattern = format!("{}/*.obj", dir.display());
    let out_dir = format!("{}/", images.display());
    let out = gbshade(&["render", "--size", "32x24", "--model", "builtin:torus", &pattern, "--out", &out_dir]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for name in ["torus.png", "p.png", "q.png"] {
        assert!(images.join(name).exists(), "{name}");
    }
    // Not a terminal: no progress bar, one "wrote" line per image.
    assert_eq!(stderr(&out).lines().filter(|l| l.starts_with("wrote ")).count(), 3, "{}", stderr(&out));
    // --quiet: nothing on stderr at all.
    let pattern_out = format!("{}/{{index}}-{{name}}.png", images.display());
    let out = gbshade(&["--quiet", "render", "--size", "32x24", &pattern, "--out", &pattern_out]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
    assert!(images.join("0-p.png").exists() && images.join("1-q.png").exists());
    // Errors still print under --quiet.
    let out = gbshade(&["render", "-q", "--size", "32x24", &format!("{}/none-*.obj", dir.display())]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("no file matches this pattern"), "{}", stderr(&out));
    let out = gbshade(&["render", "builtin:torus", "builtin:sphere", "--out", &format!("{}/one.png", dir.display())]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("names one file for 2 models"), "{}", stderr(&out));
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_batch_renders_every_job_and_reports_each() {
    let dir = common::output_dir("cli_tools/batch");
    for f in ["a.png", "b-000.png", "b-001.png", "c.png", "d.exr"] {
        let _ = std::fs::remove_file(dir.join(f));
    }
    let jobs = write(
        &dir,
        "jobs.toml",
        r#"
[defaults]
size = "32x24"

[[job]]
model = "builtin:sphere"
out = "a.png"
kernel = 7
technique = "rs"

[[job]]
model = "builtin:torus"
out = "b.png"
turntable = 2

[[job]]
model = "models/missing.ply"
out = "c.png"

[[job]]
model = "builtin:torus"
out = "d.exr"
style = "curvature"
"#,
    );
    let out = gbshade(&["batch", &jobs]);
    // Job 2's model is missing: that job fails as it runs, the others still render.
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("job 2: "), "{}", stderr(&out));
    assert!(stderr(&out).contains("1 of 4 jobs failed"), "{}", stderr(&out));
    for f in ["a.png", "b-000.png", "b-001.png", "d.exr"] {
        assert!(dir.join(f).exists(), "{f}: paths are taken from the job file's folder");
    }
    assert!(!dir.join("c.png").exists());
    let summary = stdout(&out);
    let line = |job: &str| summary.lines().find(|l| l.trim_start().starts_with(job)).unwrap_or_default().to_string();
    assert!(line("0 ").contains("ok") && line("0 ").contains("a.png"), "{summary}");
    assert!(line("1 ").contains("ok") && line("1 ").contains("(+1 more)"), "{summary}");
    assert!(line("2 ").contains("failed") && line("2 ").contains("missing.ply"), "{summary}");
    assert!(summary.contains("3 ok, 1 failed, of 4 jobs in the file"), "{summary}");

    // Shard 1/2: jobs 1 and 3 only.
    let out = gbshade(&["batch", "--shard", "1/2", &jobs]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let summary = stdout(&out);
    let jobs_run: Vec<&str> = summary.lines().skip(1).filter_map(|l| l.split_whitespace().next()).collect();
    assert_eq!(&jobs_run[..2], ["1", "3"], "{summary}");
    assert!(summary.contains("2 ok, 0 failed, of 4 jobs in the file (shard 1/2"), "{summary}");

    // The same jobs as JSON.
    let json = write(
        &dir,
        "jobs.json",
        r#"[{"model": "builtin:sphere", "out": "j.png", "size": [16, 12], "ambient": [0.1, 0.1, 0.1]}]"#,
    );
    let out = gbshade(&["batch", &json]);
    // Refused before rendering, as every job's values are.
    assert_eq!(out.status.code(), Some(2), "a size of [16, 12] joins as 16,12, not 16x12: {}", stderr(&out));
    let json = write(
        &dir,
        "jobs.json",
        r#"{"job": [{"model": "builtin:sphere", "out": "j.png", "size": "16x12", "ambient": [0.1, 0.1, 0.1]}]}"#,
    );
    let out = gbshade(&["batch", "-q", &json]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(dir.join("j.png").exists());
    assert_eq!(stdout(&out) + &stderr(&out), "", "--quiet prints no summary when nothing failed");
}

/// Fails if jobs without `out` share a default name (both wrote ./gbshade.png, the first
/// render lost), if two jobs that would write one file are not refused before any render,
/// or if a job's value (`kernel = 4`) is checked only when that job runs, after the
/// others rendered.
#[test]
fn batch_jobs_get_their_own_files_and_are_all_checked_before_the_first_render() {
    let dir = common::output_dir("cli_tools/batch_names");
    for f in ["job0-sphere.png", "job1-torus.png", "x.png", "gbshade.png"] {
        let _ = std::fs::remove_file(dir.join(f));
    }
    let two =
        "[defaults]\nsize = \"16x12\"\n\n[[job]]\nmodel = \"builtin:sphere\"\n\n[[job]]\nmodel = \"builtin:torus\"\n";
    let out = gbshade(&["batch", &write(&dir, "names.toml", two)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for f in ["job0-sphere.png", "job1-torus.png"] {
        assert!(dir.join(f).is_file(), "{f} beside the job file: {}", stdout(&out));
    }
    assert!(!dir.join("gbshade.png").exists());

    // Two jobs into one file, and one job's value out of range: refused whole, naming each.
    let clash = "[[job]]\nmodel = \"builtin:sphere\"\nout = \"x.png\"\nsize = \"16x12\"\n\n\
        [[job]]\nmodel = \"builtin:torus\"\nout = \"x.png\"\n";
    let out = gbshade(&["batch", &write(&dir, "clash.toml", clash)]);
    assert_exit(&out, 2, "jobs 0 and 1 would both write");
    assert!(stderr(&out).contains("nothing rendered"), "{}", stderr(&out));
    let bad = "[[job]]\nmodel = \"builtin:sphere\"\nout = \"x.png\"\nsize = \"16x12\"\n\n\
        [[job]]\nmodel = \"builtin:plane\"\nout = \"y.png\"\nkernel = 4\n";
    let out = gbshade(&["batch", &write(&dir, "value.toml", bad)]);
    assert_exit(
        &out,
        2,
        "job 1: invalid value '4' for '--kernel <R>': --kernel is 4; allowed: an odd size from 3 to 15",
    );
    assert!(!dir.join("x.png").exists(), "job 0 rendered before job 1's value was checked");
    // Standard output is the summary's.
    let out = gbshade(&["batch", &write(&dir, "stdout.toml", "[[job]]\nout = \"-\"\n")]);
    assert_exit(&out, 2, "standard output");
}

#[test]
fn a_malformed_job_file_renders_nothing_and_exits_2() {
    let dir = common::output_dir("cli_tools/malformed");
    let _ = std::fs::remove_file(dir.join("x.png"));
    for (name, text, message) in [
        ("syntax.toml", "[[job]\nmodel = 1", "job file"),
        (
            "key.toml",
            "[[job]]\nout = \"x.png\"\n\n[[job]]\nkernal = 5\n",
            "job 1: unknown key \"kernal\"; did you mean \"kernel\"?",
        ),
        ("far.toml", "[[job]]\nzzzz = 5\n", "unknown key \"zzzz\"; the keys are render's flags"),
        ("shape.json", "{\"jobs\": []}", "unknown top-level key \"jobs\""),
    ] {
        let out = gbshade(&["batch", &write(&dir, name, text)]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        assert!(stderr(&out).contains(message), "{name}: {}", stderr(&out));
    }
    assert!(!dir.join("x.png").exists(), "job 0 of key.toml did not render");
    // A misspelled flag inside a compare variant gets the same suggestion as on the command
    // line, and a job's misspelled flag value (clap's own error) too.
    let out = gbshade(&["compare", "--variant", "a: --curvature-sacle 3"]);
    assert_exit(
        &out,
        2,
        "--variant \"a\": unexpected argument '--curvature-sacle' found; did you mean '--curvature-scale'?",
    );
    let out = gbshade(&["render", "--curvature-sacle", "3"]);
    assert_exit(&out, 2, "'--curvature-scale'");
    let out = gbshade(&["batch", "--shard", "2/2", "x.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("I from 0 to N-1"), "{}", stderr(&out));
    let out = gbshade(&["batch", &dir.join("missing.toml").to_string_lossy()]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn devices_list_as_json() {
    let out = gbshade(&["devices", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let devices: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = devices.as_array().unwrap();
    let device = common::test_device().to_lowercase();
    let lavapipe = list.iter().find(|d| d["name"].as_str().unwrap().to_lowercase().contains(&device)).unwrap();
    assert!(lavapipe["unusable"].is_null(), "{lavapipe}");
    for key in ["kind", "api_version", "driver"] {
        assert!(lavapipe[key].is_string(), "{key} in {lavapipe}");
    }
}

#[test]
fn completions_and_man_pages_come_from_the_clap_definitions() {
    for (shell, marker) in [("bash", "_gbshade()"), ("zsh", "#compdef gbshade"), ("fish", "complete -c gbshade")] {
        let out = gbshade(&["completions", shell]);
        assert_eq!(out.status.code(), Some(0), "{shell}: {}", stderr(&out));
        let script = stdout(&out);
        // The table's flags and the subcommands are in it, so it is generated, not written.
        for word in [marker, "kernel", "turntable", "batch"] {
            assert!(script.contains(word), "{shell}: no {word:?}");
        }
    }
    let out = gbshade(&["man"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let page = stdout(&out);
    assert!(page.starts_with(".ie") || page.contains(".TH gbshade"), "{}", &page[..200.min(page.len())]);
    assert!(page.contains("batch") && page.contains("completions"));
    let out = gbshade(&["man", "render"]);
    let page = stdout(&out);
    assert!(
        page.contains(".TH gbshade-render") && page.contains("turntable") && page.contains("curvature\\-scale"),
        "{page}"
    );
    // Every page ends with examples of its own command and the exit codes.
    for page in [vec!["man"], vec!["man", "render"], vec!["man", "batch"]] {
        let text = stdout(&gbshade(&page));
        let (examples, status) = (text.find(".SH EXAMPLES"), text.find(".SH \"EXIT STATUS\""));
        assert!(examples.is_some() && status > examples, "{page:?}: no EXAMPLES then EXIT STATUS");
        let examples = &text[examples.unwrap()..status.unwrap()];
        let command = page.get(1).copied().unwrap_or("");
        assert!(examples.contains(&format!("gbshade {command}")), "{page:?}: {examples}");
        assert!(text.contains(".TP\n2\na usage error"), "{page:?}");
    }
    // batch's page and help list the job-file keys: the table's and render's own.
    let batch = stdout(&gbshade(&["batch", "--help"]));
    let keys = &batch[batch.find("Job-file keys").expect("a key list")..];
    for key in ["  gooch-beta ", "  kernel ", "  turntable ", "  timings-out ", "  model "] {
        assert!(keys.contains(key), "no {key:?} in:\n{keys}");
    }
    assert!(stdout(&gbshade(&["man", "batch"])).contains("gooch\\-beta"));
    // render --help: the options grouped under headings, in this order.
    let help = stdout(&gbshade(&["render", "--help"]));
    let headings: Vec<&str> = help.lines().filter(|l| l.ends_with(':') && !l.starts_with(' ')).collect();
    assert_eq!(
        headings,
        ["Arguments:", "Options:", "Input:", "Camera:", "Technique:", "Style:", "Output:", "Timing:", "Limits:"],
        "{help}"
    );
    let out = gbshade(&["man", "rendr"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("the commands are render, compare, bench, accuracy, batch"));
}

#[test]
fn the_embedding_example_renders_and_reports() {
    // cargo test builds the examples; this runs the one docs/usage.md shows.
    let exe = std::env::current_exe().unwrap();
    let example = exe.parent().unwrap().parent().unwrap().join("examples").join("embed");
    let dir = common::output_dir("cli_tools/example");
    let png = dir.join("embed.png");
    let out = Command::new(&example)
        .args(["builtin:sphere", png.to_str().unwrap()])
        .env("GBSHADE_VALIDATION", "1")
        .env("GBSHADE_QUIET_VALIDATION", "1")
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", example.display()));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("320x240") && text.contains("curvature") && text.contains("frame"), "{text}");
    assert_eq!(image::open(&png).unwrap().to_rgba8().dimensions(), (320, 240));
}

#[test]
fn the_paper_figures_example_plots_the_shaders_curves() {
    // tools/figures' Fig. 6: two plotters charts of values the probe pass computed.
    let exe = std::env::current_exe().unwrap();
    let example = exe.parent().unwrap().parent().unwrap().join("examples").join("paper_figures");
    let dir = common::output_dir("cli_tools/paper_figures");
    let png = dir.join("fig6.png");
    let out = Command::new(&example)
        .args(["fig6", png.to_str().unwrap()])
        .env("GBSHADE_VALIDATION", "1")
        .env("GBSHADE_QUIET_VALIDATION", "1")
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", example.display()));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let image = image::open(&png).unwrap().to_rgb8();
    assert!(image.width() > 2 * 560 && image.height() > 420, "{:?}", image.dimensions());
    // Curves are drawn in colour on the white charts.
    assert!(image.pixels().any(|p| p.0[0] > 150 && p.0[1] < 100 && p.0[2] < 100), "no red curve");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(png.with_extension("json")).unwrap()).unwrap();
    assert_eq!(json["alphas"].as_array().unwrap().len(), 7);
    let out = Command::new(&example).arg("fig7").output().unwrap();
    assert_eq!(out.status.code(), Some(2), "an unknown figure is a usage error");
}

/// The arguments tools/fetch-models passes tools/mesh2glb.py for CGAL's `file` (the flags
/// before the input), from the script itself.
fn fetch_models_flags(file: &str) -> Vec<String> {
    let script = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tools/fetch-models")).unwrap();
    let line = script
        .lines()
        .find(|l| l.starts_with("convert ") && l.contains(&format!("/{file}\"")) && !l.contains("--triangles"))
        .unwrap_or_else(|| panic!("tools/fetch-models converts no {file}"));
    let words: Vec<&str> = line.split_whitespace().collect();
    let input = words.iter().position(|w| w.contains(file)).unwrap();
    words[1..input].iter().map(|w| w.to_string()).collect()
}

/// An OFF file of an L, two boxes, built in a frame whose front (the side it reads from)
/// is `front` and whose up is +Y: the bar on the reader's left, the foot along the bottom
/// toward the reader's right.
fn l_shape_off(front: glam::Vec3) -> String {
    // Seen from `front` with +Y up, the reader's right is Y x front.
    let right = glam::Vec3::Y.cross(front);
    let place = |u: f32, v: f32, w: f32| right * u + glam::Vec3::Y * v + front * w;
    let (mut vertices, mut faces) = (Vec::new(), Vec::new());
    for (u0, u1, v0, v1) in [(-1.0f32, -0.5, 0.0, 3.0), (-1.0, 1.0, 0.0, 0.5)] {
        let base = vertices.len();
        for i in 0..8 {
            let u = if i & 1 == 0 { u0 } else { u1 };
            let v = if i & 2 == 0 { v0 } else { v1 };
            let w = if i & 4 == 0 { -0.25 } else { 0.25 };
            vertices.push(place(u, v, w));
        }
        // Each side's corners counter-clockwise from outside, in the (u, v, w) frame
        // (right-handed: u x v = w); the turn to the file's frame is a rotation.
        for f in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
            faces.push(format!("4 {} {} {} {}", base + f[0], base + f[1], base + f[2], base + f[3]));
        }
    }
    let mut text = format!("OFF\n{} {} 0\n", vertices.len(), faces.len());
    for p in vertices {
        text += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    text + &faces.join("\n") + "\n"
}

/// The mean column of the covered pixels in the top and in the bottom quarter of rows of a
/// transparent-background PNG.
fn top_and_bottom_columns(png: &Path) -> (f32, f32) {
    let image = image::open(png).unwrap().to_rgba8();
    let (w, h) = image.dimensions();
    let (mut ys, mut covered) = (Vec::new(), Vec::new());
    for (x, y, p) in image.enumerate_pixels() {
        if p.0[3] > 0 {
            ys.push(y);
            covered.push((x, y));
        }
    }
    assert!(!covered.is_empty(), "{}: nothing covered ({w}x{h})", png.display());
    let (top, bottom) = (*ys.iter().min().unwrap(), *ys.iter().max().unwrap());
    let quarter = (bottom - top) / 4;
    let mean = |keep: &dyn Fn(u32) -> bool| {
        let xs: Vec<f32> = covered.iter().filter(|(_, y)| keep(*y)).map(|(x, _)| *x as f32).collect();
        xs.iter().sum::<f32>() / xs.len() as f32
    };
    (mean(&|y| y <= top + quarter), mean(&|y| y >= bottom - quarter))
}

/// The armadillo is seen from the front at the defaults: tools/mesh2glb.py, with the flags
/// tools/fetch-models gives CGAL's armadillo.off (whose front faces -Z), turns an L built
/// facing -Z so that it reads at gbshade's default camera (the foot to the right of the
/// bar); and --front turns each of its four fronts onto +Z. Catches fetch-models without
/// --front -z for the armadillo (the L is seen from behind, mirrored), a mirror instead of
/// a turn in mesh2glb.py (z -> -z keeps x: mirrored too; and its winding would face the
/// L inside out), and a quarter turn the wrong way (the L seen from behind) (each seen
/// failing).
/// Needs python3 (tools/setup-debian).
#[test]
fn converted_models_face_the_default_camera() {
    let dir = common::output_dir("cli_tools/front");
    let convert = |front: glam::Vec3, flags: &[String], name: &str| {
        let off = dir.join(format!("{name}.off"));
        let glb = dir.join(format!("{name}.glb"));
        std::fs::write(&off, l_shape_off(front)).unwrap();
        let out = Command::new("python3")
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tools/mesh2glb.py"))
            .args(flags)
            .args([off.to_str().unwrap(), glb.to_str().unwrap()])
            .output()
            .expect("run tools/mesh2glb.py (python3)");
        assert!(out.status.success(), "mesh2glb.py {flags:?}: {}", stderr(&out));
        let png = dir.join(format!("{name}.png"));
        let out = gbshade(&[
            "render",
            glb.to_str().unwrap(),
            "--size",
            "64x64",
            "--background",
            "0,0,0,0",
            "--out",
            png.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
        let (top, bottom) = top_and_bottom_columns(&png);
        assert!(
            bottom > top + 3.0,
            "{name}: the L does not read from the front (bar at column {top}, foot at {bottom})"
        );
    };
    convert(glam::Vec3::NEG_Z, &fetch_models_flags("armadillo.off"), "armadillo-frame");
    for (axis, front) in
        [("z", glam::Vec3::Z), ("-z", glam::Vec3::NEG_Z), ("x", glam::Vec3::X), ("-x", glam::Vec3::NEG_X)]
    {
        convert(front, &["--front".to_string(), axis.to_string()], &format!("front{axis}"));
    }
}
