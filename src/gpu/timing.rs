//! GPU timing scopes: a timestamp before and after each pass, and a debug label around it,
//! both from the one helper `GpuTimer::scope`, so no pass can be untimed or unnamed.

use super::{Gpu, Owned};
use crate::error::{Error, Result, VkResultExt};
use ash::vk;
use std::ffi::CString;
use std::sync::Arc;

/// Timestamp queries around each pass.
pub struct GpuTimer {
    gpu: Arc<Gpu>,
    pool: Owned<vk::QueryPool>,
    capacity: u32,
    scopes: Vec<&'static str>,
    /// Which scopes are the viewer's (`viewer_scope`): timed, but not the technique's frame.
    viewer: Vec<bool>,
    ns_per_tick: f64,
    valid_mask: u64,
}

/// One frame's GPU times: each pass, and the frame from the first pass's start to the
/// last pass's end (barriers between passes included).
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameTimes {
    /// Each pass, in order.
    pub passes: Vec<PassTime>,
    /// The whole frame, milliseconds.
    pub frame_ms: f64,
    /// The viewer's own steps after the frame (`gbshade view`'s present), each from the
    /// previous step's end to its own: never counted in `passes` or `frame_ms`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub viewer: Vec<PassTime>,
    /// The device's timestamps the times come from, for a timeline (src/trace.rs); None
    /// for times not read from one frame's timestamps (sums over tiles, tests).
    #[serde(skip)]
    pub ticks: Option<FrameTicks>,
}

/// A frame's timestamps in device ticks (the valid bits only), as `GpuTimer::read` took
/// its times from them: each pass runs from the previous one's end (the first from the
/// frame's begin) to its own end, so the passes' spans tile the frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameTicks {
    /// The first scope's begin timestamp: the frame's start.
    pub begin: u64,
    /// Each pass's end timestamp, as `FrameTimes::passes`; the last is the frame's end.
    pub pass_ends: Vec<u64>,
    /// Each viewer step's end timestamp, as `FrameTimes::viewer`.
    pub viewer_ends: Vec<u64>,
}

/// One pass's GPU time in one frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassTime {
    /// The pass's timing name.
    pub name: &'static str,
    /// Milliseconds.
    pub ms: f64,
}

impl GpuTimer {
    /// A timer of at most `max_scopes` passes.
    pub fn new(gpu: &Arc<Gpu>, max_scopes: u32) -> Result<GpuTimer> {
        let valid_bits = gpu.properties.timestamp_valid_bits;
        if valid_bits == 0 || gpu.properties.timestamp_period <= 0.0 {
            return Err(Error::Device(format!("{} does not support timestamp queries", gpu.properties.name)));
        }
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2 * max_scopes);
        let pool = unsafe { gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        Ok(GpuTimer {
            gpu: gpu.clone(),
            pool: Owned::new(gpu, pool, "timestamps"),
            capacity: max_scopes,
            scopes: Vec::new(),
            viewer: Vec::new(),
            ns_per_tick: gpu.properties.timestamp_period as f64,
            valid_mask: if valid_bits >= 64 { u64::MAX } else { (1u64 << valid_bits) - 1 },
        })
    }

    /// Resets every query; recorded at the start of the frame, outside any render pass.
    pub fn reset(&mut self, cmd: vk::CommandBuffer) {
        self.scopes.clear();
        self.viewer.clear();
        unsafe { self.gpu.device.cmd_reset_query_pool(cmd, self.pool.raw(), 0, 2 * self.capacity) };
    }

    /// Records `record` between two timestamps and inside a debug label named `name`.
    /// ALL_COMMANDS on both ends: each is written once all earlier work is done (see
    /// `read` for which of them the times come from).
    pub fn scope<R>(&mut self, cmd: vk::CommandBuffer, name: &'static str, record: impl FnOnce() -> R) -> R {
        self.scope_of(cmd, name, false, record)
    }

    /// A scope of the viewer's (after every scope of the frame): timed and labelled like
    /// the passes, reported apart from them (FrameTimes::viewer).
    pub fn viewer_scope<R>(&mut self, cmd: vk::CommandBuffer, name: &'static str, record: impl FnOnce() -> R) -> R {
        self.scope_of(cmd, name, true, record)
    }

