//! The paper's Table 1 (section 8.1): model x image size x kernel x {RS, GBS}, plus the
//! original shading per model and size, Blinn-Phong, one directional light, every other
//! parameter at its default; written as table1.json, table1.csv and table1.md (ours and
//! the paper's FPS side by side).

use super::conditions::Conditions;
use super::interleave;
use super::models::{check_models, ModelSpec};
use super::peer::{PeerCells, PeerRecord};
use super::{measure_interleaved, progress, records_csv, write_text, LoadedModel, PairRatio, Record};
use crate::error::{Error, Result};
use crate::params::{Limits, PassLayout, RenderParams, Technique};
use crate::renderer::{Renderer, RunOptions};
use crate::scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The paper's Table 1 (from docs/paper-table1.csv, built in so a run needs no checkout).
const PAPER_CSV: &str = include_str!("../../docs/paper-table1.csv");

/// What a Table 1 sweep renders.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// No progress bar (`gbshade -q bench`).
    pub quiet: bool,
    /// The models, each rendered at every cell.
    pub models: Vec<ModelSpec>,
    /// The image sizes, width x height in pixels.
    pub sizes: Vec<(u32, u32)>,
    /// The curvature kernel sizes.
    pub kernels: Vec<u32>,
    /// The techniques rendered at each kernel (RS and GBS for the paper's sweep).
    pub techniques: Vec<Technique>,
    /// Also the original shading (no kernel) once per model and size.
    pub original: bool,
    /// The pass layout of every cell.
    pub passes: PassLayout,
    /// Warm-up and measured frames per cell, for the probes measured per cell (the floor,
    /// each pass alone).
    pub run: RunOptions,
    /// How each group of cells is measured: warm-up and measured rounds, precision.
    pub settings: interleave::Settings,
}

impl Sweep {
    /// The cells the numpy + OpenCV peer runs on: this sweep's models and sizes.
    pub fn peer_cells(&self) -> PeerCells {
        PeerCells { models: self.models.clone(), sizes: self.sizes.clone(), passes: self.passes, run: self.run }
    }

    /// The paper's sweep.
    pub fn full(models: Vec<ModelSpec>, frames: u32, warmup: u32) -> Sweep {
        Sweep {
            quiet: false,
            models,
            sizes: vec![(800, 600), (1024, 768)],
            kernels: vec![3, 5, 7],
            techniques: vec![Technique::Rs, Technique::Gbs],
            original: true,
            passes: RenderParams::default().passes,
            run: RunOptions { warmup, frames, read_buffers: false, stats: false },
            settings: interleave::Settings { warmup, frames, ..Default::default() },
        }
    }

    /// The reduced sweep: both sizes, kernels 3 and 7 (the ends of the paper's range).
    pub fn quick(models: Vec<ModelSpec>, frames: u32, warmup: u32) -> Sweep {
        Sweep { kernels: vec![3, 7], ..Sweep::full(models, frames, warmup) }
    }

    /// Each cell's parameters, in the order they run (one model's cells together, so each
    /// model is loaded once).
    pub fn cells(&self) -> Vec<RenderParams> {
        let mut cells = Vec::new();
        for &(width, height) in &self.sizes {
            if self.original {
                let passes = self.passes;
                let original = RenderParams { width, height, technique: Technique::None, passes, ..Default::default() };
                cells.push(super::paper_estimator(original));
            }
            for &kernel in &self.kernels {
                for &technique in &self.techniques {
                    let mut params =
                        RenderParams { width, height, technique, passes: self.passes, ..Default::default() };
                    params.enhancement.kernel = kernel;
                    cells.push(super::paper_estimator(params));
                }
            }
        }
        cells
    }

    /// How many cells the sweep renders: every model times every cell's parameters.
    pub fn cell_count(&self) -> usize {
        self.models.len() * self.cells().len()
    }
}

