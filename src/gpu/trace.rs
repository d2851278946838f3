//! A timeline of a run (`--trace FILE.json`): collects the CPU's spans (load, record,
//! submit, wait, read-back, output) and the GPU's frames and passes, and writes them in
//! the Chrome trace-event format, which Perfetto (ui.perfetto.dev) and chrome://tracing
//! open.
//!
//! One collector per process, behind a lock, switched on by the command line
//! (`start`, then `finish` writes the file). The spans come from four layers (the fence
//! wait in gpu/commands.rs, the recording and read-back in renderer.rs, the model load in
//! lod_check.rs, the files in output.rs) and from every command; a collector passed down
//! would add a parameter to each of those functions (and to every `submit_and_wait`
//! caller), where a process-wide one keeps each call site one line. When no trace was
//! asked for, a span costs one relaxed atomic load and nothing is locked or allocated.
//!
//! Times are CLOCK_MONOTONIC nanoseconds (`gpu::calibration::cpu_now_ns`); the GPU's
//! timestamps reach that clock through a calibration pair taken after each frame's fence
//! (VK_KHR/EXT_calibrated_timestamps, `Gpu::calibrate`). A device without them gets its
//! frames placed to end where their fence wait ended, and the file says so. A GPU pass's
//! slice runs from the previous pass's end to its own end, as its time does
//! (gpu/timing.rs `frame_times`), so the passes' slices tile the frame's.

use super::calibration::{cpu_now_ns, Calibration};
use super::timing::FrameTimes;
use super::Gpu;
use crate::error::{Error, Result};
use serde_json::{json, Value};
use std::borrow::Cow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// A track (a thread row in the viewer) of the trace.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Track {
    /// Reading a model and bringing it to its level of detail, and its upload.
    Load,
    /// Recording a frame's command buffer (targets, uniforms and pipelines included).
    Record,
    /// Resetting the fence and submitting to the queue.
    Submit,
    /// Waiting for the fence.
    Wait,
    /// Copying what a frame read back out of its host-visible buffers.
    Readback,
    /// Writing output files.
    Output,
    /// The GPU's frames and, inside each, its passes.
    Gpu,
}

impl Track {
    /// Every track, in the order they are shown.
    pub const ALL: [Track; 7] =
        [Track::Load, Track::Record, Track::Submit, Track::Wait, Track::Readback, Track::Output, Track::Gpu];

    /// Its thread id in the file.
    pub fn tid(self) -> u32 {
        match self {
            Track::Load => 1,
            Track::Record => 2,
            Track::Submit => 3,
            Track::Wait => 4,
            Track::Readback => 5,
            Track::Output => 6,
            Track::Gpu => 7,
        }
    }

    /// Its name in the file (a thread_name metadata event).
    pub fn name(self) -> &'static str {
        match self {
            Track::Load => "CPU: load",
            Track::Record => "CPU: record",
            Track::Submit => "CPU: submit",
            Track::Wait => "CPU: wait (fence)",
            Track::Readback => "CPU: read-back",
            Track::Output => "CPU: output",
            Track::Gpu => "GPU",
        }
    }
}

/// The process id of every event: one process, gbshade.
pub const PID: u32 = 1;

/// One complete slice: `start_ns` to `end_ns`, CLOCK_MONOTONIC nanoseconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Its track.
    pub track: Track,
    /// What it is: a pass's timing name, a submission's `what`, a file's name.
    pub name: Cow<'static, str>,
    /// Start, nanoseconds.
    pub start_ns: f64,
    /// End, nanoseconds.
    pub end_ns: f64,
    /// Its args (shown when it is selected).
    pub args: Vec<(&'static str, Value)>,
}

/// How a GPU frame's timestamps reach the CPU's clock.
#[derive(Clone, Debug)]
pub enum GpuClock {
    /// A calibration pair taken after the frame's fence; `source` says by what
    /// ("VK_EXT_calibrated_timestamps, DEVICE and CLOCK_MONOTONIC").
    Calibrated {
        /// The pair.
        pair: Calibration,
        /// What sampled it.
        source: String,
    },
    /// No pair: the frame is placed to end where its fence wait ended, `why`.
    AtWaitEnd {
        /// Nanoseconds per tick.
        ns_per_tick: f64,
        /// Valid bits of a timestamp.
        valid_bits: u32,
        /// Why there is no pair.
        why: String,
    },
}