    fn scope_of<R>(
        &mut self,
        cmd: vk::CommandBuffer,
        name: &'static str,
        viewer: bool,
        record: impl FnOnce() -> R,
    ) -> R {
        assert!((self.scopes.len() as u32) < self.capacity, "more timed passes than the query pool holds");
        let index = 2 * self.scopes.len() as u32;
        self.scopes.push(name);
        self.viewer.push(viewer);
        let stage = vk::PipelineStageFlags2::ALL_COMMANDS;
        let label = CString::new(name).unwrap_or_default();
        unsafe {
            if let Some(debug) = &self.gpu.debug {
                debug.cmd_begin_debug_utils_label(cmd, &vk::DebugUtilsLabelEXT::default().label_name(&label));
            }
            self.gpu.device.cmd_write_timestamp2(cmd, stage, self.pool.raw(), index);
        }
        let result = record();
        unsafe {
            self.gpu.device.cmd_write_timestamp2(cmd, stage, self.pool.raw(), index + 1);
            if let Some(debug) = &self.gpu.debug {
                debug.cmd_end_debug_utils_label(cmd);
            }
        }
        result
    }

    /// The scopes' GPU times of the last submitted frame; call after its fence.
    pub fn read(&self) -> Result<FrameTimes> {
        let mut ticks = vec![0u64; 2 * self.scopes.len()];
        if ticks.is_empty() {
            return Ok(FrameTimes { passes: Vec::new(), frame_ms: 0.0, viewer: Vec::new(), ticks: None });
        }
        unsafe {
            self.gpu.device.get_query_pool_results(
                self.pool.raw(),
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        for t in &mut ticks {
            *t &= self.valid_mask;
        }
        let ms = |begin: u64, end: u64| {
            ((end & self.valid_mask).wrapping_sub(begin & self.valid_mask) & self.valid_mask) as f64 * self.ns_per_tick
                / 1e6
        };
        Ok(frame_times(&self.scopes, &self.viewer, &ticks, ms))
    }
}

/// The frame's times from its scopes' `ticks` (a begin and an end each); `viewer` marks
/// the viewer's scopes, which come after the frame's and are reported apart.
fn frame_times(scopes: &[&'static str], viewer: &[bool], ticks: &[u64], ms: impl Fn(u64, u64) -> f64) -> FrameTimes {
    // A pass runs from the previous pass's end to its own end: the end timestamps
    // (ALL_COMMANDS) are written once all earlier work is done, on every device. The
    // begin timestamps are not trusted past the first: lavapipe records the begin of a
    // compute dispatch late (at its next flush, after the dispatch ran), which made
    // a 50 ms curvature pass read 0.05 ms and hid its cost between the scopes. So the
    // barrier before a pass counts toward it, and the passes tile the frame exactly.
    let times = scopes.iter().enumerate().map(|(i, &name)| {
        let start = if i == 0 { ticks[0] } else { ticks[2 * i - 1] };
        (viewer[i], PassTime { name, ms: ms(start, ticks[2 * i + 1]) })
    });
    let (theirs, passes): (Vec<_>, Vec<_>) = times.partition(|(v, _)| *v);
    // The frame ends with its last pass; the viewer's steps come after it.
    let last = viewer.iter().rposition(|v| !v).map(|i| ticks[2 * i + 1]).unwrap_or(ticks[0]);
    let ends = |of_viewer: bool| (0..scopes.len()).filter(move |&i| viewer[i] == of_viewer).map(|i| ticks[2 * i + 1]);
    FrameTimes {
        passes: passes.into_iter().map(|(_, p)| p).collect(),
        frame_ms: ms(ticks[0], last),
        viewer: theirs.into_iter().map(|(_, p)| p).collect(),
        ticks: Some(FrameTicks {
            begin: ticks[0],
            pass_ends: ends(false).collect(),
            viewer_ends: ends(true).collect(),
        }),
    }
}

/// Median and spread of one quantity over frames, in milliseconds, with the median's 95 %
/// confidence interval and the outliers (crate::stats).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Stats {
    /// The median.
    pub median: f64,
    /// The 5th percentile.
    pub p5: f64,
    /// The 95th percentile.
    pub p95: f64,
    /// The median's 95 % confidence interval [low, high] (stats::Estimate: with fewer than
    /// 6 frames it is the whole range, which covers less).
    pub ci95: [f64; 2],
    /// Outliers by Tukey's fences.
    pub outliers: crate::stats::Outliers,
}

impl Stats {
    /// The statistics of `values`.
    pub fn of(values: &[f64]) -> Stats {
        let mut sorted = values.to_vec();
        sorted.sort_by(|a, b| a.total_cmp(b));
        // Nearest-rank percentiles; with one frame all three are that frame.
        let at = |q: f64| -> f64 {
            if sorted.is_empty() {
                return 0.0;
            }
            let rank = (q * (sorted.len() - 1) as f64).round() as usize;
            sorted[rank]
        };
        let median = crate::stats::Estimate::median_of(&sorted);
        let (median, ci95) = if sorted.is_empty() { (0.0, [0.0; 2]) } else { (median.estimate, median.ci95) };
        Stats { median, p5: at(0.05), p95: at(0.95), ci95, outliers: crate::stats::Outliers::of(&sorted) }
    }

    /// The median's interval half-width as a fraction of the median.
    pub fn relative_half_width(&self) -> f64 {
        0.5 * (self.ci95[1] - self.ci95[0]) / self.median.abs().max(1e-12)
    }
}

/// Per-pass and whole-frame statistics over the measured frames.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TimingReport {
    /// The frames measured.
    pub frames: usize,
    /// Each pass's statistics, in order.
    pub passes: Vec<(String, Stats)>,
    /// From the first pass's start to the last pass's end.
    pub frame: Stats,
}

impl TimingReport {
    /// Every frame lists the same passes in the same (recording) order.
    pub fn from_frames(frames: &[FrameTimes]) -> TimingReport {
        let names: Vec<&'static str> =
            frames.first().map(|f| f.passes.iter().map(|p| p.name).collect()).unwrap_or_default();
        let passes = names
            .iter()
            .enumerate()
            .map(|(i, name)| (name.to_string(), Stats::of(&frames.iter().map(|f| f.passes[i].ms).collect::<Vec<_>>())))
            .collect();
        let totals: Vec<f64> = frames.iter().map(|f| f.frame_ms).collect();
        TimingReport { frames: frames.len(), passes, frame: Stats::of(&totals) }
    }

