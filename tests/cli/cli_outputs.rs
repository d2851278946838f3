//! What the command line does with its outputs when standard output is closed early or
//! full, and where output paths' folders are missing, in the way, or refuse files.

use crate::common;

use common::{assert_exit, gbshade, stderr};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// Runs gbshade with validation on, its stdout a pipe whose reader reads `lines` lines
/// (0: none) and then closes it, as `| head -1` does.
fn with_closed_stdout(args: &[&str], lines: usize) -> Output {
    let mut child = spawn_piped(args);
    let mut reader = BufReader::new(child.stdout.take().unwrap());
    for _ in 0..lines {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
    }
    drop(reader);
    child.wait_with_output().unwrap()
}

/// Starts gbshade with validation on, its stdout and stderr pipes.
fn spawn_piped(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(args)
        .env("GBSHADE_VALIDATION", "1")
        .env("GBSHADE_QUIET_VALIDATION", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run gbshade")
}

/// Runs gbshade with validation on and its stdout /dev/full (every write: ENOSPC).
fn with_full_stdout(args: &[&str]) -> Output {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full");
    Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(args)
        .env("GBSHADE_VALIDATION", "1")
        .env("GBSHADE_QUIET_VALIDATION", "1")
        .stdout(Stdio::from(full))
        .stderr(Stdio::piped())
        .output()
        .expect("run gbshade")
}

fn no_panic(out: &Output, what: &str) {
    assert!(!stderr(out).contains("panicked"), "{what}: {}", stderr(out));
}

/// The PNG at `path` decodes whole, at `size` when given.
fn assert_png(path: &Path, size: Option<(u32, u32)>) {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8();
    if let Some(size) = size {
        assert_eq!(image.dimensions(), size, "{}", path.display());
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_closed_stdout_ends_each_command_quietly_and_its_files_are_whole() {
    let dir = common::output_dir("cli_outputs/closed");
    let device = common::test_device();
    let (montage, png, csv) = (dir.join("c.png"), dir.join("r.png"), dir.join("r.csv"));
    for f in [&montage, &montage.with_extension("json"), &png, &csv] {
        let _ = std::fs::remove_file(f);
    }
    // compare ... | head -1: the montage and its JSON are written whole.
    let compare =
        ["compare", "--size", "32x24", "--frames", "1", "--warmup", "0", "--device", &device, "--out", s(&montage)];
    let out = with_closed_stdout(&compare, 1);
    assert_eq!(out.status.code(), Some(0), "compare: {}", stderr(&out));
    no_panic(&out, "compare");
    assert_png(&montage, None);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(montage.with_extension("json")).unwrap()).unwrap();
    assert_eq!(json["variants"].as_array().unwrap().len(), 4);

    // render --timings --timings-out with nothing read at all.
    let render = [
        "render",
        "--size",
        "32x24",
        "--device",
        &device,
        "--timings",
        "--print-frame",
        "--out",
        s(&png),
        "--timings-out",
        s(&csv),
    ];
    let out = with_closed_stdout(&render, 0);
    assert_eq!(out.status.code(), Some(0), "render: {}", stderr(&out));
    no_panic(&out, "render");
    assert_png(&png, Some((32, 24)));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 1 + 5, "a header and 5 frames");

    for (args, what) in [
        (vec!["devices", "--json"], "devices"),
        (vec!["man", "render"], "man"),
        (vec!["completions", "bash"], "completions"),
        (vec!["render", "--help"], "help"),
    ] {
        let out = with_closed_stdout(&args, 0);
        assert_eq!(out.status.code(), Some(0), "{what}: {}", stderr(&out));
        no_panic(&out, what);
    }

    // A batch's summary goes to the closed pipe; its images are still written.
    let a = dir.join("batch-a.png");
    let _ = std::fs::remove_file(&a);
    let jobs = dir.join("jobs.toml");
    std::fs::write(&jobs, "[[job]]\nmodel = \"builtin:sphere\"\nout = \"batch-a.png\"\nsize = \"16x12\"\n").unwrap();
    let out = with_closed_stdout(&["batch", "--device", &device, s(&jobs)], 0);
    assert_eq!(out.status.code(), Some(0), "batch: {}", stderr(&out));
    no_panic(&out, "batch");
    assert_png(&a, Some((16, 12)));
}

#[test]
fn a_full_stdout_is_an_error_naming_it_after_the_files_are_written() {
    let dir = common::output_dir("cli_outputs/full");
    let device = common::test_device();
    let png = dir.join("r.png");
    let _ = std::fs::remove_file(&png);
    let out = with_full_stdout(&["render", "--size", "32x24", "--device", &device, "--timings", "--out", s(&png)]);
    assert_exit(&out, 1, "gbshade: error: standard output: No space left on device");
    no_panic(&out, "render");
    assert_png(&png, Some((32, 24)));
    for args in [vec!["devices", "--json"], vec!["man"]] {
        let out = with_full_stdout(&args);
        assert_exit(&out, 1, "gbshade: error: standard output: No space left on device");
        no_panic(&out, args[0]);
    }
    // Nothing printed, nothing to fail: -q renders to /dev/full with exit 0.
    let out = with_full_stdout(&["render", "-q", "--size", "16x12", "--device", &device, "--out", s(&png)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn missing_output_folders_are_made_the_same_way_for_every_command() {
    let dir = common::output_dir("cli_outputs/folders");
    let made = dir.join("made");
    let _ = std::fs::remove_dir_all(&made);
    let device = common::test_device();
    let tiny = ["--size", "16x12", "--device", &device, "-q"];
    // render --out, --dump and --timings-out, each into folders that do not exist yet.
    let out = gbshade(
        &[
            &[
                "render",
                "--out",
                s(&made.join("r/deep/x.png")),
                "--dump",
                s(&made.join("d/deeper")),
                "--timings-out",
                s(&made.join("t/x.json")),
            ][..],
            &tiny,
        ]
        .concat(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_png(&made.join("r/deep/x.png"), Some((16, 12)));
    assert!(made.join("d/deeper/frame.json").is_file() && made.join("t/x.json").is_file());
    // compare --out.
    let out = gbshade(
        &[&["compare", "--variant", "a: --technique none", "--out", s(&made.join("c/m.png"))][..], &tiny].concat(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_png(&made.join("c/m.png"), None);
    // A batch job's out, relative to the job file's folder.
    let jobs = dir.join("jobs.toml");
    std::fs::write(&jobs, "[[job]]\nmodel = \"builtin:sphere\"\nout = \"made/b/deep/j.png\"\nsize = \"16x12\"\n")
        .unwrap();
    let out = gbshade(&["batch", "--device", &device, s(&jobs)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_png(&made.join("b/deep/j.png"), Some((16, 12)));

    // An existing folder named without a slash is a folder: NAME.png inside it.
    let existing = made.join("existing");
    std::fs::create_dir_all(&existing).unwrap();
    let out = gbshade(&[&["render", "--model", "builtin:torus", "--out", s(&existing)][..], &tiny].concat());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_png(&existing.join("torus.png"), Some((16, 12)));
}

#[test]
fn output_paths_that_cannot_be_used_are_refused_naming_the_path() {
    let dir = common::output_dir("cli_outputs/refused");
    let file = dir.join("a_file");
    std::fs::write(&file, b"x").unwrap();
    let y = dir.join("y.png");
    let _ = std::fs::remove_file(&y);
    // A file where a folder is wanted: as --dump, and as a parent of --out (two levels up).
    let out = gbshade(&["render", "--out", s(&y), "--dump", s(&file)]);
    assert_exit(&out, 1, &format!("gbshade: error: {}: a file, where an output folder is wanted", file.display()));
    assert!(!y.exists(), "nothing is written when the run fails before rendering");
    let out = gbshade(&["render", "--out", s(&file.join("sub/x.png"))]);
    assert_exit(&out, 1, &format!("{}: a file, where an output folder is wanted", file.display()));
    // The same rule and message for a batch job (the job fails, the batch reports it).
    let jobs = dir.join("jobs.toml");
    std::fs::write(&jobs, "[[job]]\nmodel = \"builtin:sphere\"\nout = \"a_file/j.png\"\nsize = \"16x12\"\n").unwrap();
    let out = gbshade(&["batch", s(&jobs)]);
    assert_exit(&out, 1, &format!("job 0: {}: a file, where an output folder is wanted", file.display()));
    // A folder that exists but takes no files: not "No such file or directory".
    let out = gbshade(&["render", "--out", "/proc/x.png"]);
    assert_exit(&out, 1, "gbshade: error: /proc: the output folder exists but takes no new files");
    assert!(!stderr(&out).contains("No such file"), "{}", stderr(&out));
    let out = gbshade(&["render", "--timings-out", "/proc/t.csv"]);
    assert_exit(&out, 1, "/proc: the output folder exists but takes no new files");
    // A folder that cannot be made (under /proc) names the folder.
    let out = gbshade(&["compare", "--out", "/proc/gbshade-no/x.png"]);
    assert_exit(&out, 1, "/proc/gbshade-no: cannot create the output folder");
}

/// The names `--timings` prints for the passes, in its table's order (between its header
/// and the "frame" line).
fn timings_names(stdout: &str) -> Vec<String> {
    let lines: Vec<&str> = stdout.lines().collect();
    let header = lines.iter().position(|l| l.starts_with("pass ")).expect("a timings table");
    lines[header + 1..]
        .iter()
        .map(|l| l.split_whitespace().next().unwrap_or_default().to_string())
        .take_while(|name| name != "frame")
        .collect()
}

/// `render --frames 3 --trace` on lavapipe: the file is trace-event JSON whose tracks are
/// all named; each frame's pass slices tile its GPU slice (sum within 1 %, each from the
/// previous pass's end) and lie within that frame's submit-to-wait span on the CPU tracks,
/// widened by the calibration's stated deviation (vkGetCalibratedTimestamps's
/// maxDeviation: 1 ns on lavapipe); the frames follow each other; the passes carry the
/// names `--timings` prints; the load, record, read-back and output tracks have the run's
/// model, frame and image.
///
/// Mutations this catches (tried by hand, each failed this test):
/// - a pass slice timed from its own begin timestamp (`FrameTicks` carrying each scope's
///   begin and trace.rs `add_gpu_frame` starting each pass there; lavapipe writes a compute
///   pass's begin late): the passes summed to 214.1 ms of a 218.1 ms frame, 1.8 % short;
/// - the submit and wait spans on swapped tracks (commands.rs): the submissions are then
///   numbered by the wait spans, and the third frame lay outside the span it was paired
///   with.
#[test]
fn a_render_trace_puts_each_frames_passes_inside_its_submit_to_wait_span() {
    let dir = common::output_dir("cli_outputs/trace_render");
    let (png, trace) = (dir.join("t.png"), dir.join("t.json"));
    let _ = std::fs::remove_file(&trace);
    let device = common::test_device();
    // --lod off: auto's check renders frames of its own (two references and each level it
    // tries), which the trace shows too; this test counts the frames the render asked for.
    let args = [
        "render",
        "--lod",
        "off",
        "--size",
        "64x48",
        "--frames",
        "3",
        "--warmup",
        "0",
        "--timings",
        "--device",
        &device,
        "--out",
        s(&png),
        "--trace",
        s(&trace),
    ];
    let out = gbshade(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "calibrated on lavapipe, no warning: {}", stderr(&out));
    let t = common::trace::Trace::read(&trace);
    eprintln!("stated deviation of the calibration: {} ns", t.deviation_us() * 1e3);
    let frames = t.frames();
    assert_eq!(frames.len(), 3, "one GPU frame a frame rendered");
    let names = timings_names(&String::from_utf8_lossy(&out.stdout));
    assert!(names.len() >= 2, "{names:?}");
    for passes in common::trace::Trace::pass_names(&frames) {
        assert_eq!(passes, names, "the passes as --timings names them");
    }
    let names_on = |track: &str| t.on(track).iter().map(|s| s.name.clone()).collect::<Vec<_>>();
    assert!(names_on("CPU: load").contains(&"builtin:relief".to_string()), "{:?}", names_on("CPU: load"));
    assert_eq!(names_on("CPU: record"), ["a frame"], "recorded once, submitted 3 times");
    assert_eq!(names_on("CPU: read-back"), ["read-back"]);
    assert_eq!(names_on("CPU: output"), ["t.png"]);
    // The read-back follows the last frame's wait, the output the read-back.
    let last_wait = t.on("CPU: wait (fence)").iter().map(|s| s.end).fold(0.0, f64::max);
    assert!(t.on("CPU: read-back")[0].ts >= last_wait && t.on("CPU: output")[0].ts >= t.on("CPU: read-back")[0].end);
}

/// `compare --trace` and `batch --trace`: every variant's frames (each first rendered
/// once untimed, then its timed frames) and every job's, in the order they ran, each
/// holding the checks of a render's trace; a job file's "trace" key is refused (one file
/// for the batch).
///
/// Mutations this catches (tried by hand, each failed this test): a pass slice timed from
/// its own begin timestamp (as above: "shade starts where gbuffer ended" failed on the
/// compare's frames), the submit and wait spans on swapped tracks (a frame's submission had
/// no submit span), and the compare's trace finished before its timed loop (2 frames, the
/// untimed ones, instead of 6; tried before compare interleaved its variants). Meant to catch, not tried: a batch whose jobs each restart
/// the trace (1 frame instead of 3).
#[test]
fn compare_and_batch_traces_hold_every_variants_and_jobs_frames() {
    let dir = common::output_dir("cli_outputs/trace_compare_batch");
    let device = common::test_device();
    let (montage, trace) = (dir.join("c.png"), dir.join("c-trace.json"));
    let _ = std::fs::remove_file(&trace);
    // --lod off here and in the batch's defaults: auto's check frames are traced too, and
    // this test counts the frames the commands time.
    let args = [
        "compare",
        "--lod",
        "off",
        "--size",
        "32x24",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--device",
        &device,
        "-q",
        "--variant",
        "none: --technique none",
        "--variant",
        "RS: --technique rs",
        "--out",
        s(&montage),
        "--trace",
        s(&trace),
    ];
    let out = gbshade(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let t = common::trace::Trace::read(&trace);
    let frames = t.frames();
    let passes = common::trace::Trace::pass_names(&frames);
    let shades: Vec<bool> = passes.iter().map(|p| p.iter().any(|n| n.starts_with("curvature"))).collect();
    // Two epochs of an untimed and a timed round (2 frames asked: an epoch each), each
    // round holding one frame of each variant, in the round's own order.
    assert_eq!(shades.len(), 8, "{passes:?}");
    for round in shades.chunks(2) {
        assert!(round[0] != round[1], "a round runs each variant once: {passes:?}");
    }
    let outputs: Vec<String> = t.on("CPU: output").iter().map(|s| s.name.clone()).collect();
    assert_eq!(outputs, ["c.png", "c.json"]);

    let jobs = dir.join("jobs.toml");
    std::fs::write(
        &jobs,
        "[defaults]\nsize = \"32x24\"\nlod = \"off\"\n\n[[job]]\nmodel = \"builtin:sphere\"\nout = \"j0.png\"\n\n\
         [[job]]\nmodel = \"builtin:torus\"\nout = \"j1.png\"\nframes = 2\n",
    )
    .unwrap();
    let trace = dir.join("b-trace.json");
    let _ = std::fs::remove_file(&trace);
    let out = gbshade(&["batch", "-q", "--device", &device, "--trace", s(&trace), s(&jobs)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let t = common::trace::Trace::read(&trace);
    assert_eq!(t.frames().len(), 3, "job 0's frame and job 1's two");
    let loads: Vec<String> = t.on("CPU: load").iter().map(|s| s.name.clone()).filter(|n| n != "upload").collect();
    assert_eq!(loads, ["builtin:sphere", "builtin:torus"]);
    let outputs: Vec<String> = t.on("CPU: output").iter().map(|s| s.name.clone()).collect();
    assert_eq!(outputs, ["j0.png", "j1.png"]);
    std::fs::write(&jobs, "[[job]]\nmodel = \"builtin:sphere\"\ntrace = \"x.json\"\n").unwrap();
    let out = gbshade(&["batch", "--device", &device, s(&jobs)]);
    assert_exit(&out, 2, "one file for the whole batch");
}

/// `render --stats` prints the pipeline statistics table and writes the counters into
/// --timings-out: per frame and per pass in the JSON (the G-buffer's primitives are the
/// triangles the file says were drawn), counter columns in the CSV only under --stats;
/// `compare --stats` puts each variant's per-pass counters in its JSON.
/// Catches: the counters left out of the samples or the statistics (a key missing), the
/// CSV's counter columns out of step with its header, --stats not reaching RunOptions.
/// Tried: samples.rs writing the per-pass statistics without their counters: the
/// `stats.passes` check failed.
#[test]
fn render_stats_writes_the_counters_into_timings_out() {
    let dir = common::output_dir("cli_outputs/stats");
    let device = common::test_device();
    let (png, json_path, csv_path) = (dir.join("r.png"), dir.join("t.json"), dir.join("t.csv"));
    let base = ["render", "--model", "builtin:sphere", "--size", "64x48", "--device", &device, "--out", s(&png)];
    let out = gbshade(&[&base[..], &["--stats", "--passes", "fused", "--timings-out", s(&json_path)]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let printed = String::from_utf8_lossy(&out.stdout).into_owned();
    let table: Vec<&str> =
        printed.lines().skip_while(|l| !l.starts_with("pass ")).take_while(|l| !l.is_empty()).collect();
    assert!(table.len() >= 3 && table[0].contains("ia_primitives") && table[0].contains("cs_invocations"), "{printed}");
    let widths: Vec<usize> = table.iter().map(|l| l.trim_end().len()).collect();
    assert!(table.iter().any(|l| l.starts_with("curvature_v+shade ")), "{printed}");
    assert!(widths[1..].iter().all(|&w| w == widths[1]), "aligned rows: {printed}");

    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    let triangles = json["triangles"].as_u64().unwrap();
    let samples = json["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 5, "the timed defaults");
    for sample in samples {
        for p in sample["passes"].as_array().unwrap() {
            assert!(p["counters"].is_object(), "every pass of every frame: {p}");
        }
        let counts = |s: &serde_json::Value| -> Vec<serde_json::Value> {
            s["passes"].as_array().unwrap().iter().map(|p| p["counters"].clone()).collect()
        };
        assert_eq!(counts(sample), counts(&samples[0]), "the same counts every frame");
    }
    let stats = json["stats"]["passes"].as_array().unwrap();
    let gbuffer = stats.iter().find(|p| p["name"] == "gbuffer").unwrap();
    assert_eq!(gbuffer["counters"]["input_assembly_primitives"].as_u64(), Some(triangles), "{gbuffer}");
    assert!(stats.iter().all(|p| p["counters"].is_object()), "{stats:?}");
    let shade = stats.iter().find(|p| p["name"] == "curvature_v+shade").unwrap();
    assert!(shade["counters"]["fragment_shader_invocations"].as_u64() >= Some(64 * 48), "{shade}");

    // The CSV: counter columns under --stats, and none without.
    for (stats, columns) in [(true, 7), (false, 0)] {
        let flags: &[&str] = if stats { &["--stats"] } else { &[] };
        let out = gbshade(&[&base[..], flags, &["-q", "--frames", "2", "--timings-out", s(&csv_path)]].concat());
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let text = std::fs::read_to_string(&csv_path).unwrap();
        let rows: Vec<Vec<String>> = text.lines().map(csv_fields).collect();
        let header = &rows[0];
        let at = |name: &str| header.iter().position(|h| h == name);
        assert_eq!(header.iter().filter(|h| h.starts_with("gbuffer_") && !h.ends_with("_ms")).count(), columns);
        assert!(rows.iter().all(|r| r.len() == header.len()), "{text}");
        if stats {
            let column = at("gbuffer_ia_primitives").expect("gbuffer_ia_primitives");
            assert!(rows[1..].iter().all(|r| r[column] == triangles.to_string()), "{text}");
        }
    }

    // compare --stats: each variant's counters in compare.json.
    let montage = dir.join("c.png");
    let args = ["compare", "--size", "32x24", "--frames", "1", "--warmup", "0", "--device", &device, "-q"];
    let variants = ["--variant", "RS: --technique rs", "--variant", "GBS: --technique gbs", "--stats"];
    let out = gbshade(&[&args[..], &variants, &["--out", s(&montage)]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(montage.with_extension("json")).unwrap()).unwrap();
    for v in json["variants"].as_array().unwrap() {
        let counters = v["counters"].as_array().unwrap_or_else(|| panic!("{v}"));
        let passes = v["timings_ms"]["passes"].as_array().unwrap();
        assert_eq!(counters.len(), passes.len(), "{v}");
        assert!(counters.iter().any(|c| c["name"] == "gbuffer" && c["input_assembly_primitives"] == json["triangles"]));
    }
}

/// A CSV line's fields (a quoted field may hold commas; the device's driver does).
fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// Fails if the two PNG depths differ in channels (8-bit was RGB, 16-bit always RGBA):
/// both are RGB when opaque and RGBA when the background leaves pixels transparent.
#[test]
fn both_png_depths_have_the_same_channels() {
    let dir = common::output_dir("cli_outputs/channels");
    for (background, channels) in [("0.2,0.3,0.4,1", 3), ("0.2,0.3,0.4,0", 4)] {
        for depth in ["8", "16"] {
            let png = dir.join(format!("c{depth}-{channels}.png"));
            let out = gbshade(&[
                "render",
                "--size",
                "16x12",
                "--background",
                background,
                "--png-depth",
                depth,
                "--out",
                s(&png),
            ]);
            assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
            let color = image::open(&png).unwrap().color();
            assert_eq!(color.channel_count(), channels, "--png-depth {depth}, --background {background}: {color:?}");
        }
    }
}

/// Fails if `--out -` is refused, writes anything but the PNG to standard output (the
/// --timings table there would corrupt it), or is taken for several images.
#[test]
fn out_dash_writes_the_png_to_standard_output() {
    let out = gbshade(&["render", "--size", "16x12", "--timings", "--out", "-"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let image = image::load_from_memory_with_format(&out.stdout, image::ImageFormat::Png).expect("a PNG on stdout");
    assert_eq!((image.width(), image.height()), (16, 12));
    assert!(stderr(&out).contains("frame"), "the timings go to stderr: {}", stderr(&out));
    let out = gbshade(&["render", "--size", "16x12", "--turntable", "2", "--out", "-"]);
    assert_exit(&out, 2, "--out - writes one PNG to standard output; this run renders 2 images");
}

/// Runs gbshade with validation on and its stderr a pipe closed before it writes (every
/// write to stderr: EPIPE, where `eprintln!` panics).
fn with_closed_stderr(args: &[&str]) -> Output {
    let mut child = spawn_piped(args);
    drop(child.stderr.take());
    child.wait_with_output().unwrap()
}

/// Progress lines, notes and warnings on a broken standard error end nothing: render (its
/// "wrote" line and a warning) and a batch (its lines and the progress bar) exit 0 with
/// their images whole; and `-q bench` prints nothing on stderr but warnings. Mutations caught:
/// a note written with `eprintln!` (exit 101, a panic), bench's lines or its progress bar
/// not honouring -q (stderr not empty).
#[test]
fn a_broken_stderr_ends_nothing_and_quiet_bench_says_nothing() {
    let dir = common::output_dir("cli_outputs/stderr");
    let device = common::test_device();
    let png = dir.join("r.png");
    let _ = std::fs::remove_file(&png);
    // --sigma with --technique none: a warning that it has no effect, then "wrote".
    let render =
        ["render", "--size", "16x12", "--technique", "none", "--sigma", "2", "--device", &device, "--out", s(&png)];
    let out = with_closed_stderr(&render);
    assert_eq!(out.status.code(), Some(0), "render with a broken stderr");
    assert_png(&png, Some((16, 12)));
    let a = dir.join("batch-a.png");
    let _ = std::fs::remove_file(&a);
    let jobs = dir.join("jobs.toml");
    std::fs::write(&jobs, "[[job]]\nmodel = \"builtin:sphere\"\nout = \"batch-a.png\"\nsize = \"16x12\"\n").unwrap();
    let out = with_closed_stderr(&["batch", "--device", &device, s(&jobs)]);
    assert_eq!(out.status.code(), Some(0), "batch with a broken stderr");
    assert_png(&a, Some((16, 12)));

    let bench = dir.join("bench");
    let out = gbshade(&[
        "-q",
        "bench",
        "--table1",
        "--quick",
        "--techniques",
        "gbs",
        "--model",
        "builtin:sphere",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--device",
        &device,
        "--out",
        s(&bench),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // Warnings still print (a loaded machine's), nothing else.
    let text = stderr(&out);
    let said: Vec<&str> = text.lines().filter(|l| !l.starts_with("gbshade: warning:")).collect();
    assert!(said.is_empty(), "-q bench prints only warnings: {said:?}");
    assert!(bench.join("table1.json").is_file());
}