/// The events of a run and what the file says about them.
#[derive(Debug)]
pub struct Trace {
    /// The process's name in the file ("gbshade render").
    pub process: String,
    /// CLOCK_MONOTONIC nanoseconds of the file's time 0.
    pub origin_ns: u64,
    /// Every slice, in the order recorded.
    pub events: Vec<Event>,
    submissions: u64,
    last_wait_end_ns: Option<f64>,
    device: Option<String>,
    gpu_clock: Option<String>,
    uncalibrated: Option<String>,
    calibrated_frames: usize,
    max_deviation_ns: u64,
}

impl Trace {
    /// An empty trace whose time 0 is `origin_ns`.
    pub fn new(process: &str, origin_ns: u64) -> Trace {
        Trace {
            process: process.to_string(),
            origin_ns,
            events: Vec::new(),
            submissions: 0,
            last_wait_end_ns: None,
            device: None,
            gpu_clock: None,
            uncalibrated: None,
            calibrated_frames: 0,
            max_deviation_ns: 0,
        }
    }

    /// Adds a CPU span. A submit span starts a submission (numbered from 1 in its args); a
    /// wait span, and the GPU frame read after it, carry the number of the last one.
    pub fn add_span(&mut self, track: Track, name: Cow<'static, str>, start_ns: u64, end_ns: u64) {
        let mut args = Vec::new();
        match track {
            Track::Submit => {
                self.submissions += 1;
                args.push(("submission", json!(self.submissions)));
            }
            Track::Wait => {
                args.push(("submission", json!(self.submissions)));
                self.last_wait_end_ns = Some(end_ns as f64);
            }
            _ => {}
        }
        self.events.push(Event { track, name, start_ns: start_ns as f64, end_ns: end_ns as f64, args });
    }

    /// Adds a GPU frame of `device` read after the last submission: a slice for the whole
    /// frame, one inside it per pass (from the previous pass's end, the first from the
    /// frame's begin, to its own end), and the viewer's steps after it. Times without
    /// timestamps (`FrameTimes::ticks` None) add nothing.
    pub fn add_gpu_frame(&mut self, device: &str, times: &FrameTimes, clock: GpuClock) {
        let Some(ticks) = &times.ticks else { return };
        let Some(&frame_end) = ticks.pass_ends.last() else { return };
        self.device.get_or_insert_with(|| device.to_string());
        let pair = match clock {
            GpuClock::Calibrated { pair, source } => {
                self.gpu_clock.get_or_insert(source);
                self.calibrated_frames += 1;
                self.max_deviation_ns = self.max_deviation_ns.max(pair.max_deviation_ns.unwrap_or(0));
                pair
            }
            GpuClock::AtWaitEnd { ns_per_tick, valid_bits, why } => {
                self.uncalibrated.get_or_insert(why);
                let end = self.last_wait_end_ns.map(|e| e as u64).unwrap_or_else(cpu_now_ns);
                Calibration::assumed(frame_end, end, ns_per_tick, valid_bits)
            }
        };
        let at = |tick: u64| pair.to_cpu_ns(tick);
        let submission = json!(self.submissions);
        self.events.push(Event {
            track: Track::Gpu,
            name: Cow::Borrowed("frame"),
            start_ns: at(ticks.begin),
            end_ns: at(frame_end),
            args: vec![("submission", submission.clone()), ("gpu_ms", json!(times.frame_ms))],
        });
        let mut start = ticks.begin;
        let passes = times.passes.iter().zip(&ticks.pass_ends);
        let viewer = times.viewer.iter().zip(&ticks.viewer_ends);
        for (i, (pass, &end)) in passes.chain(viewer).enumerate() {
            let mut args = vec![("submission", submission.clone()), ("gpu_ms", json!(pass.ms))];
            if i >= times.passes.len() {
                args.push(("viewer", json!("the viewer's own step, not counted in the frame")));
            }
            self.events.push(Event {
                track: Track::Gpu,
                name: Cow::Borrowed(pass.name),
                start_ns: at(start),
                end_ns: at(end),
                args,
            });
            start = end;
        }
    }

