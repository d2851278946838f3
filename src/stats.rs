//! The statistics every timing figure carries: a median with its 95 % confidence interval,
//! outliers counted and classified, and a ratio of two variants estimated from paired
//! frames. Plain values in, plain values out: the GPU, the benches and the viewer all call
//! these.
//!
//! The interval of a median is the distribution-free one from order statistics (the
//! sign-test interval): for n samples of any continuous distribution, the median lies
//! between the l-th and the (n + 1 - l)-th smallest with probability 1 - 2 P(B <= l - 1),
//! B ~ Binomial(n, 1/2). It needs no resampling, so the same frames always give the same
//! interval, and unlike a percentile bootstrap of the median (whose resamples can only take
//! the sample's own values) it keeps its stated coverage at the 10 to 30 frames a cell
//! measures. `tests` check the coverage on synthetic samples of known median.
//!
//! A ratio (GBS against RS, a variant against the first) is the median of the per-pair
//! ratios b_i / a_i, pair i being the frames of the two variants in the same interleaved
//! round, with the same interval over the pair ratios: a change in the machine's speed
//! between rounds falls on both frames of a pair and cancels in its ratio.

use serde::{Deserialize, Serialize};

/// The confidence of every interval reported.
pub const CONFIDENCE: f64 = 0.95;

/// Below this many samples no 95 % interval exists from order statistics: (min, max)
/// covers the median with probability 1 - 2^(1-n), 93.75 % at n = 5.
pub const MIN_SAMPLES_FOR_CI: usize = 6;

/// Outliers by Tukey's fences, as criterion.rs and hyperfine classify them: mild beyond
/// 1.5 interquartile ranges from the quartiles, severe beyond 3.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Outliers {
    /// Below Q1 - 3 IQR.
    pub low_severe: usize,
    /// Between Q1 - 3 IQR and Q1 - 1.5 IQR.
    pub low_mild: usize,
    /// Between Q3 + 1.5 IQR and Q3 + 3 IQR.
    pub high_mild: usize,
    /// Above Q3 + 3 IQR.
    pub high_severe: usize,
}

impl Outliers {
    /// The outliers of `values` (in any order).
    pub fn of(values: &[f64]) -> Outliers {
        let sorted = sorted(values);
        if sorted.len() < 4 {
            return Outliers::default();
        }
        let (q1, q3) = (quantile(&sorted, 0.25), quantile(&sorted, 0.75));
        let iqr = q3 - q1;
        let mut o = Outliers::default();
        for &v in &sorted {
            if v < q1 - 3.0 * iqr {
                o.low_severe += 1;
            } else if v < q1 - 1.5 * iqr {
                o.low_mild += 1;
            } else if v > q3 + 3.0 * iqr {
                o.high_severe += 1;
            } else if v > q3 + 1.5 * iqr {
                o.high_mild += 1;
            }
        }
        o
    }

    /// All outliers, mild and severe.
    pub fn total(&self) -> usize {
        self.low_severe + self.low_mild + self.high_mild + self.high_severe
    }

    /// "2 (1 high mild, 1 high severe)", or "0".
    pub fn describe(&self) -> String {
        let parts: Vec<String> = [
            (self.low_severe, "low severe"),
            (self.low_mild, "low mild"),
            (self.high_mild, "high mild"),
            (self.high_severe, "high severe"),
        ]
        .iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, what)| format!("{n} {what}"))
        .collect();
        match parts.is_empty() {
            true => "0".into(),
            false => format!("{} ({})", self.total(), parts.join(", ")),
        }
    }
}

/// A median with its 95 % interval and outliers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The sample median.
    pub estimate: f64,
    /// The 95 % confidence interval of the median, [low, high]; with fewer than
    /// MIN_SAMPLES_FOR_CI samples the whole range (and `ci_exact` false).
    pub ci95: [f64; 2],
    /// Whether `ci95` reaches 95 % (false: too few samples, the range covers less).
    pub ci_exact: bool,
    /// Samples.
    pub n: usize,
    /// Outliers among the samples.
    pub outliers: Outliers,
}