/// Renders every cell of `sweep`, one model at a time, with a progress bar. The cells of
/// one model and size are measured together in interleaved rounds (bench::interleave),
/// with the original shading twice (an A/A control): GBS's FPS against RS's at each
/// kernel, a comparison technique's against GBS's and the control's come from the pairs of
/// each round (Record::pair_ratio). Returns the records and each group's conditions.
pub fn run(renderer: &mut Renderer, sweep: &Sweep) -> Result<(Vec<Record>, Vec<Conditions>)> {
    check_models(&sweep.models)?;
    let cells = sweep.cells();
    for params in &cells {
        params.validate()?;
    }
    let bar = progress(sweep.cell_count(), "table1", sweep.quiet);
    let mut records = Vec::new();
    let mut conditions = Vec::new();
    for spec in &sweep.models {
        bar.set_message(format!("loading {}", spec.path));
        let mesh = scene::load_model_with_limits(&spec.path, &Limits::default())?;
        for params in &cells {
            renderer.check_memory(&mesh, params, false, &Limits::default())?;
        }
        let model = LoadedModel::upload(renderer, &spec.label, &spec.path, &mesh)?;
        drop(mesh);
        for &(width, height) in &sweep.sizes {
            let mut group: Vec<RenderParams> =
                cells.iter().filter(|p| (p.width, p.height) == (width, height)).cloned().collect();
            // The control: the original again, a cell that cannot differ from itself.
            let control = group.iter().position(|p| p.technique == Technique::None);
            if let Some(i) = control {
                group.push(group[i].clone());
            }
            bar.set_message(format!("{} {width}x{height}: {} cells interleaved", spec.label, group.len()));
            let cells_of: Vec<(&LoadedModel, RenderParams)> = group.iter().map(|p| (&model, p.clone())).collect();
            let (mut measured_records, measured, c) =
                measure_interleaved(renderer, &cells_of, &sweep.settings, &sweep.run)?;
            conditions.push(c);
            let cells_here = group.len() - control.map_or(0, |_| 1);
            measured_records.truncate(cells_here);
            for (i, (params, mut record)) in group.iter().zip(measured_records).enumerate() {
                let partner = match params.technique {
                    Technique::None => control.map(|_| (group.len() - 1, "itself")),
                    Technique::Gbs => find_cell(&group, Technique::Rs, params).map(|j| (j, "rs")),
                    Technique::Rs => None,
                    _ => find_cell(&group, Technique::Gbs, params).map(|j| (j, "gbs")),
                };
                record.pair_ratio = partner.map(|(j, against)| PairRatio {
                    against: against.to_string(),
                    // FPS ratio: the partner's frame over this cell's, pair by pair.
                    fps_ratio: measured.ratio(i, j),
                });
                records.push(record);
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    Ok((records, conditions))
}

/// The cell of `group` with `technique` at `like`'s kernel (or the first such cell for a
/// technique that runs no curvature).
fn find_cell(group: &[RenderParams], technique: Technique, like: &RenderParams) -> Option<usize> {
    group
        .iter()
        .position(|p| p.technique == technique && p.enhancement.kernel == like.enhancement.kernel)
        .or_else(|| group.iter().position(|p| p.technique == technique))
}

/// Writes table1.json, table1.csv and table1.md in `dir` and returns their paths; with
/// peer records, table1.json lists them and table1.md compares them (super::peer).
pub fn write(
    dir: &Path,
    records: &[Record],
    conditions: &[Conditions],
    note: &str,
    peers: &[PeerRecord],
) -> Result<Vec<PathBuf>> {
    let mut json = serde_json::json!({
        "what": "gbshade bench --table1: the paper's Table 1 sweep (Blinn-Phong, one directional light, defaults otherwise)",
        "note": note,
        "timing": "GPU ms from timestamps after each pass (a pass runs from the previous pass's end to its own end); \
                   median with its 95 % interval (order statistics), p5, p95 over the measured frames; fps = 1000 / \
                   median frame ms; cpu_wall_ms: submit to fence",
        "measurement": "the cells of one model and size measured together in interleaved rounds (each round renders \
                        every cell once, in an order drawn afresh), the original shading twice as an A/A control; \
                        pair_ratio: FPS against the cell named, the median over rounds of the pair's frame-time \
                        ratio, with its 95 % interval",
        "conditions": conditions,
        "records": records,
    });
    if !peers.is_empty() {
        json["peer_note"] = super::peer::PEER_NOTE.into();
        json["peer"] = serde_json::to_value(peers).map_err(|e| Error::Output(format!("table1.json: {e}")))?;
    }
    let paths = [dir.join("table1.json"), dir.join("table1.csv"), dir.join("table1.md")];
    let text = serde_json::to_string_pretty(&json).map_err(|e| Error::Output(format!("table1.json: {e}")))?;
    write_text(&paths[0], &(text + "\n"))?;
    write_text(&paths[1], &records_csv(records))?;
    let mut md = markdown(records, note);
    if !conditions.is_empty() {
        md += "\n## Conditions, per model and size (in order)\n\n";
        for c in conditions {
            md += &format!("- {}\n", c.summary().replace('\n', "\n  "));
        }
    }
    write_text(&paths[2], &(md + &super::peer::markdown(records, peers)))?;
    Ok(paths.to_vec())
}

/// One row of the paper's Table 1.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperRow {
    /// The paper's model name.
    pub model: String,
    /// The model's vertex count, as the paper gives it.
    pub vertices: u64,
    /// The model's triangle count, as the paper gives it.
    pub triangles: u64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The curvature kernel size.
    pub kernel: u32,
    /// Radiance Scaling's frames per second in the paper.
    pub rs_fps: f64,
    /// Geometry-based Shading's frames per second in the paper.
    pub gbs_fps: f64,
}

/// The paper's rows, parsed from the built-in CSV (`#` lines are comments).
pub fn paper_rows() -> Vec<PaperRow> {
    PAPER_CSV
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("model,") && !l.trim().is_empty())
        .filter_map(|line| {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            if f.len() != 8 {
                return None;
            }
            Some(PaperRow {
                model: f[0].to_string(),
                vertices: f[1].parse().ok()?,
                triangles: f[2].parse().ok()?,
                width: f[3].parse().ok()?,
                height: f[4].parse().ok()?,
                kernel: f[5].parse().ok()?,
                rs_fps: f[6].parse().ok()?,
                gbs_fps: f[7].parse().ok()?,
            })
        })
        .collect()
}

/// Table 1 laid out as in the paper (rows model x size, columns kernel x technique), each
/// cell "ours / paper", then each cell's per-pass GPU times.
pub fn markdown(records: &[Record], note: &str) -> String {
    let paper = paper_rows();
    let mut models: Vec<&Record> = Vec::new(); // first record of each model, in order
    let mut sizes: Vec<(u32, u32)> = Vec::new();
    let mut kernels: Vec<u32> = Vec::new();
    for r in records {
        if !models.iter().any(|m| m.model == r.model) {
            models.push(r);
        }
        if !sizes.contains(&(r.width, r.height)) {
            sizes.push((r.width, r.height));
        }
        if let Some(k) = r.kernel {
            if !kernels.contains(&k) {
                kernels.push(k);
            }
        }
    }
    kernels.sort();
    // The comparison techniques (`bench --techniques`) besides the paper's two: a column
    // each per kernel, ours alone (the paper has none), with its FPS against GBS's.
    let mut others: Vec<&str> = Vec::new();
    for r in records {
        let t = r.technique.as_str();
        if !["none", "rs", "gbs"].contains(&t) && !others.contains(&t) {
            others.push(t);
        }
    }
    let find = |model: &str, (w, h): (u32, u32), technique: &str, kernel: Option<u32>| {
        records.iter().find(|r| {
            r.model == model && r.width == w && r.height == h && r.technique == technique && r.kernel == kernel
        })
    };
    let paper_row = |model: &str, (w, h): (u32, u32), k: u32| {
        paper.iter().find(|p| p.model == model && p.width == w && p.height == h && p.kernel == k)
    };
    let mut md = String::new();
    let first = records.first();
    let _ = writeln!(md, "# Table 1: frames per second, ours / the paper's\n");
    if let Some(r) = first {
        let _ = writeln!(
            md,
            "Ours: {} ({}), {} measured frames after {} warm-up frames per cell; FPS = 1000 / median GPU frame ms. \
             The paper: AMD FirePro W2100, i7-4790. Each cell reads ours / the paper's; GBS/RS is the ratio of the \
             two FPS (below 1: GBS slower). The paper has no column for the original shading. Where the cells of a \
             model and size were measured together in interleaved rounds, a ratio is the median over rounds of \
             the pair's ratio with its 95 % interval in brackets, marked (unresolved) when the interval holds 1; \
             the A/A control is the original shading against its own second measurement in the same rounds: an \
             interval that holds 1 says the measurement itself is unbiased.",
            r.device, r.driver, r.frames, r.warmup
        );
    }
    if !note.is_empty() {
        let _ = writeln!(md, "\n{note}");
    }
    md.push('\n');
    let has_control = records.iter().any(|r| r.technique == "none" && r.pair_ratio.is_some());
    let mut header = vec!["Model".to_string(), "Vertices / triangles".into(), "Size".into(), "Original".into()];
    if has_control {
        header.push("A/A control".into());
    }
    for k in &kernels {
        header.extend([format!("k={k} RS"), format!("k={k} GBS"), format!("k={k} GBS/RS")]);
        header.extend(others.iter().map(|t| format!("k={k} {t} (/GBS)")));
    }
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(md, "|{}", header.iter().map(|_| "---|").collect::<String>());
    let fps = |v: Option<f64>| v.map(format_fps).unwrap_or_else(|| "–".into());
    let ratio = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "–".into());
    for m in &models {
        for &size in &sizes {
            let paper_counts = paper
                .iter()
                .find(|p| p.model == m.model)
                .map(|p| format!(" (paper {} / {})", thousands(p.vertices), thousands(p.triangles)))
                .unwrap_or_default();
            let mut row = vec![
                m.model.clone(),
                format!("{} / {}{paper_counts}", thousands(m.vertices as u64), thousands(m.triangles as u64)),
                format!("{}x{}", size.0, size.1),
                format!("{} / –", fps(find(&m.model, size, "none", None).map(|r| r.fps))),
            ];
            if has_control {
                let control = find(&m.model, size, "none", None).and_then(|r| r.pair_ratio.as_ref());
                row.push(control.map(|c| c.fps_ratio.format(3)).unwrap_or_else(|| "–".into()));
            }
            for &k in &kernels {
                let rs = find(&m.model, size, "rs", Some(k)).map(|r| r.fps);
                let gbs = find(&m.model, size, "gbs", Some(k)).map(|r| r.fps);
                let p = paper_row(&m.model, size, k);
                row.push(format!("{} / {}", fps(rs), fps(p.map(|p| p.rs_fps))));
                row.push(format!("{} / {}", fps(gbs), fps(p.map(|p| p.gbs_fps))));
                // From the pairs of frames when the cells were interleaved, with its interval.
                let gbs_cell = find(&m.model, size, "gbs", Some(k));
                let ours = match gbs_cell.and_then(|r| r.pair_ratio.as_ref()) {
                    Some(pr) => pr.fps_ratio.format(3),
                    None => ratio(rs.zip(gbs).map(|(rs, gbs)| gbs / rs)),
                };
                row.push(format!("{ours} / {}", ratio(p.map(|p| p.gbs_fps / p.rs_fps))));
                for t in &others {
                    // A technique that runs no curvature has no kernel: its one cell a size
                    // fills every kernel's column.
                    let cell = find(&m.model, size, t, Some(k)).or_else(|| find(&m.model, size, t, None));
                    let fps_t = cell.map(|r| r.fps);
                    let to_gbs = match cell.and_then(|r| r.pair_ratio.as_ref()) {
                        Some(pr) => pr.fps_ratio.format(3),
                        None => ratio(fps_t.zip(gbs).map(|(t, gbs)| t / gbs)),
                    };
                    row.push(format!("{} ({to_gbs})", fps(fps_t)));
                }
            }
            let _ = writeln!(md, "| {} |", row.join(" | "));
        }
    }

    // The breakdown: every pass of every cell (with the floor and alone columns when the
    // frame side measures them).
    let pass_names = super::pass_order(records);
    let has_floor = records.iter().any(|r| r.floor_ms.is_some());
    let has_alone = records.iter().any(|r| r.passes.iter().any(|p| p.alone_ms.is_some()));
    let _ = writeln!(md, "\n## GPU milliseconds per pass (median, p5 to p95 in brackets)\n");
    let mut legend = vec!["Each pass runs from the previous pass's end timestamp to its own (the barrier before a pass counts toward it), so the passes add up to the frame.".to_string()];
    legend.push("CPU wall: submit to fence, per frame.".into());
    legend.push("G-buffer Mtri/s: triangles / median gbuffer seconds, in millions.".into());
    if has_floor {
        legend.push("floor: a fullscreen compute pass reading and writing one G-buffer-sized image; xN: the pass's median as a multiple of it.".into());
    }
    if has_alone {
        legend.push("alone: the pass recorded and timed by itself.".into());
    }
    let _ = writeln!(md, "{}\n", legend.join(" "));
    let mut header: Vec<String> = ["Model", "Size", "Technique", "k"].map(String::from).to_vec();
    header.extend(pass_names.iter().map(|n| n.to_string()));
    header.extend(["frame".to_string(), "CPU wall".into(), "G-buffer Mtri/s".into()]);
    if has_floor {
        header.push("floor".into());
    }
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(md, "|{}", header.iter().map(|_| "---|").collect::<String>());
    for r in records {
        let mut row = vec![
            r.model.clone(),
            format!("{}x{}", r.width, r.height),
            r.technique.clone(),
            r.kernel.map(|k| k.to_string()).unwrap_or_else(|| "–".into()),
        ];
        for name in &pass_names {
            row.push(match r.pass(name) {
                None => "–".into(),
                Some(p) => {
                    let mut cell = format!("{:.2} [{:.2}–{:.2}]", p.ms.median, p.ms.p5, p.ms.p95);
                    if let Some(x) = p.x_floor {
                        let _ = write!(cell, " x{x:.1}");
                    }
                    if let Some(a) = p.alone_ms {
                        let _ = write!(cell, " alone {:.2}", a.median);
                    }
                    cell
                }
            });
        }
        row.push(format!(
            "{:.2} [{:.2}–{:.2}] (95 % CI {:.2}–{:.2})",
            r.frame_ms.median, r.frame_ms.p5, r.frame_ms.p95, r.frame_ms.ci95[0], r.frame_ms.ci95[1]
        ));
        row.push(format!("{:.2}", r.cpu_wall_ms.median));
        row.push(r.gbuffer_triangles_per_s.map(|t| format!("{:.2}", t * 1e-6)).unwrap_or_else(|| "–".into()));
        if has_floor {
            row.push(r.floor_ms.map(|f| format!("{:.3}", f.median)).unwrap_or_else(|| "–".into()));
        }
        let _ = writeln!(md, "| {} |", row.join(" | "));
    }
    md
}