    /// A warning when some GPU frame had no calibration pair.
    pub fn warning(&self) -> Option<String> {
        self.uncalibrated.as_ref().map(|why| {
            format!("the trace's GPU frames are not calibrated to the CPU's clock ({why}): each is placed to end where its fence wait ended")
        })
    }

    /// The whole file: `traceEvents` (metadata naming the process and each track, then the
    /// slices sorted by start, a parent before the slices it holds) and `otherData` (how
    /// the GPU's clock was mapped, the calibration's largest stated deviation).
    pub fn to_json(&self) -> Value {
        let mut events = vec![json!({
            "ph": "M", "pid": PID, "tid": 0, "name": "process_name", "args": { "name": self.process },
        })];
        for track in Track::ALL {
            events.push(json!({
                "ph": "M", "pid": PID, "tid": track.tid(), "name": "thread_name", "args": { "name": track.name() },
            }));
            events.push(json!({
                "ph": "M", "pid": PID, "tid": track.tid(), "name": "thread_sort_index",
                "args": { "sort_index": track.tid() },
            }));
        }
        // Whole nanoseconds from the origin, so a slice that ends where its parent ends
        // ends there in the file too.
        let ns = |t: f64| (t - self.origin_ns as f64).round() as i64;
        let mut slices: Vec<(i64, i64, &Event)> =
            self.events.iter().map(|e| (ns(e.start_ns), ns(e.end_ns), e)).collect();
        slices.sort_by_key(|&(start, end, e)| (start, std::cmp::Reverse(end), e.track));
        for (start, end, e) in slices {
            let args: serde_json::Map<String, Value> = e.args.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
            events.push(json!({
                "ph": "X",
                "pid": PID,
                "tid": e.track.tid(),
                "name": e.name,
                "ts": start as f64 / 1e3,
                "dur": (end - start).max(0) as f64 / 1e3,
                "args": args,
            }));
        }
        let gpu_clock = match (&self.gpu_clock, &self.uncalibrated) {
            (Some(source), None) => format!("calibrated: a pair ({source}) taken after each frame's fence"),
            (Some(source), Some(why)) => {
                format!("calibrated ({source}) where it could be; some frames not ({why}): placed at their wait's end")
            }
            (None, Some(why)) => {
                format!("not calibrated ({why}): each GPU frame is placed to end where its fence wait ended")
            }
            (None, None) => "no GPU frame was traced".to_string(),
        };
        json!({
            "traceEvents": events,
            "displayTimeUnit": "ms",
            "otherData": {
                "gbshade_version": env!("CARGO_PKG_VERSION"),
                "process": self.process,
                "device": self.device,
                "cpu_clock": "CLOCK_MONOTONIC, ts in microseconds from origin_ns",
                "origin_ns": self.origin_ns,
                "gpu_clock": gpu_clock,
                "calibrated_frames": self.calibrated_frames,
                "calibration_max_deviation_ns": self.gpu_clock.as_ref().map(|_| self.max_deviation_ns),
                "gpu_passes": "each pass runs from the previous pass's end to its own (gpu/timing.rs): they tile the frame",
            },
        })
    }

    /// Writes the file through a temporary file and a rename, as output.rs writes its
    /// files (not through it: output.rs's writes are traced, and the trace stays below
    /// everything it traces).
    pub fn write(&self, path: &Path) -> Result<()> {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "trace".into());
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        let text = serde_json::to_string(&self.to_json()).map_err(|e| Error::Output(e.to_string()))? + "\n";
        let written = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
        written.map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            Error::io(path, e)
        })
    }
}

/// Whether a trace is being collected: read before anything else, so a run without one
/// pays one relaxed load per span.
static ENABLED: AtomicBool = AtomicBool::new(false);
static ACTIVE: Mutex<Option<Trace>> = Mutex::new(None);

fn with(f: impl FnOnce(&mut Trace)) {
    let mut active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(trace) = active.as_mut() {
        f(trace);
    }
}

/// Starts collecting this process's trace (a trace already started is replaced).
pub fn start(process: &str) {
    *ACTIVE.lock().unwrap_or_else(|p| p.into_inner()) = Some(Trace::new(process, cpu_now_ns()));
    ENABLED.store(true, Ordering::Release);
}

