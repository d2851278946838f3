//! The numpy + OpenCV peer (`tools/peer-opencv`): what a user would write on the CPU
//! instead of gbshade's passes after the G-buffer. For each model and size of a Table 1
//! sweep, gbshade renders the default GBS cell at the peer's kernel once with its buffers
//! read back, writes the G-buffer as `render --dump` does (normal.exr), and runs the peer on
//! it; the peer times its own post-process and prints one JSON line. table1.md then sets
//! the peer's median beside gbshade's `after_gbuffer_ms` of the same cell.
//!
//! The peer is optional: when it cannot run (no python3, no venv module, no pip or no
//! network for its first install, a failure of its own), the bench says why and goes on
//! without the peer section.

use super::models::ModelSpec;
use super::Record;
use crate::error::Result;
use crate::output;
use crate::params::{Limits, PassLayout, RenderParams, Technique};
use crate::renderer::{Renderer, RunOptions};
use crate::scene;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The derivative filter size the peer implements (it is written for gbshade's defaults).
pub const PEER_KERNEL: u32 = 5;

/// What the peer prints on stdout (its last line).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PeerReport {
    /// Width of the G-buffer the peer read, pixels.
    pub width: u32,
    /// Height of the G-buffer the peer read, pixels.
    pub height: u32,
    /// Median CPU time of the peer's post-process, milliseconds.
    pub median_ms: f64,
    /// 5th percentile of the peer's post-process time, milliseconds.
    pub p5_ms: f64,
    /// 95th percentile of the peer's post-process time, milliseconds.
    pub p95_ms: f64,
    /// Timed runs the statistics are over.
    pub runs: u32,
    /// numpy's version.
    pub numpy: String,
    /// OpenCV's version.
    pub opencv: String,
    /// OpenCV's worker threads.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<u32>,
    /// The Python interpreter's version.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub python: Option<String>,
}

/// One peer run: the cell it stands beside and what the peer reported.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PeerRecord {
    /// The label of the cell's model.
    pub model: String,
    /// What was loaded: a file path or builtin:NAME.
    pub model_path: String,
    /// The curvature kernel size of the cell (PEER_KERNEL).
    pub kernel: u32,
    /// The G-buffer it read (normal.exr) and the image it wrote, relative to the bench folder.
    pub gbuffer: String,
    /// The image the peer wrote (peer.png), relative to the bench folder.
    pub image: String,
    /// What the peer printed, its fields flattened into the record.
    #[serde(flatten)]
    pub report: PeerReport,
}

/// The peer's command: `tools/peer-opencv` of this checkout when it is there (a binary run
/// from target/ finds it wherever the working directory is), else the relative path.
pub fn default_command() -> PathBuf {
    let checkout = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/peer-opencv");
    if checkout.is_file() {
        checkout
    } else {
        PathBuf::from("tools/peer-opencv")
    }
}

/// The peer's report from its stdout: the last non-empty line, one JSON object.
pub fn parse_report(stdout: &str) -> std::result::Result<PeerReport, String> {
    let line = stdout.lines().rev().find(|l| !l.trim().is_empty()).ok_or("it printed nothing on stdout")?;
    let report: PeerReport =
        serde_json::from_str(line.trim()).map_err(|e| format!("its output is not the peer's JSON ({e}): {line:?}"))?;
    let times = [report.median_ms, report.p5_ms, report.p95_ms];
    if times.iter().any(|t| !t.is_finite() || *t < 0.0) || report.runs == 0 {
        return Err(format!("its report has no usable times: {line:?}"));
    }
    Ok(report)
}