/// FPS with the precision that matters at its size (lavapipe runs at a few FPS).
fn format_fps(fps: f64) -> String {
    if fps >= 100.0 {
        format!("{fps:.0}")
    } else if fps >= 10.0 {
        format!("{fps:.1}")
    } else {
        format!("{fps:.2}")
    }
}

fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::PassRecord;

    #[test]
    fn the_paper_table_parses_whole() {
        let rows = paper_rows();
        assert_eq!(rows.len(), 24);
        assert_eq!(rows[0].model, "Elephant");
        assert_eq!((rows[0].rs_fps, rows[0].gbs_fps), (490.0, 486.0));
    }

    fn record(technique: &str, kernel: Option<u32>, fps: f64) -> Record {
        let spread = serde_json::json!({ "median": 1000.0 / fps, "p5": 0.0, "p95": 0.0 });
        serde_json::from_value(serde_json::json!({
            "model": "Elephant", "model_path": "m.glb", "vertices": 3, "triangles": 1, "width": 800, "height": 600,
            "kernel": kernel, "technique": technique, "frames": 1, "warmup": 0, "frame_ms": spread, "fps": fps,
            "passes": [], "cpu_wall_ms": spread, "device": "d", "driver": "v",
        }))
        .unwrap()
    }

    #[test]
    fn a_comparison_technique_gets_a_column_per_kernel_with_its_ratio_to_gbs() {
        let records = [
            record("none", None, 100.0),
            record("rs", Some(3), 50.0),
            record("gbs", Some(3), 40.0),
            record("exaggerated", Some(3), 20.0),
            record("gradient", None, 10.0),
        ];
        let md = markdown(&records, "");
        let header = md.lines().find(|l| l.starts_with("| Model |")).unwrap();
        assert!(header.ends_with("| k=3 GBS/RS | k=3 exaggerated (/GBS) | k=3 gradient (/GBS) |"), "{header}");
        let row = md.lines().find(|l| l.starts_with("| Elephant |")).unwrap();
        // 20 FPS against GBS's 40: half (a swapped ratio would read 2.000); gradient, which
        // runs no curvature and so has no kernel, fills the kernel's column all the same.
        assert!(row.ends_with("| 20.0 (0.500) | 10.0 (0.250) |"), "{row}");
        // Without it, the paper's columns alone.
        let paper_only = markdown(&records[..3], "");
        assert!(!paper_only.contains("exaggerated"));
    }

    /// bench --stats: each pass's counters survive table1.json's round trip and become
    /// the pass's counter columns in table1.csv, empty for a record that did not count.
    /// Catches: the counters dropped by serde (a missing derive or skip), their columns
    /// out of step with the header (tried: the counter values pushed before the pass's
    /// times: the gbuffer_ms_median column read 921600, the first counter).
    #[test]
    fn a_pass_counters_go_to_the_json_and_the_csv() {
        let counters = crate::gpu::PassCounters::from_results([921600, 307200, 197310, 307200, 307200, 4040208, 0]);
        let spread = serde_json::json!({ "median": 2.0, "p5": 1.0, "p95": 3.0 });
        let mut counted = record("gbs", Some(3), 40.0);
        counted.passes = vec![PassRecord {
            name: "gbuffer".into(),
            ms: serde_json::from_value(spread).unwrap(),
            alone_ms: None,
            x_floor: None,
            counters: Some(counters),
        }];
        let mut plain = counted.clone();
        plain.passes[0].counters = None;
        let json = serde_json::to_value(&counted).unwrap();
        assert_eq!(json["passes"][0]["counters"]["input_assembly_primitives"], 307200);
        assert!(serde_json::to_value(&plain).unwrap()["passes"][0].get("counters").is_none());
        let back: Record = serde_json::from_value(json).unwrap();
        assert_eq!(back.passes[0].counters, Some(counters));
        let csv = records_csv(&[counted, plain]);
        let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
        let at = |name: &str| rows[0].iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name}: {csv}"));
        assert_eq!(rows[1][at("gbuffer_ms_median")], "2.0000");
        assert_eq!(rows[1][at("gbuffer_ia_primitives")], "307200");
        assert_eq!(rows[1][at("gbuffer_fs_invocations")], "4040208");
        assert_eq!(rows[2][at("gbuffer_ia_primitives")], "", "a cell that did not count");
        assert!(rows.iter().all(|r| r.len() == rows[0].len()), "{csv}");
        assert!(!records_csv(&[plain_only()]).contains("_ia_"), "no counter columns without --stats");
    }

    /// A record of one pass that did not count.
    fn plain_only() -> Record {
        let mut r = record("rs", Some(3), 50.0);
        let ms = serde_json::from_value(serde_json::json!({ "median": 2.0, "p5": 1.0, "p95": 3.0 })).unwrap();
        r.passes = vec![PassRecord { name: "gbuffer".into(), ms, alone_ms: None, x_floor: None, counters: None }];
        r
    }

    #[test]
    fn thousands_groups_digits() {
        assert_eq!(thousands(345944), "345,944");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
    }
}
