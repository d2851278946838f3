//! The viewer's live timing: the last N frames' GPU times from the frame's own timestamps
//! (`FrameTimes`, the scopes `gbshade render --timings` reports), with the viewer's own
//! scopes (present, panel) kept apart and never counted in the frame, the CPU's wall time
//! of each frame, and when it was shown. The panel draws them (`ui`) as a rolling graph and
//! a table of median and p95; `print-timings` prints the same numbers as JSON. Under
//! `--stats`, the last frame's pipeline statistics per pass too (a table under the times;
//! `counters` in the JSON): exact counts, so one frame's are the state's.

use gbshade::gpu::timing::FrameTimes;
use gbshade::gpu::{PassCounters, Stats};
use gbshade::TimingReport;
use std::collections::VecDeque;
use std::time::Instant;

/// The frames kept without --timing-frames.
pub const DEFAULT_FRAMES: usize = 120;

/// One shown frame.
struct Shown {
    times: FrameTimes,
    cpu_ms: f64,
    at: Instant,
}

/// The last `capacity` frames shown.
pub struct History {
    frames: VecDeque<Shown>,
    /// How many frames the statistics and the graph cover.
    pub capacity: usize,
}

/// The statistics of the frames a history holds.
pub struct Summary {
    /// The technique's passes and frame, as `gbshade render --timings` computes them.
    pub frame: TimingReport,
    /// The viewer's own scopes, in order: never counted in `frame`.
    pub viewer: Vec<(String, Stats)>,
    /// The CPU's wall time of a frame (recording, submission, the wait for the GPU, present).
    pub cpu: Stats,
    /// Frames shown per second over the history (meaningful while redrawing continuously).
    pub fps: f64,
    /// The last frame's pipeline statistics, its passes' then the viewer's scopes' (--stats;
    /// empty when it did not count).
    pub counters: Vec<(String, PassCounters)>,
}

fn names(t: &FrameTimes) -> impl Iterator<Item = &'static str> + '_ {
    t.passes.iter().chain(&t.viewer).map(|p| p.name)
}

impl History {
    pub fn new(capacity: usize) -> History {
        History { frames: VecDeque::new(), capacity: capacity.max(1) }
    }

