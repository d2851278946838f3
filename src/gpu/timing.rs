//! GPU timing scopes: a timestamp before and after each pass, and a debug label around it,
//! both from the one helper `GpuTimer::scope`, so no pass can be untimed or unnamed. When
//! counting is on (`GpuTimer::set_counting`, `--stats`), the same scope also wraps the
//! pass in a pipeline statistics query: the work each pass did, in vertices, primitives and
//! shader invocations (`PassCounters`), which does not move with the machine's speed.

use super::{Gpu, Owned};
use crate::error::{Error, Result, VkResultExt};
use ash::vk;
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
    /// The pipeline statistics queries, one a scope; None when the device lacks the
    /// pipelineStatisticsQuery feature (DeviceProperties::pipeline_statistics).
    statistics: Option<Owned<vk::QueryPool>>,
    /// Whether the next frame recorded counts (`set_counting`; `reset` takes it).
    counting: bool,
    /// Whether the frame being recorded (since the last `reset`) counts.
    frame_counts: bool,
    /// Which scopes of the frame recorded have a statistics query (query index = scope
    /// index). Scopes never nest, so neither do their queries (one of a type may be active
    /// at a time): `scope` holds the timer mutably while its `record` runs, so `record`
    /// cannot open another scope (the Poisson solver's per-cycle scopes are siblings).
    counted: Vec<bool>,
}

/// The statistics each counted scope's query collects, in the order Vulkan writes them
/// (ascending bit order) and `PassCounters` holds them.
pub const STATISTICS: [vk::QueryPipelineStatisticFlags; 7] = [
    vk::QueryPipelineStatisticFlags::INPUT_ASSEMBLY_VERTICES,
    vk::QueryPipelineStatisticFlags::INPUT_ASSEMBLY_PRIMITIVES,
    vk::QueryPipelineStatisticFlags::VERTEX_SHADER_INVOCATIONS,
    vk::QueryPipelineStatisticFlags::CLIPPING_INVOCATIONS,
    vk::QueryPipelineStatisticFlags::CLIPPING_PRIMITIVES,
    vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS,
    vk::QueryPipelineStatisticFlags::COMPUTE_SHADER_INVOCATIONS,
];

/// One pass's pipeline statistics in one frame (`--stats`): exact counts of its work, the
/// same every frame of the same state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PassCounters {
    /// Vertices the input assembler fetched (a draw's index count: 3 a triangle).
    pub input_assembly_vertices: u64,
    /// Primitives the input assembler made (triangles drawn).
    pub input_assembly_primitives: u64,
    /// Vertex shader invocations (a device may reuse a shaded vertex: at most the vertices).
    pub vertex_shader_invocations: u64,
    /// Primitives that reached the clipping stage (primitives in).
    pub clipping_invocations: u64,
    /// Primitives the clipping stage let through (primitives out, after culling and clipping).
    pub clipping_primitives: u64,
    /// Fragment shader invocations.
    pub fragment_shader_invocations: u64,
    /// Compute shader invocations (a dispatch's workgroups times its local size).
    pub compute_shader_invocations: u64,
}

impl PassCounters {
    /// The short names of the counters, in field order: the table's columns and the CSV's
    /// column suffixes.
    pub const COLUMNS: [&'static str; 7] = [
        "ia_vertices",
        "ia_primitives",
        "vs_invocations",
        "clip_invocations",
        "clip_primitives",
        "fs_invocations",
        "cs_invocations",
    ];

    /// The counters from one query's results, in `STATISTICS` order.
    pub fn from_results(r: [u64; 7]) -> PassCounters {
        PassCounters {
            input_assembly_vertices: r[0],
            input_assembly_primitives: r[1],
            vertex_shader_invocations: r[2],
            clipping_invocations: r[3],
            clipping_primitives: r[4],
            fragment_shader_invocations: r[5],
            compute_shader_invocations: r[6],
        }
    }

    /// The counters in field (and `COLUMNS`) order.
    pub fn values(&self) -> [u64; 7] {
        [
            self.input_assembly_vertices,
            self.input_assembly_primitives,
            self.vertex_shader_invocations,
            self.clipping_invocations,
            self.clipping_primitives,
            self.fragment_shader_invocations,
            self.compute_shader_invocations,
        ]
    }
}

