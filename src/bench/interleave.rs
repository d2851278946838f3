//! Interleaved, paired measurement of several variants of one frame in one process.
//!
//! This machine's speed changes between processes and, for seconds at a time, within one
//! (about 120 or about 200 ms a frame for the same render). Measured one after another, two
//! variants can fall into different speeds, and their ratio moves by tens of percent from
//! run to run. So every variant is recorded once into a slot of its own
//! (Renderer::prepare_variants) and the variants are submitted in rounds: each round runs
//! every variant once, in an order drawn afresh per round (randomized blocks, so no variant
//! always follows another), warm-up rounds first. A ratio is then estimated from the pairs
//! of one round (stats::Ratio), in which a change of speed falls on both frames.
//!
//! With a precision asked for, rounds go on until every reported interval's half-width is
//! within it, or the time or round limit ends the run; the figures that stopped short are
//! named. A speed change during the run is detected from the first variant's frame over
//! blocks of rounds, and said.

use crate::error::{Error, Result};
use crate::gpu::timing::FrameTimes;
use crate::params::RenderParams;
use crate::passes::GpuMesh;
use crate::renderer::{Renderer, Variants};
use crate::stats::{Estimate, Ratio, SplitMix64};
use serde::Serialize;

/// How long to measure.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Rounds rendered after the first (untimed) round, interleaved like the measured ones,
    /// and not measured.
    pub warmup: u32,
    /// Measured rounds at least.
    pub frames: u32,
    /// Keep measuring until every interval's half-width is within this fraction of its
    /// estimate (0.02: ±2 %); None measures `frames` rounds.
    pub precision: Option<f64>,
    /// With `precision`: stop after this many seconds of measuring even if short of it.
    pub max_seconds: f64,
    /// With `precision`: stop after this many measured rounds even if short of it.
    pub max_frames: u32,
    /// The seed of the rounds' order (the same seed, the same order).
    pub seed: u64,
    /// Epochs the measured rounds are split into, each with the variants prepared anew
    /// (at least `frames` rounds in all; with `precision`, epochs of the same length are
    /// added until it is reached). Fewer when `frames` is smaller.
    pub epochs: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            warmup: 3,
            frames: 12,
            precision: None,
            max_seconds: 120.0,
            max_frames: 2000,
            seed: 0x6762_7368,
            epochs: DEFAULT_EPOCHS,
        }
    }
}

/// Epochs a run's measured rounds are split into by default: enough for a t interval of
/// their spread (5 degrees of freedom), few enough that each holds several rounds.
pub const DEFAULT_EPOCHS: u32 = 6;

/// Measured rounds per block when looking for a speed change.
pub const DRIFT_BLOCK: usize = 8;

/// A run is said to have changed speed when the first variant's block medians differ by
/// more than this factor (the machine's two speeds differ by about 1.6).
pub const DRIFT_FACTOR: f64 = 1.10;

/// What an interleaved run measured.
pub struct Run {
    /// Each measured round's order of variants.
    pub order: Vec<Vec<usize>>,
    /// Per variant, its frame of each measured round (round r is `frames[v][r]`).
    pub frames: Vec<Vec<FrameTimes>>,
    /// Per variant, the CPU wall ms of each measured round's frame.
    pub wall_ms: Vec<Vec<f64>>,
    /// The rounds measured when each epoch ended (the last is `order.len()`).
    pub epoch_ends: Vec<usize>,
    /// Seconds spent measuring (warm-up excluded).
    pub seconds: f64,
    /// Why measuring stopped, and which figures were short of the precision asked.
    pub stop: Stop,
    /// The first variant's median frame per block of DRIFT_BLOCK rounds, milliseconds.
    pub block_medians: Vec<f64>,
}

/// Why an interleaved run stopped.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Stop {
    /// The rounds asked for were measured (no precision asked).
    Frames,
    /// Every interval reached the precision asked.
    Precision,
    /// The time or round limit came first.
    Limit {
        /// The figures still wider than asked: (label, relative half-width).
        short: Vec<(String, f64)>,
    },
}

