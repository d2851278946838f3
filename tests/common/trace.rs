//! Reads a `--trace` file (the Chrome trace-event format src/gpu/trace.rs writes) and checks
//! what every trace of gbshade holds, for tests/timing.rs and tests/cli/cli_outputs.rs.

use serde_json::Value;
use std::collections::HashMap;

/// A complete slice: its track (tid), name, start and end (microseconds) and args.
#[derive(Clone, Debug)]
pub struct Slice {
    pub tid: u64,
    pub name: String,
    pub ts: f64,
    pub end: f64,
    pub args: Value,
}

impl Slice {
    fn submission(&self) -> Option<u64> {
        self.args["submission"].as_u64()
    }
}

/// One GPU frame as the trace shows it: its submission, span and passes.
#[derive(Clone, Debug)]
pub struct Frame {
    pub submission: u64,
    pub slice: Slice,
    /// The technique's passes, in order (the viewer's steps apart).
    pub passes: Vec<Slice>,
}

/// The parsed file.
pub struct Trace {
    pub json: Value,
    pub slices: Vec<Slice>,
    /// Each track's name, by tid (thread_name metadata).
    pub tracks: HashMap<u64, String>,
}

impl Trace {
    pub fn read(path: &std::path::Path) -> Trace {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Trace::parse(serde_json::from_slice(&bytes).expect("the trace is valid JSON"))
    }

    pub fn parse(json: Value) -> Trace {
        let events = json["traceEvents"].as_array().expect("traceEvents");
        let mut tracks = HashMap::new();
        let mut slices = Vec::new();
        for e in events {
            for key in ["ph", "pid", "tid", "name"] {
                assert!(!e[key].is_null(), "{key} missing in {e}");
            }
            match e["ph"].as_str().unwrap() {
                "M" if e["name"] == "thread_name" => {
                    tracks.insert(e["tid"].as_u64().unwrap(), e["args"]["name"].as_str().unwrap().to_string());
                }
                "M" => {}
                "X" => {
                    let ts = e["ts"].as_f64().expect("ts");
                    let dur = e["dur"].as_f64().expect("dur");
                    assert!(dur >= 0.0, "{e}");
                    slices.push(Slice {
                        tid: e["tid"].as_u64().unwrap(),
                        name: e["name"].as_str().unwrap().to_string(),
                        ts,
                        end: ts + dur,
                        args: e["args"].clone(),
                    });
                }
                other => panic!("an event of phase {other}: {e}"),
            }
        }
        for s in &slices {
            assert!(tracks.contains_key(&s.tid), "slice {s:?} on an unnamed track");
        }
        Trace { json, slices, tracks }
    }

    /// The tid of the track named `name`.
    pub fn tid(&self, name: &str) -> u64 {
        *self.tracks.iter().find(|(_, n)| n.as_str() == name).unwrap_or_else(|| panic!("no track {name}")).0
    }

    /// The slices on the track named `name`, in the file's order.
    pub fn on(&self, name: &str) -> Vec<&Slice> {
        let tid = self.tid(name);
        self.slices.iter().filter(|s| s.tid == tid).collect()
    }

    /// The calibration's stated largest deviation, microseconds (asserted present: the
    /// GPU frames were calibrated).
    pub fn deviation_us(&self) -> f64 {
        let other = &self.json["otherData"];
        assert!(other["gpu_clock"].as_str().unwrap_or_default().starts_with("calibrated:"), "{other}");
        other["calibration_max_deviation_ns"].as_f64().expect("a stated deviation") / 1e3
    }

    /// Checks every GPU frame and returns them in order:
    /// - its passes' slices sum to its own within 1 %, and tile it: the first starts with
    ///   it, each starts where the one before ended, the last ends with it (to the file's
    ///   1 ns resolution);
    /// - it and its passes lie within its submission's span on the CPU tracks, from the
    ///   submit's start to the fence wait's end, widened by the calibration's stated
    ///   deviation; its submit ends before its wait starts;
    /// - frames follow each other: each ends before the next starts, each its own
    ///   submission, in increasing order.
    pub fn frames(&self) -> Vec<Frame> {
        let dev = self.deviation_us();
        let ns = 1.5e-3; // the file's resolution, 1 ns, and float rounding
        let gpu = self.on("GPU");
        let submits: HashMap<u64, &Slice> =
            self.on("CPU: submit").into_iter().map(|s| (s.submission().expect("numbered"), s)).collect();
        let waits: HashMap<u64, &Slice> =
            self.on("CPU: wait (fence)").into_iter().map(|s| (s.submission().expect("numbered"), s)).collect();
        let mut frames = Vec::new();
        for frame in gpu.iter().filter(|s| s.name == "frame") {
            let submission = frame.submission().expect("a GPU frame names its submission");
            let passes: Vec<Slice> = gpu
                .iter()
                .filter(|s| s.name != "frame" && s.submission() == Some(submission) && s.args["viewer"].is_null())
                .map(|s| (*s).clone())
                .collect();
            assert!(!passes.is_empty(), "frame {submission} has passes");
            let sum: f64 = passes.iter().map(|p| p.end - p.ts).sum();
            let dur = frame.end - frame.ts;
            assert!(
                (sum - dur).abs() <= 0.01 * dur,
                "frame {submission}: passes sum to {sum} us, the frame is {dur} us"
            );
            assert!((passes[0].ts - frame.ts).abs() <= ns, "frame {submission}: {passes:?} start with {frame:?}");
            for w in passes.windows(2) {
                assert!(
                    (w[1].ts - w[0].end).abs() <= ns,
                    "frame {submission}: {} starts where {} ended",
                    w[1].name,
                    w[0].name
                );
            }
            assert!((passes.last().unwrap().end - frame.end).abs() <= ns, "frame {submission}: the last pass ends it");
            let (submit, wait) = (submits[&submission], waits[&submission]);
            assert!(submit.end <= wait.ts, "submission {submission}: submit {submit:?} before wait {wait:?}");
            for s in std::iter::once(&**frame).chain(&passes) {
                assert!(
                    s.ts >= submit.ts - dev - ns && s.end <= wait.end + dev + ns,
                    "submission {submission}: {} [{}, {}] us is outside its submit-to-wait span [{}, {}] us (deviation {dev} us)",
                    s.name,
                    s.ts,
                    s.end,
                    submit.ts,
                    wait.end
                );
            }
            frames.push(Frame { submission, slice: (*frame).clone(), passes });
        }
        for w in frames.windows(2) {
            assert!(w[0].submission < w[1].submission, "frames in submission order");
            assert!(
                w[0].slice.end <= w[1].slice.ts + ns,
                "frame {} ends before {} starts",
                w[0].submission,
                w[1].submission
            );
        }
        frames
    }

    /// The names of each frame's passes, in order.
    pub fn pass_names(frames: &[Frame]) -> Vec<Vec<String>> {
        frames.iter().map(|f| f.passes.iter().map(|p| p.name.clone()).collect()).collect()
    }
}