impl std::ops::AddAssign for PassCounters {
    /// Adds a tile's counts to the frame's (tiled rendering).
    fn add_assign(&mut self, other: PassCounters) {
        let sum: Vec<u64> = self.values().iter().zip(other.values()).map(|(a, b)| a + b).collect();
        *self = PassCounters::from_results(sum.try_into().expect("seven counters"));
    }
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
    /// The device's timestamps the times come from, for a timeline (src/gpu/trace.rs); None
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
    /// Its pipeline statistics, when the frame counted (`--stats`) on a device that can.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub counters: Option<PassCounters>,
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
        let pool = Owned::new(gpu, pool, "timestamps");
        let statistics = match gpu.properties.pipeline_statistics {
            false => None,
            true => {
                let flags = STATISTICS.iter().fold(vk::QueryPipelineStatisticFlags::empty(), |a, &b| a | b);
                let info = vk::QueryPoolCreateInfo::default()
                    .query_type(vk::QueryType::PIPELINE_STATISTICS)
                    .pipeline_statistics(flags)
                    .query_count(max_scopes);
                let raw = unsafe { gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
                Some(Owned::new(gpu, raw, "pipeline_statistics"))
            }
        };
        Ok(GpuTimer {
            gpu: gpu.clone(),
            pool,
            capacity: max_scopes,
            scopes: Vec::new(),
            viewer: Vec::new(),
            ns_per_tick: gpu.properties.timestamp_period as f64,
            valid_mask: if valid_bits >= 64 { u64::MAX } else { (1u64 << valid_bits) - 1 },
            statistics,
            counting: false,
            frame_counts: false,
            counted: Vec::new(),
        })
    }

    /// Whether the next frame recorded (from its `reset`) also counts each scope's pipeline
    /// statistics; `reset` takes the setting, so every other frame (the floor's, the Poisson
    /// solver's own) counts only if asked for right before it. Returns whether it will:
    /// false when the device cannot (DeviceProperties::pipeline_statistics), whatever was
    /// asked. Off, a frame records no statistics query at all.
    pub fn set_counting(&mut self, on: bool) -> bool {
        self.counting = on && self.statistics.is_some();
        self.counting
    }

    /// Resets every query; recorded at the start of the frame, outside any render pass.
    pub fn reset(&mut self, cmd: vk::CommandBuffer) {
        self.scopes.clear();
        self.viewer.clear();
        self.counted.clear();
        self.frame_counts = std::mem::take(&mut self.counting);
        unsafe { self.gpu.device.cmd_reset_query_pool(cmd, self.pool.raw(), 0, 2 * self.capacity) };
        if let Some(statistics) = self.statistics.as_ref().filter(|_| self.frame_counts) {
            unsafe { self.gpu.device.cmd_reset_query_pool(cmd, statistics.raw(), 0, self.capacity) };
        }
    }