    /// A small table: one line per pass and one for the frame, the median with its 95 %
    /// interval, the percentiles and the outliers; columns as wide as the longest name.
    pub fn table(&self) -> String {
        let rows: Vec<(&str, &Stats)> =
            self.passes.iter().map(|(n, s)| (n.as_str(), s)).chain([("frame", &self.frame)]).collect();
        let width = rows.iter().map(|(n, _)| n.len()).max().unwrap_or(0).max(4);
        let mut out = format!(
            "{:<width$} {:>10} {:>21} {:>10} {:>10} {:>8}   (GPU ms over {} frame(s))\n",
            "pass", "median", "95% CI", "p5", "p95", "outliers", self.frames
        );
        for (name, s) in rows {
            let ci = format!("[{:.3}, {:.3}]", s.ci95[0], s.ci95[1]);
            out.push_str(&format!(
                "{:<width$} {:>10.3} {:>21} {:>10.3} {:>10.3} {:>8}\n",
                name,
                s.median,
                ci,
                s.p5,
                s.p95,
                s.outliers.total()
            ));
        }
        if self.frames < crate::stats::MIN_SAMPLES_FOR_CI {
            out.push_str(&format!(
                "(fewer than {} frames: the interval is the whole range and covers the median less than 95 % of the time)\n",
                crate::stats::MIN_SAMPLES_FOR_CI
            ));
        }
        out.push_str(&format!("fps (1000 / median frame ms): {:.1}\n", 1000.0 / self.frame.median.max(1e-9)));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_viewers_scopes_are_timed_apart_and_not_counted_in_the_frame() {
        // gbuffer 0..4, shade ..10, then the viewer's present ..13.
        let ticks = [0, 4, 5, 10, 11, 13];
        let t = frame_times(&["gbuffer", "shade", "present"], &[false, false, true], &ticks, |a, b| (b - a) as f64);
        let names: Vec<_> = t.passes.iter().map(|p| (p.name, p.ms)).collect();
        assert_eq!(names, [("gbuffer", 4.0), ("shade", 6.0)]);
        assert_eq!(t.frame_ms, 10.0, "the frame ends with its last pass");
        assert_eq!(t.viewer.len(), 1);
        assert_eq!((t.viewer[0].name, t.viewer[0].ms), ("present", 3.0), "from the frame's end to the present's");
        let plain = frame_times(&["gbuffer", "shade"], &[false, false], &ticks[..4], |a, b| (b - a) as f64);
        assert_eq!((plain.frame_ms, plain.viewer.len()), (10.0, 0));
        // The ticks the trace draws the passes with: from the previous pass's end (5, the
        // shade's own begin timestamp, is not used), the viewer's apart.
        let ticks = t.ticks.expect("read from timestamps");
        assert_eq!(ticks, FrameTicks { begin: 0, pass_ends: vec![4, 10], viewer_ends: vec![13] });
    }
}