/// Runs `command GBUFFER --runs N --warmup W --out IMAGE` and parses its report; every
/// failure is a message saying what to install or look at.
pub fn run_peer(
    command: &Path,
    gbuffer: &Path,
    image: &Path,
    runs: u32,
    warmup: u32,
) -> std::result::Result<PeerReport, String> {
    let out = Command::new(command)
        .arg(gbuffer)
        .args(["--runs", &runs.to_string(), "--warmup", &warmup.to_string(), "--out"])
        .arg(image)
        .output()
        .map_err(|e| {
            format!("cannot run {}: {e} (the peer is a python3 script: is python3 installed?)", command.display())
        })?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let tail: Vec<&str> = stderr.lines().rev().take(6).collect::<Vec<_>>().into_iter().rev().collect();
        let hint = match out.status.code() {
            // /usr/bin/env's code when it does not find the interpreter.
            Some(127) => " (python3 not found: install python3)",
            Some(3) => {
                " (it could not make its numpy + OpenCV environment: python3-venv, pip and PyPI are needed once)"
            }
            _ => "",
        };
        return Err(format!(
            "{} exited with {}{hint}: {}",
            command.display(),
            out.status.code().map(|c| c.to_string()).unwrap_or_else(|| "a signal".into()),
            tail.join(" | ")
        ));
    }
    parse_report(&String::from_utf8_lossy(&out.stdout)).map_err(|e| format!("{}: {e}", command.display()))
}

/// The peer runs of a sweep, or why there are none.
pub enum PeerOutcome {
    /// The peer ran on every cell: one record each.
    Ran(Vec<PeerRecord>),
    /// The peer could not run, and why.
    Unavailable(String),
}

/// For each model and size of `sweep`: renders the GBS cell at PEER_KERNEL once with its
/// buffers read back, writes DIR/peer/MODEL-WxH/{normal.exr, gbshade.png}, and runs the
/// peer on it (`cells.run.frames` timed runs after `cells.run.warmup`). GPU and file
/// errors are errors; the peer's own failures end the peer runs with `Unavailable`.
pub fn run(renderer: &mut Renderer, cells: &PeerCells, command: &Path, dir: &Path) -> Result<PeerOutcome> {
    let mut records = Vec::new();
    let root = dir.join("peer");
    output::prepare_dir(&root)?;
    for spec in &cells.models {
        let mesh = scene::load_model_with_limits(&spec.path, &Limits::default())?;
        let gpu_mesh = renderer.upload(&mesh)?;
        drop(mesh);
        for &(width, height) in &cells.sizes {
            let mut params = super::paper_estimator(RenderParams {
                width,
                height,
                technique: Technique::Gbs,
                passes: cells.passes,
                ..Default::default()
            });
            params.enhancement.kernel = PEER_KERNEL;
            let out = renderer.render(
                &gpu_mesh,
                &params,
                &RunOptions { warmup: 0, frames: 1, read_buffers: true, stats: false },
            )?;
            let cell = format!("{}-{width}x{height}", file_safe(&spec.label));
            let cell_dir = root.join(&cell);
            output::prepare_dir(&cell_dir)?;
            let gbuffer = cell_dir.join("normal.exr");
            let normal_depth = out.normal_depth.as_deref().expect("read_buffers reads the G-buffer");
            output::write_exr(&gbuffer, width, height, normal_depth)?;
            output::write_png(&cell_dir.join("gbshade.png"), width, height, &out.color)?;
            let image = cell_dir.join("peer.png");
            crate::error::eprint_line(&format!("peer: {} {width}x{height}", spec.label));
            match run_peer(command, &gbuffer, &image, cells.run.frames, cells.run.warmup) {
                Ok(report) => records.push(PeerRecord {
                    model: spec.label.clone(),
                    model_path: spec.path.clone(),
                    kernel: PEER_KERNEL,
                    gbuffer: format!("peer/{cell}/normal.exr"),
                    image: format!("peer/{cell}/peer.png"),
                    report,
                }),
                Err(why) => return Ok(PeerOutcome::Unavailable(why)),
            }
        }
    }
    Ok(PeerOutcome::Ran(records))
}