    /// Records `record` between two timestamps and inside a debug label named `name`.
    /// ALL_COMMANDS on both ends: each is written once all earlier work is done (see
    /// `read` for which of them the times come from). When counting, also inside a
    /// pipeline statistics query, begun after the first timestamp and ended before the
    /// second: `record` must leave any render pass it begins (every pass's closure begins
    /// and ends its own), since a query begun outside a render pass must end outside it.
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
        let scope = self.scopes.len() as u32;
        let index = 2 * scope;
        self.scopes.push(name);
        self.viewer.push(viewer);
        let counted = self.statistics.as_ref().filter(|_| self.frame_counts).map(|p| p.raw());
        self.counted.push(counted.is_some());
        let stage = vk::PipelineStageFlags2::ALL_COMMANDS;
        let (gpu, pool, statistics) = (&*self.gpu, self.pool.raw(), counted);
        // The pass's debug region holds its timestamps, so the capture shows them inside it.
        super::labels::region(gpu, cmd, name, || {
            unsafe {
                gpu.vk13.cmd_write_timestamp2(cmd, stage, pool, index);
                if let Some(statistics) = statistics {
                    gpu.device.cmd_begin_query(cmd, statistics, scope, vk::QueryControlFlags::empty());
                }
            }
            let result = record();
            unsafe {
                if let Some(statistics) = statistics {
                    gpu.device.cmd_end_query(cmd, statistics, scope);
                }
                gpu.vk13.cmd_write_timestamp2(cmd, stage, pool, index + 1);
            }
            result
        })
    }

    /// The scopes' GPU times of the last submitted frame, with their pipeline statistics
    /// when it counted; call after its fence.
    pub fn read(&self) -> Result<FrameTimes> {
        let mut ticks = vec![0u64; 2 * self.scopes.len()];
        if ticks.is_empty() {
            return Ok(FrameTimes { passes: Vec::new(), frame_ms: 0.0, viewer: Vec::new(), ticks: None });
        }
        let counters = self.read_counters()?;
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
        let mut times = frame_times(&self.scopes, &self.viewer, &ticks, ms);
        // frame_times keeps the scopes' order within the frame's and the viewer's.
        let (mut ours, mut theirs) = (times.passes.iter_mut(), times.viewer.iter_mut());
        for (&viewer, counted) in self.viewer.iter().zip(counters) {
            let pass = if viewer { theirs.next() } else { ours.next() };
            pass.expect("a pass per scope").counters = counted;
        }
        Ok(times)
    }

    /// Each scope's pipeline statistics of the last submitted frame (None for a scope not
    /// counted). Each counted query is read alone, with WAIT: a query never begun since
    /// its reset (an uncounted scope's) would never become available.
    fn read_counters(&self) -> Result<Vec<Option<PassCounters>>> {
        let Some(statistics) = &self.statistics else { return Ok(vec![None; self.scopes.len()]) };
        let mut out = Vec::with_capacity(self.counted.len());
        for (scope, &counted) in self.counted.iter().enumerate() {
            if !counted {
                out.push(None);
                continue;
            }
            let mut results = [[0u64; 7]];
            unsafe {
                self.gpu.device.get_query_pool_results(
                    statistics.raw(),
                    scope as u32,
                    &mut results,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
                )
            }
            .vk("vkGetQueryPoolResults (pipeline statistics)")?;
            out.push(Some(PassCounters::from_results(results[0])));
        }
        Ok(out)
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
        (viewer[i], PassTime { name, ms: ms(start, ticks[2 * i + 1]), counters: None })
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
        let e = crate::stats::Estimate::median_of(&sorted);
        let (median, ci95) = if sorted.is_empty() { (0.0, [0.0; 2]) } else { (e.estimate, e.ci95) };
        Stats { median, p5: at(0.05), p95: at(0.95), ci95, outliers: e.outliers }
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
    /// Each counted pass's pipeline statistics (`--stats`), in order, from the first
    /// measured frame: the counts are the same every frame of one state (`counters_differ`
    /// says where they were not). Empty when the frames did not count. Not serialized with
    /// the times (they are not milliseconds): each output writes them under its own key.
    #[serde(skip)]
    pub counters: Vec<(String, PassCounters)>,
    /// The passes whose counts differed between the measured frames (never seen on
    /// lavapipe); `counters` holds the first frame's.
    #[serde(skip)]
    pub counters_differ: Vec<String>,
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
        let (counters, counters_differ) = counters_of(frames);
        TimingReport { frames: frames.len(), passes, frame: Stats::of(&totals), counters, counters_differ }
    }

    /// The pipeline statistics table (`counters_table`), with a line naming the passes
    /// whose counts differed between frames; None when the frames did not count.
    pub fn counters_table(&self) -> Option<String> {
        if self.counters.is_empty() {
            return None;
        }
        let mut out = counters_table(&self.counters);
        if !self.counters_differ.is_empty() {
            out.push_str(&format!(
                "counts differed between frames (the first frame's shown): {}\n",
                self.counters_differ.join(", ")
            ));
        }
        Some(out)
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

/// The first frame's counters of each counted pass, and the passes whose counters are not
/// the same in every frame.
fn counters_of(frames: &[FrameTimes]) -> (Vec<(String, PassCounters)>, Vec<String>) {
    let Some(first) = frames.first() else { return (Vec::new(), Vec::new()) };
    let mut counters = Vec::new();
    let mut differ = Vec::new();
    for (i, pass) in first.passes.iter().enumerate() {
        let Some(c) = pass.counters else { continue };
        if frames.iter().any(|f| f.passes.get(i).and_then(|p| p.counters) != Some(c)) {
            differ.push(pass.name.to_string());
        }
        counters.push((pass.name.to_string(), c));
    }
    (counters, differ)
}

/// A table of pipeline statistics: a line per pass, a column per counter
/// (`PassCounters::COLUMNS`), every column as wide as its longest entry.
pub fn counters_table(passes: &[(String, PassCounters)]) -> String {
    let name_width = passes.iter().map(|(n, _)| n.len()).chain([4]).max().unwrap_or(4);
    let widths: Vec<usize> = PassCounters::COLUMNS
        .iter()
        .enumerate()
        .map(|(i, c)| passes.iter().map(|(_, p)| p.values()[i].to_string().len()).chain([c.len()]).max().unwrap_or(0))
        .collect();
    let mut out = format!("{:<name_width$}", "pass");
    for (c, w) in PassCounters::COLUMNS.iter().zip(&widths) {
        out.push_str(&format!(" {c:>w$}"));
    }
    out.push_str("   (pipeline statistics, one frame)\n");
    for (name, p) in passes {
        out.push_str(&format!("{name:<name_width$}"));
        for (v, w) in p.values().iter().zip(&widths) {
            out.push_str(&format!(" {v:>w$}"));
        }
        out.push('\n');
    }
    out
}

/// The counters of `passes` as JSON: an array (the frame's order) of objects with the
/// pass's `name` and each counter by its field name.
pub fn counters_json(passes: &[(String, PassCounters)]) -> serde_json::Value {
    passes
        .iter()
        .map(|(name, c)| {
            let mut object = serde_json::json!({ "name": name });
            if let (Some(o), serde_json::Value::Object(fields)) = (object.as_object_mut(), serde_json::json!(c)) {
                o.extend(fields);
            }
            object
        })
        .collect()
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

    fn counted(values: [u64; 7]) -> PassCounters {
        PassCounters::from_results(values)
    }

    #[test]
    fn counters_come_in_the_bit_order_of_their_statistics() {
        // Vulkan writes a query's statistics in ascending bit order; from_results takes
        // them in STATISTICS' order, which must be that order (a swapped pair in either
        // names one counter by another's value).
        let bits: Vec<u32> = STATISTICS.iter().map(|s| s.as_raw()).collect();
        assert!(bits.windows(2).all(|w| w[0] < w[1]), "{bits:?}");
        let c = counted([1, 2, 3, 4, 5, 6, 7]);
        assert_eq!(
            (c.input_assembly_vertices, c.clipping_primitives, c.compute_shader_invocations),
            (1, 5, 7),
            "{c:?}"
        );
        assert_eq!(c.values(), [1, 2, 3, 4, 5, 6, 7]);
        let mut sum = c;
        sum += counted([10; 7]);
        assert_eq!(sum.values(), [11, 12, 13, 14, 15, 16, 17]);
    }

    #[test]
    fn the_report_keeps_one_frames_counters_and_names_those_that_differ() {
        let frame = |k: u64| FrameTimes {
            passes: vec![
                PassTime { name: "gbuffer", ms: 1.0, counters: Some(counted([3, 1, 3, 1, 1, 50, 0])) },
                PassTime { name: "curvature_v+shade", ms: 1.0, counters: Some(counted([3, 1, 3, 1, 1, 40 + k, 0])) },
            ],
            frame_ms: 2.0,
            viewer: Vec::new(),
            ticks: None,
        };
        let same = TimingReport::from_frames(&[frame(0), frame(0)]);
        assert_eq!(same.counters.len(), 2);
        assert!(same.counters_differ.is_empty());
        let table = same.counters_table().unwrap();
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(lines.len(), 3, "{table}");
        // Aligned: every column ends at the same place on every line, the long name included.
        let ends =
            |line: &str| line.char_indices().filter(|&(i, c)| c != ' ' && line[i + 1..].starts_with(' ')).count();
        assert!(lines[1].starts_with("gbuffer ") && lines[2].starts_with("curvature_v+shade "), "{table}");
        assert_eq!(lines[1].len(), lines[2].len(), "{table}");
        assert_eq!(ends(lines[1]), ends(lines[2]), "{table}");
        let differ = TimingReport::from_frames(&[frame(0), frame(1)]);
        assert_eq!(differ.counters_differ, ["curvature_v+shade"]);
        assert_eq!(differ.counters[1].1.fragment_shader_invocations, 40, "the first frame's");
        assert!(differ.counters_table().unwrap().contains("counts differed between frames"));
        let uncounted = FrameTimes {
            passes: vec![PassTime { name: "gbuffer", ms: 1.0, counters: None }],
            frame_ms: 1.0,
            viewer: Vec::new(),
            ticks: None,
        };
        assert!(TimingReport::from_frames(&[uncounted]).counters_table().is_none());
        let json = counters_json(&same.counters);
        assert_eq!(json[1]["name"], "curvature_v+shade");
        assert_eq!(json[0]["fragment_shader_invocations"], 50);
    }
}
