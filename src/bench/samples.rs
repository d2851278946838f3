//! `render --timings-out FILE.json|.csv`: every measured frame's GPU pass times, GPU frame
//! time and CPU submit-to-fence wall time, and their statistics.

use super::Spread;
use crate::error::{Error, Result};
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
    /// The GPU's name.
    pub device: &'a str,
    /// The driver's own description.
    pub driver: &'a str,
    /// Frames rendered before the measured ones and not measured.
    pub warmup: u32,
}

/// The samples and their statistics as JSON.
pub fn json(out: &RenderOutput, context: &Context) -> serde_json::Value {
    let samples: Vec<serde_json::Value> = out
        .frame_times
        .iter()
        .zip(&out.wall_ms)
        .enumerate()
        .map(|(i, (f, wall))| {
            // An array, not a map, so the passes keep the frame's order.
            let passes: Vec<serde_json::Value> =
                f.passes.iter().map(|p| serde_json::json!({ "name": p.name, "ms": p.ms })).collect();
            serde_json::json!({ "frame": i, "frame_ms": f.frame_ms, "cpu_wall_ms": wall, "passes": passes })
        })
        .collect();
    serde_json::json!({
        "model": context.model,
        "triangles": context.triangles,
        "width": out.width,
        "height": out.height,
        "device": context.device,
        "driver": context.driver,
        "warmup": context.warmup,
        "frames": out.frame_times.len(),
        "timing": "GPU ms from timestamps (a pass runs from the previous pass's end to its own end); cpu_wall_ms: submit to fence",
        "samples": samples,
        "stats": {
            "passes": out
                .timings
                .passes
                .iter()
                .map(|(n, s)| serde_json::json!({ "name": n, "ms": Spread::from(*s) }))
                .collect::<Vec<_>>(),
            "frame_ms": Spread::from(out.timings.frame),
            "cpu_wall_ms": Spread::of(&out.wall_ms),
            "fps": 1000.0 / out.timings.frame.median.max(1e-9),
        },
    })
}

/// The samples as CSV, one row per measured frame (`frame` 0, 1, ...), then three rows of
/// statistics whose `frame` is median, p5 and p95.
pub fn csv(out: &RenderOutput) -> String {
    let names: Vec<&str> = out.timings.passes.iter().map(|(n, _)| n.as_str()).collect();
    let mut text = String::from("frame,frame_ms,cpu_wall_ms");
    for name in &names {
        text += &format!(",{name}_ms");
    }
    text.push('\n');
    for (i, (f, wall)) in out.frame_times.iter().zip(&out.wall_ms).enumerate() {
        text += &format!("{i},{:.4},{:.4}", f.frame_ms, wall);
        for p in &f.passes {
            text += &format!(",{:.4}", p.ms);
        }
        text.push('\n');
    }
    let wall = Spread::of(&out.wall_ms);
    let frame = Spread::from(out.timings.frame);
    for (label, pick) in [("median", 0usize), ("p5", 1), ("p95", 2)] {
        let at = |s: &Spread| [s.median, s.p5, s.p95][pick];
        text += &format!("{label},{:.4},{:.4}", at(&frame), at(&wall));
        for (_, s) in &out.timings.passes {
            text += &format!(",{:.4}", at(&Spread::from(*s)));
        }
        text.push('\n');
    }
    text
}

/// Writes the samples of `out` to `path` in the format its extension names.
pub fn write(path: &Path, out: &RenderOutput, context: &Context) -> Result<()> {
    match Format::of(path)? {
        Format::Json => crate::output::write_json(path, &json(out, context)),
        Format::Csv => super::write_text(path, &csv(out)),
    }
}
