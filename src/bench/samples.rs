//! `render --timings-out FILE.json|.csv`: every measured frame's GPU pass times, GPU frame
//! time and CPU submit-to-fence wall time, and their statistics, each file with what was
//! measured (model, size, technique, estimator, kernel, pass layout, style, device, frames,
//! gbshade's version) so that it can be read alone. Under `--stats`, each pass's pipeline
//! statistics too: per frame and per pass in the JSON, a column per pass and counter in
//! the CSV.

use super::Spread;
use crate::error::{Error, Result};
use crate::params::{value_name, RenderParams};
use crate::renderer::RenderOutput;
use std::path::Path;

/// The output format, from the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A .json file.
    Json,
    /// A .csv file.
    Csv,
}

impl Format {
    /// A usage error unless `path` ends in .json or .csv (checked before any GPU work).
    pub fn of(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("json") => Ok(Format::Json),
            Some("csv") => Ok(Format::Csv),
            _ => Err(Error::usage(format!("--timings-out {path:?}: expected a .json or .csv file"))),
        }
    }
}

/// What the file says about the run besides the samples.
pub struct Context<'a> {
    /// The label of the model rendered.
    pub model: &'a str,
    /// Triangles drawn.
    pub triangles: usize,
    /// The level of detail drawn (what was asked, loaded and kept), where known.
    pub lod: Option<&'a crate::scene::lod::LodReport>,
    /// The GPU's name.
    pub device: &'a str,
    /// The driver's own description.
    pub driver: &'a str,
    /// Frames rendered before the measured ones and not measured.
    pub warmup: u32,
    /// The parameters of the frames measured.
    pub params: &'a RenderParams,
    /// What the machine was doing while they were measured.
    pub conditions: &'a super::conditions::Conditions,
}

/// What was measured, as (column or key, value): the same in the CSV's leading columns and
/// the JSON's keys, so either file stands alone.
fn described(out: &RenderOutput, context: &Context) -> Vec<(&'static str, serde_json::Value)> {
    let p = context.params;
    vec![
        ("model", context.model.into()),
        ("triangles", context.triangles.into()),
        ("width", out.width.into()),
        ("height", out.height.into()),
        ("lod", context.lod.map(|l| l.lod.clone()).unwrap_or_default().into()),
        ("triangles_loaded", context.lod.map(|l| l.triangles_before).unwrap_or(context.triangles).into()),
        ("technique", value_name(p.technique).into()),
        ("estimator", value_name(p.enhancement.estimator).into()),
        ("kernel", p.enhancement.kernel.into()),
        ("passes", value_name(p.passes).into()),
        ("style", value_name(p.style.style).into()),
        ("supersample", p.supersample.into()),
        ("device", context.device.into()),
        ("driver", context.driver.into()),
        ("warmup", context.warmup.into()),
        ("frames", out.frame_times.len().into()),
        ("gbshade_version", env!("CARGO_PKG_VERSION").into()),
        ("load_before", load(context.conditions.load_before)),
        ("load_after", load(context.conditions.load_after)),
        ("cpu_model", context.conditions.cpu_model.clone().unwrap_or_default().into()),
        ("cpus", context.conditions.cpus.into()),
        ("llvmpipe_threads", context.conditions.llvmpipe_threads.clone().into()),
    ]
}

/// The 1-minute load average, or null when it could not be read.
fn load(l: Option<[f64; 3]>) -> serde_json::Value {
    l.map(|l| serde_json::Value::from(l[0])).unwrap_or(serde_json::Value::Null)
}

