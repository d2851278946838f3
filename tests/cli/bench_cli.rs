//! `gbshade bench`, `render --timings-out` and the timed defaults of `render --timings`:
//! what they write and how they fail (not how fast anything runs).

use crate::common;

use common::{assert_exit, stderr};

use common::gbshade;

#[test]
fn bench_refuses_bad_requests_before_any_gpu_work() {
    let dir = common::output_dir("bench_refusals");
    let out = dir.to_str().unwrap();
    assert_exit(&gbshade(&["bench", "--out", out]), 2, "choose --table1, --growth, --lod, --viewer, or several");
    assert_exit(
        &gbshade(&["bench", "--table1", "--model", "models/no-such-model.glb", "--out", out]),
        2,
        "tools/fetch-models",
    );
    assert_exit(&gbshade(&["render", "--timings-out", "timings.txt"]), 2, ".json or .csv");
}

#[test]
fn render_timings_default_to_warm_measured_frames_and_write_samples() {
    let dir = common::output_dir("bench_timings_out");
    let (png, csv, json) = (dir.join("r.png"), dir.join("t.csv"), dir.join("t.json"));
    let device = common::test_device();
    let args = ["render", "--size", "64x48", "--device", &device, "--out", png.to_str().unwrap()];
    let run = |extra: &[&str]| {
        let out = gbshade(&[&args[..], extra].concat());
        assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    // --timings without --frames: 5 measured frames (after 2 warm-up frames).
    assert!(run(&["--timings"]).contains("over 5 frame(s)"));
    // Explicit flags win.
    assert!(run(&["--timings", "--frames", "2"]).contains("over 2 frame(s)"));

    // The CSV: one row per measured frame and nothing else, each with what was measured.
    run(&["--timings-out", csv.to_str().unwrap(), "--kernel", "7", "--style", "toon"]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<String>> = text.lines().map(csv_fields).collect();
    let header = &rows[0];
    let column =
        |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no {name} in {header:?}"));
    assert_eq!(&header[..4], ["model", "triangles", "width", "height"], "{header:?}");
    let frames: Vec<&str> = rows[1..].iter().map(|r| r[column("frame")].as_str()).collect();
    assert_eq!(frames, ["0", "1", "2", "3", "4"], "per-frame rows only, no summary rows:\n{text}");
    for row in &rows[1..] {
        assert_eq!(row.len(), header.len(), "every row fills every column (the device's commas quoted): {row:?}");
        let at = |name: &str| row[column(name)].as_str();
        assert_eq!((at("width"), at("height"), at("kernel"), at("style")), ("64", "48", "7", "toon"));
        assert_eq!((at("technique"), at("estimator"), at("passes")), ("gbs", "blend", "fused"));
        assert_eq!((at("warmup"), at("frames"), at("model")), ("2", "5", "builtin:relief"));
        assert!(at("device").to_lowercase().contains(&device.to_lowercase()), "{row:?}");
        assert_eq!(at("gbshade_version"), env!("CARGO_PKG_VERSION"));
        // The level of detail drawn: auto by default, of the relief's 307 200 triangles
        // (caught: the column left empty, or the drawn count written as the loaded one).
        assert_eq!((at("lod"), at("triangles_loaded")), ("auto", "307200"), "{row:?}");
        assert!(at("triangles").parse::<u32>().unwrap() <= 307_200, "{row:?}");
        assert!(at("gbuffer_ms").parse::<f64>().unwrap() > 0.0, "{row:?}");
        // The run's conditions in every row (caught: the load read after the render as
        // before it too would still pass; the columns dropped would not).
        assert!(at("cpus").parse::<u32>().unwrap() >= 1 && at("load_before").parse::<f64>().is_ok(), "{row:?}");
        assert!(!at("llvmpipe_threads").is_empty(), "{row:?}");
    }

    // The JSON says what it measured, then the samples and their statistics.
    run(&["--timings-out", json.to_str().unwrap(), "--frames", "3", "--estimator", "hessian", "--passes", "staged"]);
    let value: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!((value["width"].as_u64(), value["height"].as_u64()), (Some(64), Some(48)));
    assert_eq!((value["technique"].as_str(), value["estimator"].as_str()), (Some("gbs"), Some("hessian")));
    assert_eq!((value["kernel"].as_u64(), value["passes"].as_str()), (Some(5), Some("staged")));
    assert_eq!((value["style"].as_str(), value["model"].as_str()), (Some("phong"), Some("builtin:relief")));
    assert_eq!((value["warmup"].as_u64(), value["frames"].as_u64()), (Some(2), Some(3)));
    assert_eq!(value["gbshade_version"], env!("CARGO_PKG_VERSION"));
    assert!(value["device"].as_str().unwrap().to_lowercase().contains(&device.to_lowercase()));
    assert_eq!(value["params"]["enhancement"]["estimator"], "hessian");
    let samples = value["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 3);
    assert_eq!(samples[0]["passes"][0]["name"], "gbuffer");
    assert!(samples[0]["cpu_wall_ms"].as_f64().unwrap() >= samples[0]["frame_ms"].as_f64().unwrap());
    assert!(value["stats"]["frame_ms"]["median"].as_f64().unwrap() > 0.0);
    // Every statistic carries the median's interval; the file holds the run's conditions.
    let ci = &value["stats"]["frame_ms"]["ci95"];
    assert!(ci[0].as_f64().unwrap() <= value["stats"]["frame_ms"]["median"].as_f64().unwrap(), "{ci}");
    let conditions = &value["conditions"];
    assert!(conditions["load_before"].is_array() && conditions["load_after"].is_array(), "{conditions}");
    assert!(conditions["warnings"].is_array() && conditions["device"].is_string(), "{conditions}");
}

#[test]
fn quick_bench_writes_table1_and_growth_charts() {
    let dir = common::output_dir("bench_quick");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let _ = std::fs::remove_file(entry.unwrap().path());
    }
    let device = common::test_device();
    // A fake peer: the bench's handling of the peer's report, not the peer itself
    // (tests/cli/peer_opencv.rs runs the real one). It prints noise, then its JSON line.
    let fake_peer = dir.join("fake-peer");
    let script = r#"#!/bin/sh
echo 'installing nothing' >&2
echo 'a line before the report'
case "$1" in *800x600*) w=800 h=600 ms=40;; *) w=1024 h=768 ms=64;; esac
echo "{\"width\": $w, \"height\": $h, \"median_ms\": $ms, \"p5_ms\": 1, \"p95_ms\": 99, \"runs\": 1, \"numpy\": \"fake\", \"opencv\": \"fake\"}"
"#;
    std::fs::write(&fake_peer, script).unwrap();
    let mut permissions = std::fs::metadata(&fake_peer).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut permissions, 0o755);
    std::fs::set_permissions(&fake_peer, permissions).unwrap();
    let out = gbshade(&[
        "bench",
        "--table1",
        "--growth",
        "--quick",
        "--peer",
        "--peer-command",
        fake_peer.to_str().unwrap(),
        "--model",
        "builtin:sphere",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--device",
        &device,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("table1.json")).unwrap()).unwrap();
    let records = json["records"].as_array().unwrap();
    // Two sizes x (original + kernels 3, 7 and the peer's 5 x RS, GBS).
    assert_eq!(records.len(), 14);
    assert!(stderr(&out).contains("adding k=5"), "{}", stderr(&out));
    let gbs = records.iter().find(|r| r["technique"] == "gbs").unwrap();
    assert!(gbs["kernel"].is_u64() && gbs["fps"].as_f64().unwrap() > 0.0);
    assert!(gbs["passes"].as_array().unwrap().iter().any(|p| p["name"] == "curvature_h"));
    // The floor and each pass alone, measured in the same run: positive, and every pass a
    // positive multiple of the floor.
    assert!(gbs["floor_ms"]["median"].as_f64().unwrap() > 0.0, "{gbs}");
    for pass in gbs["passes"].as_array().unwrap() {
        assert!(pass["alone_ms"]["median"].as_f64().unwrap() > 0.0, "{pass}");
        assert!(pass["x_floor"].as_f64().unwrap() > 0.0, "{pass}");
    }
    // Every pass after the G-buffer, per frame, and the G-buffer's triangle rate.
    let after = gbs["after_gbuffer_ms"]["median"].as_f64().unwrap();
    let gbuffer = gbs["passes"][0]["ms"]["median"].as_f64().unwrap();
    assert!(after > 0.0 && after <= gbs["frame_ms"]["median"].as_f64().unwrap(), "{gbs}");
    let rate = gbs["gbuffer_triangles_per_s"].as_f64().unwrap();
    assert!((rate - gbs["triangles"].as_f64().unwrap() / (gbuffer * 1e-3)).abs() <= 1e-6 * rate, "{gbs}");
    let original = records.iter().find(|r| r["technique"] == "none").unwrap();
    assert!(original["kernel"].is_null());
    // The cells of a model and size are interleaved: GBS's FPS against RS's from the pairs
    // of frames, with an interval, and the original against its own second measurement
    // (the A/A control). Caught: the partner's index taken from the wrong cell (a GBS cell
    // against itself reads exactly 1 with a zero-width interval).
    for r in records.iter().filter(|r| r["technique"] == "gbs") {
        let pair = &r["pair_ratio"];
        assert_eq!(pair["against"], "rs", "{r}");
        let (estimate, ci) = (pair["fps_ratio"]["estimate"].as_f64().unwrap(), &pair["fps_ratio"]["ci95"]);
        assert!(estimate > 0.0 && ci[0].as_f64().unwrap() <= estimate && estimate <= ci[1].as_f64().unwrap(), "{r}");
    }
    assert_eq!(original["pair_ratio"]["against"], "itself", "{original}");
    assert!(records.iter().all(|r| r["technique"] == "rs" || r["pair_ratio"].is_object()));
    assert!(gbs["frame_ms"]["ci95"].as_array().is_some_and(|ci| ci.len() == 2), "{gbs}");
    // The run's conditions, one per model and size.
    let conditions = json["conditions"].as_array().unwrap();
    assert_eq!(conditions.len(), 2, "{conditions:?}");
    assert!(conditions[0]["cpus"].as_u64().unwrap() >= 1 && conditions[0]["load_before"].is_array());
    // The peer's reports, one per size, each beside the G-buffer it was given.
    let peers = json["peer"].as_array().unwrap();
    assert_eq!(peers.len(), 2, "{peers:?}");
    assert_eq!((peers[1]["width"].as_u64(), peers[1]["median_ms"].as_f64()), (Some(1024), Some(64.0)));
    assert!(dir.join(peers[0]["gbuffer"].as_str().unwrap()).is_file());
    let md = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    assert!(md.contains("| sphere |") && md.contains("k=7 GBS/RS") && md.contains("G-buffer Mtri/s"), "{md}");
    let section =
        md.split("## gbshade after the G-buffer vs the numpy + OpenCV peer").nth(1).expect("the peer section");
    let row = section.lines().find(|l| l.starts_with("| sphere | 800x600 | fused |")).expect("the 800x600 row");
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let gbs800 = records.iter().find(|r| r["technique"] == "gbs" && r["kernel"] == 5 && r["width"] == 800).unwrap();
    let ratio = 40.0 / gbs800["after_gbuffer_ms"]["median"].as_f64().unwrap();
    assert_eq!(cells[5], "40.00 [1.00–99.00]", "{row}");
    assert_eq!(cells[6], format!("{ratio:.2}"), "{row}");
    let csv = std::fs::read_to_string(dir.join("table1.csv")).unwrap();
    assert_eq!(csv.lines().count(), 15);
    for stem in ["growth-triangles", "growth-pixels", "growth-kernel", "table1-passes"] {
        for ext in ["csv", "png", "svg"] {
            let path = dir.join(format!("{stem}.{ext}"));
            assert!(path.metadata().map(|m| m.len() > 0).unwrap_or(false), "{} missing", path.display());
        }
    }
    let chart = image::open(dir.join("growth-kernel.png")).unwrap();
    assert_eq!((chart.width(), chart.height()), (960, 600));
}

/// One CSV line's fields, quotes ("a, b" and "" inside) undone.
fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}