/// One variant's figures over an interleaved run.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The GPU frame, milliseconds.
    pub frame: Estimate,
    /// Each pass, milliseconds, in frame order.
    pub passes: Vec<(String, Estimate)>,
    /// The frame against the first variant's, from the pairs of each round; None for the
    /// first variant.
    pub ratio_to_first: Option<Ratio>,
}

/// The order of each round: a permutation of 0..n drawn from `rng`.
pub fn round_order(rng: &mut SplitMix64, n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    rng.shuffle(&mut order);
    order
}

/// Measures `cells` (each a mesh and its parameters, counting pipeline statistics with
/// `stats`) in interleaved rounds as `settings` say, in epochs: each epoch prepares the
/// variants anew (Renderer::prepare_variants_of: targets, command buffers and timestamps
/// allocated afresh, while the last epoch's still exist, so at other addresses) and runs
/// one untimed round (the first epoch also compiles the shaders, and `warmup` rounds more)
/// before its measured rounds. `progress` is told after each measured round (rounds done,
/// seconds so far). Returns the run and the last epoch's variants, whose targets hold the
/// last frame of each.
pub fn measure<'m>(
    renderer: &mut Renderer,
    cells: &[(&'m GpuMesh, &RenderParams)],
    stats: bool,
    settings: &Settings,
    mut progress: impl FnMut(usize, f64),
) -> Result<(Run, Variants<'m>)> {
    let n = cells.len();
    if n == 0 {
        return Err(Error::usage("nothing to measure: no variants"));
    }
    if settings.frames == 0 {
        return Err(Error::usage("--frames must be at least 1"));
    }
    let epochs = settings.epochs.clamp(1, settings.frames);
    let per_epoch = settings.frames.div_ceil(epochs) as usize;
    let mut rng = SplitMix64(settings.seed);
    let mut variants = renderer.prepare_variants_of(cells, stats)?;
    let mut run = Run {
        order: Vec::new(),
        frames: vec![Vec::new(); n],
        wall_ms: vec![Vec::new(); n],
        epoch_ends: Vec::new(),
        seconds: 0.0,
        stop: Stop::Frames,
        block_medians: Vec::new(),
    };
    let mut measuring = std::time::Duration::ZERO;
    for epoch in 0.. {
        if epoch > 0 {
            let fresh = renderer.prepare_variants_of(cells, stats)?;
            variants = fresh;
        }
        // One untimed round each epoch: a variant's first frame compiles its shaders
        // (lavapipe compiles at first dispatch) and touches its new targets' pages.
        let untimed = if epoch == 0 { 1 + settings.warmup } else { 1 };
        for _ in 0..untimed {
            for i in round_order(&mut rng, n) {
                variants.submit(i)?;
            }
        }
        let started = std::time::Instant::now();
        for _ in 0..per_epoch {
            let order = round_order(&mut rng, n);
            for &i in &order {
                let (times, wall) = variants.submit(i)?;
                run.frames[i].push(times);
                run.wall_ms[i].push(wall);
            }
            run.order.push(order);
            run.seconds = (measuring + started.elapsed()).as_secs_f64();
            progress(run.order.len(), run.seconds);
            // Past the rounds asked for, an epoch ends early when no precision is asked or
            // the time limit has come.
            let enough = run.order.len() >= settings.frames as usize;
            if enough && (settings.precision.is_none() || run.seconds >= settings.max_seconds) {
                break;
            }
        }
        measuring += started.elapsed();
        run.epoch_ends.push(run.order.len());
        let rounds = run.order.len();
        if rounds < settings.frames as usize {
            continue;
        }
        let Some(precision) = settings.precision else { break };
        let short = short_of(&summarize(&run), precision);
        if short.is_empty() {
            run.stop = Stop::Precision;
            break;
        }
        if run.seconds >= settings.max_seconds || rounds >= settings.max_frames as usize {
            run.stop = Stop::Limit { short };
            break;
        }
    }
    run.block_medians = block_medians(&run.frame_ms(0));
    Ok((run, variants))
}

/// The median of each whole block of DRIFT_BLOCK consecutive values.
pub fn block_medians(frame_ms: &[f64]) -> Vec<f64> {
    frame_ms.chunks(DRIFT_BLOCK).filter(|c| c.len() == DRIFT_BLOCK).map(|c| Estimate::median_of(c).estimate).collect()
}

/// A sentence when block medians of one variant's frames (`block_medians`) moved by more
/// than DRIFT_FACTOR: the machine's speed changed during the run.
pub fn drift(block_medians: &[f64]) -> Option<String> {
    let (lo, hi) = block_medians.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &m| (lo.min(m), hi.max(m)));
    (block_medians.len() >= 2 && hi > DRIFT_FACTOR * lo).then(|| {
        format!(
            "the machine's speed changed during the run: the median frame over blocks of {DRIFT_BLOCK} frames \
             ranged from {lo:.1} to {hi:.1} ms (x{:.2}); ratios from pairs of one round hold, single medians mix the \
             speeds",
            hi / lo
        )
    })
}