/// The samples and their statistics as JSON: what was measured (`described`), every
/// parameter, each measured frame, and the statistics over them.
pub fn json(out: &RenderOutput, context: &Context) -> serde_json::Value {
    let samples: Vec<serde_json::Value> = out
        .frame_times
        .iter()
        .zip(&out.wall_ms)
        .enumerate()
        .map(|(i, (f, wall))| {
            // An array, not a map, so the passes keep the frame's order.
            let passes: Vec<serde_json::Value> = f
                .passes
                .iter()
                .map(|p| match p.counters {
                    Some(c) => serde_json::json!({ "name": p.name, "ms": p.ms, "counters": c }),
                    None => serde_json::json!({ "name": p.name, "ms": p.ms }),
                })
                .collect();
            serde_json::json!({ "frame": i, "frame_ms": f.frame_ms, "cpu_wall_ms": wall, "passes": passes })
        })
        .collect();
    let mut top: serde_json::Map<String, serde_json::Value> =
        described(out, context).into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    let rest = serde_json::json!({
        "params": context.params,
        "conditions": context.conditions,
        "timing": "GPU ms from timestamps (a pass runs from the previous pass's end to its own end); cpu_wall_ms: submit to fence",
        "samples": samples,
        "stats": {
            "passes": out
                .timings
                .passes
                .iter()
                .map(|(n, s)| match out.timings.counters.iter().find(|(c, _)| c == n) {
                    Some((_, c)) => serde_json::json!({ "name": n, "ms": Spread::from(*s), "counters": c }),
                    None => serde_json::json!({ "name": n, "ms": Spread::from(*s) }),
                })
                .collect::<Vec<_>>(),
            "frame_ms": Spread::from(out.timings.frame),
            "cpu_wall_ms": Spread::of(&out.wall_ms),
            "fps": 1000.0 / out.timings.frame.median.max(1e-9),
        },
    });
    if let serde_json::Value::Object(rest) = rest {
        top.extend(rest);
    }
    if !out.timings.counters.is_empty() {
        top.insert(
            "counters".into(),
            "pipeline statistics per pass (--stats): exact counts, the same every frame; stats.passes holds the first frame's".into(),
        );
        top.insert("counters_differ".into(), out.timings.counters_differ.clone().into());
    }
    // A tiled frame: `samples` and `stats` are the tiles' sums; each tile's own statistics.
    if !out.tiles.is_empty() {
        let tiles: Vec<serde_json::Value> = out
            .tiles
            .iter()
            .map(|t| {
                let passes: Vec<serde_json::Value> = t
                    .timings
                    .passes
                    .iter()
                    .map(|(n, s)| serde_json::json!({ "name": n, "ms": Spread::from(*s) }))
                    .collect();
                serde_json::json!({ "core": t.tile.core, "rect": t.tile.rect, "frame_ms": Spread::from(t.timings.frame), "passes": passes })
            })
            .collect();
        top.insert("tiles".into(), tiles.into());
    }
    serde_json::Value::Object(top)
}

/// The samples as CSV, one row per measured frame and nothing else: what was measured
/// (model, size, technique, ... as in the JSON) in the leading columns of every row, so
/// that the files of several runs concatenate into one table; then `frame` (0, 1, ...),
/// the GPU frame ms, the CPU wall ms and each pass's GPU ms; under `--stats`, then each
/// counted pass's counters (`PASS_ia_vertices`, ..., `PASS_cs_invocations`). Statistics are
/// the JSON's (`stats`), or the reader's own over the rows.
pub fn csv(out: &RenderOutput, context: &Context) -> String {
    let described = described(out, context);
    let mut header: Vec<String> = described.iter().map(|(k, _)| k.to_string()).collect();
    header.extend(["frame", "frame_ms", "cpu_wall_ms"].map(String::from));
    header.extend(out.timings.passes.iter().map(|(n, _)| format!("{n}_ms")));
    let columns = crate::gpu::PassCounters::COLUMNS;
    header.extend(out.timings.counters.iter().flat_map(|(n, _)| columns.iter().map(move |c| format!("{n}_{c}"))));
    let leading: Vec<String> = described
        .iter()
        .map(|(_, v)| match v {
            serde_json::Value::String(s) => super::csv_field(s),
            serde_json::Value::Null => String::new(),
            other => other.to_string(),
        })
        .collect();
    let mut text = header.join(",") + "\n";
    for (i, (f, wall)) in out.frame_times.iter().zip(&out.wall_ms).enumerate() {
        let mut row = leading.clone();
        row.extend([i.to_string(), format!("{:.4}", f.frame_ms), format!("{wall:.4}")]);
        row.extend(f.passes.iter().map(|p| format!("{:.4}", p.ms)));
        if !out.timings.counters.is_empty() {
            for p in f.passes.iter().filter(|p| out.timings.counters.iter().any(|(n, _)| n == p.name)) {
                let values = p.counters.map(|c| c.values().map(|v| v.to_string())).unwrap_or_default();
                row.extend(values);
            }
        }
        text += &(row.join(",") + "\n");
    }
    text
}

/// Writes the samples of `out` to `path` in the format its extension names.
pub fn write(path: &Path, out: &RenderOutput, context: &Context) -> Result<()> {
    match Format::of(path)? {
        Format::Json => crate::output::write_json(path, &json(out, context)),
        Format::Csv => super::write_text(path, &csv(out, context)),
    }
}