/// Whether a trace is being collected.
pub fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// Stops collecting and returns the trace collected, if one was started.
pub fn take() -> Option<Trace> {
    ENABLED.store(false, Ordering::Release);
    ACTIVE.lock().unwrap_or_else(|p| p.into_inner()).take()
}

/// Stops collecting and writes the trace to `path`; returns its warning (`Trace::warning`)
/// for the caller to print. An error when no trace was started.
pub fn finish(path: &Path) -> Result<Option<String>> {
    // Taken out of the lock first: writing the file records an output span of its own.
    let trace = take().ok_or_else(|| Error::Output(format!("{}: no trace was collected", path.display())))?;
    trace.write(path)?;
    Ok(trace.warning())
}

/// A CPU span on `track`, from now until the guard is dropped.
#[must_use = "the span ends when the guard is dropped"]
pub struct Span {
    started: Option<(Track, Cow<'static, str>, u64)>,
}

/// Starts a span named `name` on `track` (nothing, when no trace is collected):
/// `let _s = trace::span(Track::Submit, what);`.
pub fn span(track: Track, name: impl Into<Cow<'static, str>>) -> Span {
    Span { started: enabled().then(|| (track, name.into(), cpu_now_ns())) }
}

impl Drop for Span {
    fn drop(&mut self) {
        if let Some((track, name, start)) = self.started.take() {
            let end = cpu_now_ns();
            with(|t| t.add_span(track, name, start, end));
        }
    }
}

/// Adds the GPU frame `times` read from `gpu`'s timestamps after its last submission: a
/// calibration pair is taken now (`Gpu::calibrate`), or, without calibrated timestamps,
/// the frame is placed at the end of that submission's wait. Nothing when no trace is
/// collected.
pub fn gpu_frame(gpu: &Gpu, times: &FrameTimes) {
    if !enabled() {
        return;
    }
    let p = &gpu.properties;
    let uncalibrated = |why: String| GpuClock::AtWaitEnd {
        ns_per_tick: p.timestamp_period as f64,
        valid_bits: p.timestamp_valid_bits,
        why,
    };
    let clock = match (gpu.calibrate(), &gpu.calibrated_timestamps) {
        (Ok(Some(pair)), Some(c)) => {
            GpuClock::Calibrated { pair, source: format!("{}, DEVICE and {}", c.extension, c.host_domain_name()) }
        }
        (Err(e), _) => uncalibrated(e.to_string()),
        _ => uncalibrated(format!(
            "{} offers no VK_KHR_calibrated_timestamps or VK_EXT_calibrated_timestamps with DEVICE and CLOCK_MONOTONIC",
            p.name
        )),
    };
    with(|t| t.add_gpu_frame(&p.name, times, clock));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::timing::{FrameTicks, PassTime};

    /// A frame of two passes: ticks 100 (begin), 140 (gbuffer's end), 200 (shade's end),
    /// 230 (the viewer's present); the shade's own begin timestamp (say 190, late, as
    /// lavapipe writes a compute pass's) is not among them.
    fn frame() -> FrameTimes {
        FrameTimes {
            passes: vec![
                PassTime { name: "gbuffer", ms: 40e-6 * 2.5, counters: None },
                PassTime { name: "shade", ms: 60e-6 * 2.5, counters: None },
            ],
            frame_ms: 100e-6 * 2.5,
            viewer: vec![PassTime { name: "present", ms: 30e-6 * 2.5, counters: None }],
            ticks: Some(FrameTicks { begin: 100, pass_ends: vec![140, 200], viewer_ends: vec![230] }),
        }
    }

    /// A trace as a run makes it: a load, a record, a submit, a wait, the GPU frame
    /// (calibrated: tick 0 at 10 000 ns, 2.5 ns a tick), a read-back and an output file.
    fn synthetic() -> Trace {
        let mut t = Trace::new("gbshade test", 1_000);
        t.add_span(Track::Load, "builtin:sphere".into(), 1_000, 5_000);
        t.add_span(Track::Record, "a frame".into(), 5_000, 9_000);
        t.add_span(Track::Submit, "a frame".into(), 9_000, 9_500);
        t.add_span(Track::Wait, "a frame".into(), 9_500, 11_000);
        let pair =
            Calibration { device_tick: 0, cpu_ns: 10_000, ns_per_tick: 2.5, valid_bits: 64, max_deviation_ns: Some(3) };
        t.add_gpu_frame("test device", &frame(), GpuClock::Calibrated { pair, source: "test".into() });
        t.add_span(Track::Readback, "read-back".into(), 11_000, 11_200);
        t.add_span(Track::Output, "out.png".into(), 11_200, 12_000);
        t
    }

    fn slices(json: &Value) -> Vec<&Value> {
        json["traceEvents"].as_array().unwrap().iter().filter(|e| e["ph"] == "X").collect()
    }

    fn on(json: &Value, track: Track) -> Vec<(f64, f64, String)> {
        slices(json)
            .into_iter()
            .filter(|e| e["tid"] == track.tid())
            .map(|e| {
                let ts = e["ts"].as_f64().unwrap();
                (ts, ts + e["dur"].as_f64().unwrap(), e["name"].as_str().unwrap().to_string())
            })
            .collect()
    }

    // Catches: a key left out of an event (ts, dur, pid, tid, ph, name), a track without
    // its thread_name or two tracks on one tid (tried: Track::Gpu given Output's tid 6:
    // tid 6 named "CPU: output" where "GPU" was wanted), and a file serde_json cannot read
    // back.
    #[test]
    fn the_file_is_trace_event_json_with_every_key_and_every_track_named() {
        let dir = std::env::temp_dir().join(format!("gbshade-trace-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.json");
        synthetic().write(&path).unwrap();
        let json: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).expect("valid JSON");
        let events = json["traceEvents"].as_array().expect("a traceEvents list");
        for e in events {
            for key in ["ph", "pid", "tid", "name"] {
                assert!(!e[key].is_null(), "{key} missing in {e}");
            }
            match e["ph"].as_str().unwrap() {
                "X" => {
                    assert!(e["ts"].is_number() && e["dur"].as_f64().unwrap() >= 0.0, "{e}");
                    assert_eq!(e["pid"], PID);
                }
                "M" => assert!(e["args"].is_object(), "{e}"),
                other => panic!("an event of phase {other}: {e}"),
            }
        }
        let named = |tid: u32| {
            events
                .iter()
                .find(|e| e["ph"] == "M" && e["name"] == "thread_name" && e["tid"] == tid)
                .map(|e| &e["args"]["name"])
        };
        for track in Track::ALL {
            assert_eq!(named(track.tid()).and_then(|n| n.as_str()), Some(track.name()), "{track:?} is named");
        }
        let tids: std::collections::HashSet<u32> = Track::ALL.iter().map(|t| t.tid()).collect();
        assert_eq!(tids.len(), Track::ALL.len(), "one tid a track");
        assert!(events.iter().any(|e| e["name"] == "process_name" && e["args"]["name"] == "gbshade test"));
        for track in Track::ALL {
            assert!(!on(&json, track).is_empty(), "{track:?} has its slice");
        }
        assert_eq!(json["otherData"]["calibration_max_deviation_ns"], 3);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    // Catches: slices written in the order recorded instead of by start (the GPU frame is
    // recorded after its wait), a child sorted before its parent, and slices of one track
    // that overlap without nesting. Tried: a pass drawn from its own begin timestamp
    // (shade from 190: 9.475 us, not gbuffer's end, 9.35; the tiling assertion failed),
    // and Track::Gpu on Output's tid (the output's slice among the GPU's).
    #[test]
    fn slices_are_sorted_nest_or_follow_each_other_and_the_passes_tile_the_frame() {
        let json = synthetic().to_json();
        let starts: Vec<f64> = slices(&json).iter().map(|e| e["ts"].as_f64().unwrap()).collect();
        assert!(starts.windows(2).all(|w| w[0] <= w[1]), "sorted by start: {starts:?}");
        for track in Track::ALL {
            let s = on(&json, track);
            for (i, a) in s.iter().enumerate() {
                for b in &s[i + 1..] {
                    let disjoint = a.1 <= b.0 || b.1 <= a.0;
                    let nested = (a.0 <= b.0 && b.1 <= a.1) || (b.0 <= a.0 && a.1 <= b.1);
                    assert!(disjoint || nested, "{track:?}: {a:?} and {b:?} overlap");
                }
            }
        }
        let gpu = on(&json, Track::Gpu);
        let names: Vec<&str> = gpu.iter().map(|s| s.2.as_str()).collect();
        assert_eq!(names, ["frame", "gbuffer", "shade", "present"], "the frame before the passes it holds");
        let (frame, passes) = (&gpu[0], &gpu[1..3]);
        assert_eq!(passes[0].0, frame.0, "the first pass starts with the frame");
        assert_eq!(passes[0].1, passes[1].0, "each pass starts where the one before it ended");
        assert_eq!(passes[1].1, frame.1, "the last pass ends with the frame");
        assert!(gpu[3].0 >= frame.1, "the viewer's step comes after the frame");
    }

    // Catches: the period not applied (tried: the frame 100 ns long instead of 250), ticks
    // mapped without the pair's CPU time (tried: the frame at -0.75 us instead of 9.25),
    // device ticks taken as CPU nanoseconds, the pair ignored (tried: failed likewise; on
    // lavapipe, whose DEVICE domain is CLOCK_MONOTONIC, only this test sees it), and the
    // submission numbers of the wait and the frame not those of their submit.
    #[test]
    fn the_gpu_frame_is_mapped_through_the_pair_and_the_period() {
        let json = synthetic().to_json();
        let gpu = on(&json, Track::Gpu);
        // Origin 1 000 ns; tick 100 at 10 000 + 100 * 2.5 = 10 250 ns: 9.25 us.
        assert_eq!((gpu[0].0, gpu[0].1), (9.25, 9.5), "the frame");
        assert_eq!((gpu[1].0, gpu[1].1), (9.25, 9.35), "gbuffer, 40 ticks");
        assert_eq!((gpu[2].0, gpu[2].1), (9.35, 9.5), "shade, 60 ticks from gbuffer's end");
        let mut shifted = Trace::new("t", 0);
        let pair = Calibration {
            device_tick: 100,
            cpu_ns: 20_000,
            ns_per_tick: 1.0,
            valid_bits: 64,
            max_deviation_ns: Some(0),
        };
        shifted.add_gpu_frame("d", &frame(), GpuClock::Calibrated { pair, source: "test".into() });
        let gpu = on(&shifted.to_json(), Track::Gpu);
        assert_eq!((gpu[0].0, gpu[0].1), (20.0, 20.1), "tick 100 is the pair's: 20 us");
        let submissions: Vec<&Value> =
            slices(&json).iter().map(|e| &e["args"]["submission"]).filter(|s| !s.is_null()).collect();
        assert!(submissions.len() == 6 && submissions.iter().all(|&s| s == 1), "{submissions:?}");
    }

    // Catches: the fallback placing the frame at its begin instead of ending it at the
    // wait's end, or without the period or the pair (tried both of the latter: the frame at
    // (4.9, 5.0) and (-0.25, 0.0) us instead of (4.75, 5.0)), and the file not saying so.
    #[test]
    fn without_calibration_the_frame_ends_where_its_wait_ended_and_the_file_says_so() {
        let mut t = Trace::new("t", 0);
        t.add_span(Track::Submit, "a frame".into(), 1_000, 1_100);
        t.add_span(Track::Wait, "a frame".into(), 1_100, 5_000);
        let why = "no calibrated timestamps".to_string();
        t.add_gpu_frame("d", &frame(), GpuClock::AtWaitEnd { ns_per_tick: 2.5, valid_bits: 64, why });
        let json = t.to_json();
        let gpu = on(&json, Track::Gpu);
        assert_eq!((gpu[0].0, gpu[0].1), (4.75, 5.0), "100 ticks of 2.5 ns ending at the wait's end, 5 us");
        assert!(
            json["otherData"]["gpu_clock"].as_str().unwrap().starts_with("not calibrated"),
            "{}",
            json["otherData"]
        );
        assert!(json["otherData"]["calibration_max_deviation_ns"].is_null());
        assert!(t.warning().unwrap().contains("not calibrated"));
        assert!(synthetic().warning().is_none());
    }

    #[test]
    fn spans_cost_nothing_and_record_nothing_without_a_trace() {
        // (No other unit test of this binary starts the process-wide trace.)
        assert!(!enabled());
        let s = span(Track::Submit, "a frame");
        assert!(s.started.is_none());
    }
}