impl Run {
    /// The measured rounds.
    pub fn rounds(&self) -> usize {
        self.order.len()
    }

    /// Variant `v`'s frame times, one per round.
    pub fn frame_ms(&self, v: usize) -> Vec<f64> {
        self.frames[v].iter().map(|f| f.frame_ms).collect()
    }

    /// Variant `b` against variant `a` from each round's pair of frames, the interval
    /// widened by the epochs' spread (Estimate::over_epochs).
    pub fn ratio(&self, a: usize, b: usize) -> Ratio {
        Ratio::of_pairs_over_epochs(&self.frame_ms(a), &self.frame_ms(b), &self.epoch_ends)
    }

    /// A sentence when the machine's speed changed during the run (the first variant's
    /// median frame over blocks of DRIFT_BLOCK rounds moved by more than DRIFT_FACTOR).
    pub fn drift(&self) -> Option<String> {
        drift(&self.block_medians)
    }
}

/// Each variant's figures over `run`.
pub fn summarize(run: &Run) -> Vec<Summary> {
    (0..run.frames.len())
        .map(|v| {
            let frames = &run.frames[v];
            let names: Vec<&'static str> =
                frames.first().map(|f| f.passes.iter().map(|p| p.name).collect()).unwrap_or_default();
            let passes = names
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let ms: Vec<f64> = frames.iter().map(|f| f.passes[i].ms).collect();
                    (name.to_string(), Estimate::over_epochs(&ms, &run.epoch_ends))
                })
                .collect();
            Summary {
                frame: Estimate::over_epochs(&run.frame_ms(v), &run.epoch_ends),
                passes,
                ratio_to_first: (v > 0).then(|| run.ratio(0, v)),
            }
        })
        .collect()
}

/// The figures whose interval's half-width is wider than `precision` of their estimate,
/// as ("variant 2 frame", 0.034) with the half-width as a fraction.
pub fn short_of(summaries: &[Summary], precision: f64) -> Vec<(String, f64)> {
    let mut short = Vec::new();
    for (v, s) in summaries.iter().enumerate() {
        let mut check = |what: String, e: &Estimate| {
            let w = e.relative_half_width();
            if !e.ci_exact || w > precision {
                short.push((what, w));
            }
        };
        check(format!("variant {} frame", v + 1), &s.frame);
        for (name, e) in &s.passes {
            check(format!("variant {} {name}", v + 1), e);
        }
        if let Some(r) = &s.ratio_to_first {
            check(format!("variant {} / variant 1", v + 1), &r.ratio);
        }
    }
    short
}

#[cfg(test)]
mod tests {
    use super::*;

    // Caught: one order reused for every round (each variant always in the same place), a
    // round that leaves a variant out or runs one twice.
    #[test]
    fn every_round_runs_every_variant_once_in_an_order_drawn_afresh() {
        let mut rng = SplitMix64(Settings::default().seed);
        let rounds: Vec<Vec<usize>> = (0..60).map(|_| round_order(&mut rng, 3)).collect();
        for r in &rounds {
            let mut sorted = r.clone();
            sorted.sort();
            assert_eq!(sorted, [0, 1, 2], "{r:?}");
        }
        // Each variant comes first in some rounds and last in others, about equally.
        for v in 0..3 {
            let first = rounds.iter().filter(|r| r[0] == v).count();
            assert!((10..=30).contains(&first), "variant {v} first in {first} of 60 rounds");
        }
        // The same seed gives the same order.
        let mut again = SplitMix64(Settings::default().seed);
        assert_eq!(rounds[0], round_order(&mut again, 3));
    }