fn file_safe(label: &str) -> String {
    label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// Where the peer runs: the models and sizes of a Table 1 sweep, its pass layout and its
/// warm-up and measured frames (the sweep's own values: bench::table1 is above this module).
#[derive(Clone, Debug)]
pub struct PeerCells {
    /// The models.
    pub models: Vec<ModelSpec>,
    /// The image sizes, width x height in pixels.
    pub sizes: Vec<(u32, u32)>,
    /// The pass layout of gbshade's cell.
    pub passes: PassLayout,
    /// Warm-up and measured runs of the peer.
    pub run: RunOptions,
}

/// What table1.json says about the peer records.
pub const PEER_NOTE: &str = "tools/peer-opencv (numpy + OpenCV, CPU) on the G-buffer of the GBS cell at kernel 5: \
    masked Gaussian blur (sigma 1), eq. 5, D, its Hessian by the 5x5 derivative filter, k = tanh(8 trace) w, \
    P and Theta per lobe, Blinn-Phong with one light and view vector (0, 0, 1), sRGB RGBA8; without the depth-aware \
    blur and the relative-depth test between taps. median_ms etc.: its post-process alone (no file reading), \
    over the bench's --frames runs after --warmup";

/// table1.md's section: per model and size, gbshade's GPU ms after the G-buffer (GBS at the
/// peer's kernel, one row per pass layout in `records`), the peer's CPU ms, their ratio.
pub fn markdown(records: &[Record], peers: &[PeerRecord]) -> String {
    let mut md = String::new();
    if peers.is_empty() {
        return md;
    }
    let _ = writeln!(md, "\n## gbshade after the G-buffer vs the numpy + OpenCV peer\n");
    let first = &peers[0].report;
    let _ = writeln!(
        md,
        "The same G-buffer (the GBS cell at k={PEER_KERNEL}), post-processed by gbshade's passes on the GPU \
         (GPU ms from the G-buffer pass's end to the frame's end, per frame) and by `tools/peer-opencv` on the CPU \
         (numpy {}, OpenCV {}, {} thread(s); its post-process alone, file reading excluded; it skips the depth-aware \
         blur and the relative-depth test, and uses the view vector (0, 0, 1)). Median [p5–p95] ms; peer / gbshade \
         above 1: the peer is slower. Both run on the same CPU cores when the device is lavapipe.\n",
        first.numpy,
        first.opencv,
        first.threads.map(|t| t.to_string()).unwrap_or_else(|| "?".into())
    );
    let _ = writeln!(md, "| Model | Size | gbshade layout | gbshade after G-buffer | peer | peer / gbshade |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    let spread = |m: f64, lo: f64, hi: f64| format!("{m:.2} [{lo:.2}–{hi:.2}]");
    for p in peers {
        let (w, h) = (p.report.width, p.report.height);
        let peer = spread(p.report.median_ms, p.report.p5_ms, p.report.p95_ms);
        let cells: Vec<&Record> = records
            .iter()
            .filter(|r| {
                r.model == p.model
                    && (r.width, r.height) == (w, h)
                    && r.technique == "gbs"
                    && r.kernel == Some(p.kernel)
                    && r.after_gbuffer_ms.is_some()
            })
            .collect();
        if cells.is_empty() {
            let _ = writeln!(md, "| {} | {w}x{h} | – | – | {peer} | – |", p.model);
        }
        for r in cells {
            let a = r.after_gbuffer_ms.expect("filtered");
            let _ = writeln!(
                md,
                "| {} | {w}x{h} | {} | {} | {peer} | {:.2} |",
                p.model,
                if r.layout.is_empty() { "?" } else { &r.layout },
                spread(a.median, a.p5, a.p95),
                p.report.median_ms / a.median.max(1e-9)
            );
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_is_the_last_json_line() {
        let out = "noise\n{\"width\": 8, \"height\": 6, \"median_ms\": 1.5, \"p5_ms\": 1.0, \"p95_ms\": 2.0, \
                   \"runs\": 3, \"numpy\": \"2.4.6\", \"opencv\": \"4.14.0\"}\n\n";
        let r = parse_report(out).unwrap();
        assert_eq!((r.width, r.height, r.runs), (8, 6, 3));
        assert_eq!(r.threads, None);
        assert!(parse_report("").unwrap_err().contains("nothing"));
        assert!(parse_report("{\"width\": 1}").unwrap_err().contains("not the peer's JSON"));
        let nan = out.replace("1.5", "-1");
        assert!(parse_report(&nan).unwrap_err().contains("no usable times"));
    }

    #[test]
    fn a_peer_that_cannot_run_says_why() {
        let (g, png) = (Path::new("normal.exr"), Path::new("peer.png"));
        let missing = run_peer(Path::new("/nonexistent/peer-opencv"), g, png, 1, 0).unwrap_err();
        assert!(missing.contains("is python3 installed"), "{missing}");
        let failing = run_peer(Path::new("false"), g, png, 1, 0).unwrap_err();
        assert!(failing.contains("exited with 1"), "{failing}");
    }
}