    /// Adds a frame. A frame with other passes than the last (a state that runs other
    /// passes) starts the history anew, so every statistic is over one set of passes.
    pub fn push(&mut self, times: FrameTimes, cpu_ms: f64, at: Instant) {
        if self.frames.back().is_some_and(|last| !names(&last.times).eq(names(&times))) {
            self.frames.clear();
        }
        self.frames.push_back(Shown { times, cpu_ms, at });
        while self.frames.len() > self.capacity {
            self.frames.pop_front();
        }
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// The statistics, None before the first frame.
    pub fn summary(&self) -> Option<Summary> {
        let last = self.frames.back()?;
        let times: Vec<FrameTimes> = self.frames.iter().map(|f| f.times.clone()).collect();
        let viewer = last
            .times
            .viewer
            .iter()
            .enumerate()
            .map(|(i, p)| (p.name.to_string(), Stats::of(&times.iter().map(|t| t.viewer[i].ms).collect::<Vec<_>>())))
            .collect();
        let cpu = Stats::of(&self.frames.iter().map(|f| f.cpu_ms).collect::<Vec<_>>());
        let first = self.frames.front()?;
        let seconds = (last.at - first.at).as_secs_f64();
        let fps = if seconds > 0.0 { (self.frames.len() - 1) as f64 / seconds } else { 0.0 };
        let counters = last
            .times
            .passes
            .iter()
            .chain(&last.times.viewer)
            .filter_map(|p| p.counters.map(|c| (p.name.to_string(), c)))
            .collect();
        Some(Summary { frame: TimingReport::from_frames(&times), viewer, cpu, fps, counters })
    }

    /// Each pass's milliseconds over the frames held, oldest first, and the frame's.
    fn series(&self) -> (Vec<(&'static str, Vec<f64>)>, Vec<f64>) {
        let Some(last) = self.frames.back() else { return (Vec::new(), Vec::new()) };
        let passes = (0..last.times.passes.len())
            .map(|i| (last.times.passes[i].name, self.frames.iter().map(|f| f.times.passes[i].ms).collect()))
            .collect();
        (passes, self.frames.iter().map(|f| f.times.frame_ms).collect())
    }
}

impl Summary {
    /// The statistics as one JSON object: `frame` is `gbshade render`'s `timings_ms`
    /// (frame.json), `viewer` the viewer's own scopes apart from it.
    pub fn json(&self) -> serde_json::Value {
        let mut json = serde_json::json!({
            "timings_ms": self.frame,
            "viewer_ms": self.viewer,
            "cpu_ms": self.cpu,
            "fps": self.fps,
        });
        if !self.counters.is_empty() {
            json["counters"] = gbshade::gpu::timing::counters_json(&self.counters);
        }
        json
    }
}

/// A colour per pass, in order (the graph's line and the table's name).
fn color(i: usize) -> egui::Color32 {
    const PALETTE: [(u8, u8, u8); 8] = [
        (230, 159, 0),
        (86, 180, 233),
        (0, 158, 115),
        (240, 228, 66),
        (0, 114, 178),
        (213, 94, 0),
        (204, 121, 167),
        (170, 170, 170),
    ];
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    egui::Color32::from_rgb(r, g, b)
}

/// The graph (each pass's GPU ms over the frames held, the frame's in white) and the table.
pub fn ui(ui: &mut egui::Ui, history: &History) {
    let (passes, frame) = history.series();
    let width = ui.available_width();
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 90.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(20));
    let top = frame.iter().copied().fold(0.0f64, f64::max).max(1e-3) * 1.1;
    let n = history.capacity.max(2);
    let point = |i: usize, ms: f64| {
        let x = rect.right() - (frame.len() - 1 - i) as f32 * rect.width() / (n - 1) as f32;
        egui::pos2(x, rect.bottom() - (ms / top) as f32 * rect.height())
    };
    let line = |values: &[f64]| values.iter().enumerate().map(|(i, &v)| point(i, v)).collect::<Vec<_>>();
    for (i, (_, values)) in passes.iter().enumerate() {
        painter.add(egui::Shape::line(line(values), egui::Stroke::new(1.0, color(i))));
    }
    painter.add(egui::Shape::line(line(&frame), egui::Stroke::new(1.5, egui::Color32::WHITE)));
    painter.text(
        rect.left_top() + egui::vec2(4.0, 2.0),
        egui::Align2::LEFT_TOP,
        format!("{top:.2} ms"),
        egui::FontId::monospace(10.0),
        egui::Color32::GRAY,
    );
    let Some(summary) = history.summary() else {
        ui.label("no frame yet");
        return;
    };
    egui::Grid::new("timing table").num_columns(3).striped(true).show(ui, |ui| {
        ui.strong(format!("GPU ms, last {}", summary.frame.frames));
        ui.strong("median");
        ui.strong("p95");
        ui.end_row();
        let row = |ui: &mut egui::Ui, name: egui::RichText, s: &Stats| {
            ui.label(name);
            ui.monospace(format!("{:.3}", s.median));
            ui.monospace(format!("{:.3}", s.p95));
            ui.end_row();
        };
        for (i, (name, s)) in summary.frame.passes.iter().enumerate() {
            row(ui, egui::RichText::new(name).color(color(i)), s);
        }
        row(ui, egui::RichText::new("frame").strong(), &summary.frame.frame);
        for (name, s) in &summary.viewer {
            row(ui, egui::RichText::new(format!("{name} (viewer's)")).italics(), s);
        }
        row(ui, egui::RichText::new("CPU wall").italics(), &summary.cpu);
    });
    ui.label(format!("{:.1} frames shown a second; the viewer's scopes are not in the frame", summary.fps));
    counters_ui(ui, &summary.counters);
}

/// The last frame's pipeline statistics (--stats): a row per pass, a column per counter.
fn counters_ui(ui: &mut egui::Ui, counters: &[(String, PassCounters)]) {
    if counters.is_empty() {
        return;
    }
    ui.add_space(4.0);
    ui.strong("pipeline statistics, last frame");
    egui::ScrollArea::horizontal().id_salt("counters scroll").show(ui, |ui| {
        egui::Grid::new("counters table").num_columns(1 + PassCounters::COLUMNS.len()).striped(true).show(ui, |ui| {
            ui.strong("pass");
            for c in PassCounters::COLUMNS {
                ui.strong(c);
            }
            ui.end_row();
            for (i, (name, c)) in counters.iter().enumerate() {
                ui.label(egui::RichText::new(name).color(color(i)));
                for v in c.values() {
                    ui.monospace(v.to_string());
                }
                ui.end_row();
            }
        });
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use gbshade::gpu::timing::PassTime;
    use std::time::Duration;

    fn frame(passes: &[(&'static str, f64)], present: f64) -> FrameTimes {
        FrameTimes {
            passes: passes.iter().map(|&(name, ms)| PassTime { name, ms, counters: None }).collect(),
            frame_ms: passes.iter().map(|p| p.1).sum(),
            viewer: vec![PassTime { name: "present", ms: present, counters: None }],
            ticks: None,
        }
    }

    #[test]
    fn the_history_keeps_the_last_frames_of_one_set_of_passes() {
        let start = Instant::now();
        let mut h = History::new(3);
        for k in 0..5 {
            let at = start + Duration::from_millis(100 * k);
            h.push(frame(&[("gbuffer", k as f64), ("shade", 1.0)], 0.5), 2.0, at);
        }
        assert_eq!(h.len(), 3, "only the last 3");
        let s = h.summary().unwrap();
        let names: Vec<&str> = s.frame.passes.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["gbuffer", "shade"]);
        assert_eq!(s.frame.passes[0].1.median, 3.0, "frames 2, 3, 4");
        assert_eq!(s.frame.frame.median, 4.0);
        assert_eq!((s.viewer.len(), s.viewer[0].0.as_str(), s.viewer[0].1.median), (1, "present", 0.5));
        assert!((s.fps - 10.0).abs() < 1e-6, "2 intervals of 100 ms: {}", s.fps);
        h.push(frame(&[("gbuffer", 1.0)], 0.5), 2.0, start + Duration::from_secs(1));
        assert_eq!(h.len(), 1, "other passes start anew");
    }
}