impl Estimate {
    /// The median of `values` with its interval; NaN estimate for no values.
    pub fn median_of(values: &[f64]) -> Estimate {
        let sorted = sorted(values);
        let n = sorted.len();
        if n == 0 {
            return Estimate {
                estimate: f64::NAN,
                ci95: [f64::NAN; 2],
                ci_exact: false,
                n,
                outliers: Outliers::default(),
            };
        }
        let (lo, hi) = median_ci_ranks(n);
        Estimate {
            estimate: quantile(&sorted, 0.5),
            ci95: [sorted[lo], sorted[hi]],
            ci_exact: n >= MIN_SAMPLES_FOR_CI,
            n,
            outliers: Outliers::of(&sorted),
        }
    }

    /// The median of `values` measured in epochs (the values up to each of `epoch_ends`,
    /// in order), each with freshly allocated targets and command buffers: the interval is
    /// the order statistics' over all values widened, where the epochs disagree more than
    /// that allows, to the t interval of the epochs' medians (mean ± t(0.975, E-1) s / √E).
    /// On this machine a pass's cost moves from one run to the next by more than the frames
    /// of one run vary (the same pass, the same allocation, tens of seconds apart, and
    /// another allocation), so an interval from one run's frames alone does not cover the
    /// next run's estimate; the epochs' spread measures that variation inside the run.
    pub fn over_epochs(values: &[f64], epoch_ends: &[usize]) -> Estimate {
        let clean: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
        let mut e = Estimate::median_of(&clean);
        let mut start = 0;
        let medians: Vec<f64> = epoch_ends
            .iter()
            .filter_map(|&end| {
                let end = end.min(values.len());
                let epoch: Vec<f64> = values[start.min(end)..end].iter().copied().filter(|v| !v.is_nan()).collect();
                start = end;
                (!epoch.is_empty()).then(|| Estimate::median_of(&epoch).estimate)
            })
            .collect();
        let k = medians.len();
        if k >= 3 && e.ci_exact {
            let mean = medians.iter().sum::<f64>() / k as f64;
            let var = medians.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
            let half = t_975(k - 1) * (var / k as f64).sqrt();
            e.ci95 = [e.ci95[0].min(mean - half), e.ci95[1].max(mean + half)];
        }
        e
    }

    /// The interval's half-width as a fraction of the estimate (0.02 is ±2 %).
    pub fn relative_half_width(&self) -> f64 {
        let half = 0.5 * (self.ci95[1] - self.ci95[0]);
        if self.estimate.abs() > 0.0 {
            half / self.estimate.abs()
        } else {
            f64::INFINITY
        }
    }

    /// Whether `value` lies in the interval.
    pub fn covers(&self, value: f64) -> bool {
        self.ci95[0] <= value && value <= self.ci95[1]
    }

    /// "1.234 [1.210, 1.260]" with `decimals` decimals.
    pub fn format(&self, decimals: usize) -> String {
        format!("{:.d$} [{:.d$}, {:.d$}]", self.estimate, self.ci95[0], self.ci95[1], d = decimals)
    }
}

/// A ratio of two variants estimated from paired frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ratio {
    /// The median pair ratio b / a, its interval and the pair ratios' outliers.
    #[serde(flatten)]
    pub ratio: Estimate,
    /// Whether the interval excludes 1: the two variants' difference is resolved. A ratio
    /// whose interval holds 1 is wider than the difference it shows and is marked so.
    pub resolved: bool,
}

impl Ratio {
    /// b_i / a_i over the pairs (`a` and `b` the same length, pair i measured together).
    pub fn of_pairs(a: &[f64], b: &[f64]) -> Ratio {
        Ratio::of_pairs_over_epochs(a, b, &[a.len()])
    }

    /// As `of_pairs`, the pairs measured in epochs that end at `epoch_ends` (rounds), whose
    /// spread widens the interval (Estimate::over_epochs).
    pub fn of_pairs_over_epochs(a: &[f64], b: &[f64], epoch_ends: &[usize]) -> Ratio {
        assert_eq!(a.len(), b.len(), "a ratio's samples come in pairs");
        // A pair whose first frame took no time has no ratio; it stays in its epoch as NaN
        // and is left out there.
        let ratios: Vec<f64> = a.iter().zip(b).map(|(a, b)| if *a > 0.0 { b / a } else { f64::NAN }).collect();
        let ratio = Estimate::over_epochs(&ratios, epoch_ends);
        Ratio { ratio, resolved: ratio.ci_exact && !ratio.covers(1.0) }
    }