    fn frame(ms: f64, passes: &[(&'static str, f64)]) -> FrameTimes {
        FrameTimes {
            passes: passes
                .iter()
                .map(|&(name, ms)| crate::gpu::timing::PassTime { name, ms, counters: None })
                .collect(),
            frame_ms: ms,
            viewer: Vec::new(),
            ticks: None,
        }
    }

    fn run_of(a: &[f64], b: &[f64]) -> Run {
        let frames = [a, b]
            .iter()
            .map(|v| v.iter().map(|&ms| frame(ms, &[("gbuffer", 0.4 * ms), ("shade", 0.6 * ms)])).collect())
            .collect();
        Run {
            order: vec![vec![0, 1]; a.len()],
            frames,
            wall_ms: vec![vec![0.0; a.len()]; 2],
            epoch_ends: vec![a.len()],
            seconds: 0.0,
            stop: Stop::Frames,
            block_medians: block_medians(a),
        }
    }

    // Caught: the ratio from the two variants' medians (a speed change between the halves
    // then gives 1.33 or 0.94 instead of 1.25), the ratio's direction (0.8).
    #[test]
    fn a_run_whose_speed_changes_keeps_its_ratio_and_says_so() {
        let speed: Vec<f64> = (0..32).map(|i| if i % 16 < 8 { 120.0 } else { 200.0 }).collect();
        let mut rng = SplitMix64(3);
        let a: Vec<f64> = speed.iter().map(|s| s * (1.0 + 0.005 * rng.normal())).collect();
        let b: Vec<f64> = speed.iter().map(|s| 1.25 * s * (1.0 + 0.005 * rng.normal())).collect();
        let run = run_of(&a, &b);
        let s = summarize(&run);
        let r = s[1].ratio_to_first.expect("the second variant has a ratio");
        assert!(r.ratio.covers(1.25) && r.resolved, "{}", r.format(3));
        assert!(s[0].ratio_to_first.is_none());
        assert_eq!(s[1].passes.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(), ["gbuffer", "shade"]);
        let drift = run.drift().expect("the speed changed");
        assert!(drift.contains("(x1.6"), "{drift}");
        // At one speed: no drift reported.
        let steady = run_of(&a.iter().map(|_| 120.0).collect::<Vec<_>>(), &b);
        assert!(steady.drift().is_none());
    }

    // Caught: a figure's half-width compared with the whole interval's width, an inexact
    // (too few frames) interval counted as precise.
    #[test]
    fn figures_wider_than_the_precision_are_named() {
        let a: Vec<f64> = (0..20).map(|i| 100.0 + (i % 5) as f64).collect();
        let b: Vec<f64> = a.iter().map(|x| 1.5 * x).collect();
        let s = summarize(&run_of(&a, &b));
        // a's interval is [101, 103]: a half-width of 1 % of 102.
        let w = s[0].frame.relative_half_width();
        assert!((w - 1.0 / 102.0).abs() < 1e-9, "{w}");
        assert!(short_of(&s, 0.02).is_empty(), "{:?}", short_of(&s, 0.02));
        let short = short_of(&s, 0.005);
        assert!(short.iter().any(|(what, _)| what == "variant 1 frame"), "{short:?}");
        // The ratio is exactly 1.5 in every pair: never short.
        assert!(!short.iter().any(|(what, _)| what == "variant 2 / variant 1"), "{short:?}");
        let few = summarize(&run_of(&a[..4], &b[..4]));
        assert!(
            short_of(&few, 0.5).iter().any(|(what, _)| what == "variant 1 frame"),
            "4 frames give no 95 % interval"
        );
    }
}