    /// "1.234 [1.210, 1.260]", with " (unresolved)" when the interval holds 1.
    pub fn format(&self, decimals: usize) -> String {
        let mark = if self.resolved { "" } else { " (unresolved)" };
        format!("{}{mark}", self.ratio.format(decimals))
    }
}

/// The ranks (0-based, into the sorted samples) of the median's 95 % interval
/// [x_(l), x_(n-1-l)]: the median falls below x_(l) when at most l samples do, so the
/// interval covers it with probability 1 - 2 P(B <= l), B ~ Binomial(n, 1/2), and l is the
/// largest with 2 P(B <= l) <= 0.05; with fewer than MIN_SAMPLES_FOR_CI samples, the whole
/// range.
pub fn median_ci_ranks(n: usize) -> (usize, usize) {
    if n == 0 {
        return (0, 0);
    }
    let alpha = 1.0 - CONFIDENCE;
    // P(B <= k) summed in logs of binomial coefficients (exact enough for n up to 10^6).
    let log_half_n = -(n as f64) * std::f64::consts::LN_2;
    let mut log_choose = 0.0; // ln C(n, 0)
    let mut cdf = 0.0;
    let mut l = 0; // the samples cut from each end
    for k in 0..n {
        cdf += (log_choose + log_half_n).exp(); // P(B <= k)
        if 2.0 * cdf > alpha {
            break;
        }
        l = k;
        log_choose += ((n - k) as f64).ln() - ((k + 1) as f64).ln();
    }
    let l = l.min((n - 1) / 2);
    (l, n - 1 - l)
}

/// Student's t distribution's 97.5 % quantile for `df` degrees of freedom (two-sided 95 %).
pub fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::INFINITY,
        1..=30 => TABLE[df - 1],
        // The normal quantile with the first term of its expansion in 1/df.
        _ => 1.959_964 * (1.0 + 1.0 / (4.0 * df as f64)) + 1.959_964f64.powi(3) / (4.0 * df as f64),
    }
}

/// The values sorted, NaNs last.
fn sorted(values: &[f64]) -> Vec<f64> {
    let mut s = values.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    s
}

/// The q-quantile of sorted values by linear interpolation between order statistics (the
/// median of an even count is the mean of the middle two).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let at = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, frac) = (at.floor() as usize, at.fract());
    match sorted.get(i + 1) {
        Some(next) if frac > 0.0 => sorted[i] + frac * (next - sorted[i]),
        _ => sorted[i],
    }
}

/// A small deterministic generator (SplitMix64) for the randomized interleaving order and
/// the statistics' tests: no dependency, and the same seed gives the same order.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_f64() * n as f64) as usize % n.max(1)
    }

    /// Shuffles `items` (Fisher-Yates).
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            items.swap(i, self.below(i + 1));
        }
    }

    /// A standard normal deviate (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.next_f64(); // (0, 1]
        let v = self.next_f64();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coverage of the median's interval over `trials` samples of `n` from `draw`, whose
    /// true median is `median`.
    fn coverage(n: usize, trials: usize, median: f64, mut draw: impl FnMut(&mut SplitMix64) -> f64) -> f64 {
        let mut rng = SplitMix64(12345);
        let covered = (0..trials)
            .filter(|_| {
                let sample: Vec<f64> = (0..n).map(|_| draw(&mut rng)).collect();
                Estimate::median_of(&sample).covers(median)
            })
            .count();
        covered as f64 / trials as f64
    }

    // Caught: the ranks one too wide each side (coverage 99 %+ at n 20, the upper check),
    // one too narrow (coverage about 88 % at n 20, the lower check), the binomial's factor
    // 2 dropped (one-sided 95 %: about 90 %).
    #[test]
    fn the_median_interval_covers_the_true_median_at_the_stated_rate() {
        // A skewed, heavy-tailed frame-time-like distribution: lognormal, median e^mu.
        let mu = 4.8f64;
        for n in [6usize, 10, 20, 30, 60, 120] {
            let c = coverage(n, 4000, mu.exp(), |r| (mu + 0.3 * r.normal()).exp());
            // The order-statistic interval is conservative (at least 95 %, discretely more);
            // 4000 trials put a 1.5-point sampling band around the true rate.
            let (lo, hi) = median_ci_ranks(n);
            let exact = exact_coverage(n, lo);
            assert!((c - exact).abs() < 0.015, "n {n}: coverage {c:.4} against the exact {exact:.4}");
            assert!(exact >= CONFIDENCE, "n {n}: ranks ({lo}, {hi}) give only {exact:.4}");
            // The tightest interval that keeps 95 %: one rank narrower drops below it.
            if lo + 1 < n / 2 {
                assert!(exact_coverage(n, lo + 1) < CONFIDENCE, "n {n}: the interval is wider than needed");
            }
        }
        // A bimodal distribution like this machine's two speeds (120 and 200 ms, 60/40):
        // the true median is in the lower mode's upper half, 120 + 2 Phi^-1(5/6) sigma.
        let c = coverage(40, 4000, 120.0 + 3.0 * 0.967_421_566, |r| {
            if r.next_f64() < 0.6 {
                120.0 + 3.0 * r.normal()
            } else {
                200.0 + 3.0 * r.normal()
            }
        });
        assert!(c >= CONFIDENCE - 0.015, "bimodal: coverage {c:.4}");
    }

    /// P(x_(lo) <= median <= x_(n-1-lo)) (0-based) for n samples of a continuous
    /// distribution: 1 - 2 P(B <= lo).
    fn exact_coverage(n: usize, lo: usize) -> f64 {
        let mut below = 0.0;
        let mut choose = 1.0f64;
        for k in 0..=lo {
            below += choose * 0.5f64.powi(n as i32);
            choose *= (n - k) as f64 / (k + 1) as f64;
        }
        1.0 - 2.0 * below
    }

    #[test]
    fn known_ranks_and_small_samples() {
        // Tables of the sign-test interval: n 6 -> (x1, x6); 10 -> (x2, x9); 20 -> (x6, x15).
        assert_eq!(median_ci_ranks(6), (0, 5));
        assert_eq!(median_ci_ranks(10), (1, 8));
        assert_eq!(median_ci_ranks(20), (5, 14));
        assert_eq!(median_ci_ranks(1), (0, 0));
        let e = Estimate::median_of(&[3.0, 1.0, 2.0]);
        assert_eq!((e.estimate, e.ci95, e.ci_exact), (2.0, [1.0, 3.0], false));
        let e = Estimate::median_of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!(e.estimate, 2.5, "the median of an even count is the middle two's mean");
        assert!(Estimate::median_of(&[]).estimate.is_nan());
    }

    // Caught: a ratio of the medians instead of the median of the pair ratios (the drifting
    // pairs below give 1.5 [..] unresolved-wide intervals), a and b swapped (0.8).
    #[test]
    fn a_ratio_from_pairs_cancels_a_speed_change_that_medians_do_not() {
        // The machine's speed jumps from 120 to 200 ms mid-run; b costs 1.25 a in every pair.
        let mut rng = SplitMix64(7);
        let speed: Vec<f64> = (0..40).map(|i| if i < 25 { 120.0 } else { 200.0 }).collect();
        let a: Vec<f64> = speed.iter().map(|s| s * (1.0 + 0.01 * rng.normal())).collect();
        let b: Vec<f64> = speed.iter().map(|s| 1.25 * s * (1.0 + 0.01 * rng.normal())).collect();
        let r = Ratio::of_pairs(&a, &b);
        assert!(r.ratio.covers(1.25) && r.resolved, "{}", r.format(3));
        assert!(r.ratio.relative_half_width() < 0.01, "{}", r.format(4));
        // The two medians taken apart: b's half of the run at the slow speed against a's.
        let apart = Estimate::median_of(&b[25..]).estimate / Estimate::median_of(&a[..25]).estimate;
        assert!((apart - 1.25).abs() > 0.5, "{apart}");
        // Equal variants: unresolved, interval holds 1.
        let same = Ratio::of_pairs(&a, &a.iter().map(|x| x * (1.0 + 0.01 * rng.normal())).collect::<Vec<_>>());
        assert!(!same.resolved && same.ratio.covers(1.0), "{}", same.format(3));
        assert!(same.format(3).ends_with("(unresolved)"));
    }

    // Caught: fences at 1.5 and 3 swapped (the severe one counted mild), the IQR from the
    // unsorted values.
    #[test]
    fn outliers_are_classified_by_tukeys_fences() {
        // 41 values evenly from 10 to 20 and one outlier of each kind: quartiles 12.25 and
        // 17.75 (IQR 5.5), so mild beyond 4.0 / 26.0, severe beyond -4.25 / 34.25.
        let mut v: Vec<f64> = (0..=40).map(|i| 10.0 + 0.25 * i as f64).collect();
        v.extend([30.0, 40.0, 0.0, -10.0]);
        v.reverse();
        let sorted = super::sorted(&v);
        let (q1, q3) = (quantile(&sorted, 0.25), quantile(&sorted, 0.75));
        assert_eq!((q1, q3), (12.25, 17.75));
        let o = Outliers::of(&v);
        assert_eq!(o, Outliers { low_severe: 1, low_mild: 1, high_mild: 1, high_severe: 1 }, "{o:?}");
        assert_eq!(o.describe(), "4 (1 low severe, 1 low mild, 1 high mild, 1 high severe)");
        assert_eq!(Outliers::of(&[1.0, 1.0, 1.0, 1.0, 1.0]).total(), 0);
    }

    // Caught: the epochs ignored (the interval stays the frames' own, which holds neither
    // epoch's centre), the t quantile replaced by 1.96 (half-width 0.76 of the right one),
    // the epochs' spread divided by k instead of its root.
    #[test]
    fn epochs_that_disagree_widen_the_interval_to_their_t_interval() {
        // Three epochs of 20 values each, centred on 1.00, 1.02 and 1.04, spread 0.001.
        let mut rng = SplitMix64(9);
        let values: Vec<f64> = (0..60).map(|i| 1.0 + 0.02 * (i / 20) as f64 + 0.001 * rng.normal()).collect();
        let alone = Estimate::median_of(&values);
        let e = Estimate::over_epochs(&values, &[20, 40, 60]);
        assert_eq!(e.estimate, alone.estimate, "the same median");
        // Epoch medians about 1.00, 1.02, 1.04: mean 1.02, s 0.02, t(0.975, 2) 4.303.
        let half = 4.303 * 0.02 / 3f64.sqrt();
        let got = 0.5 * (e.ci95[1] - e.ci95[0]);
        assert!((got - half).abs() < 0.1 * half, "half-width {got} against {half}");
        assert!(got > 3.0 * 0.5 * (alone.ci95[1] - alone.ci95[0]));
        // Six epochs that agree (one distribution throughout) keep about the frames' own
        // interval: never narrower, and the epochs' t interval (5 degrees of freedom) is
        // of the same size.
        let steady: Vec<f64> = (0..60).map(|_| 1.0 + 0.001 * rng.normal()).collect();
        let a = Estimate::median_of(&steady);
        let b = Estimate::over_epochs(&steady, &[10, 20, 30, 40, 50, 60]);
        assert!(b.ci95[0] <= a.ci95[0] && b.ci95[1] >= a.ci95[1], "{a:?} {b:?}");
        assert!((b.ci95[1] - b.ci95[0]) < 3.0 * (a.ci95[1] - a.ci95[0]), "{a:?} {b:?}");
        assert_eq!(t_975(5), 2.571);
        assert!((t_975(40) - 2.021).abs() < 0.002, "{}", t_975(40));
    }

    #[test]
    fn the_generator_is_deterministic_and_shuffles_every_order() {
        let mut a = SplitMix64(1);
        let mut b = SplitMix64(1);
        assert_eq!(a.next_u64(), b.next_u64());
        let mut seen = std::collections::HashSet::new();
        for _ in 0..200 {
            let mut order = [0, 1, 2];
            a.shuffle(&mut order);
            seen.insert(order);
        }
        assert_eq!(seen.len(), 6, "all 3! orders appear");
    }
}
