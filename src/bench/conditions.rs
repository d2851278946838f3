//! The conditions a timing was measured under, recorded in every timing file and judged:
//! the load average before and after, the CPU model and count, llvmpipe's thread count,
//! the device and driver, a GPU's clocks where its driver reports them, and the warnings a
//! reader needs (the load rose past the cores, the speed changed during the run).

use serde::Serialize;

/// What the machine was doing and what measured.
#[derive(Clone, Debug, Serialize)]
pub struct Conditions {
    /// /proc/loadavg's 1, 5 and 15 minute averages when the measurement began.
    pub load_before: Option<[f64; 3]>,
    /// The same when it ended.
    pub load_after: Option<[f64; 3]>,
    /// The CPU's model name (/proc/cpuinfo).
    pub cpu_model: Option<String>,
    /// Logical CPUs this process may use.
    pub cpus: usize,
    /// llvmpipe's rasterizer threads: LP_NUM_THREADS when set, else Mesa's default (the
    /// CPU count, at most 32); only meaningful on llvmpipe.
    pub llvmpipe_threads: String,
    /// The device's name.
    pub device: String,
    /// The driver's own description.
    pub driver: String,
    /// The GPU's clocks, where a driver tool reports them (nvidia-smi's SM and memory
    /// clocks, MHz); None elsewhere (lavapipe has none).
    pub gpu_clocks: Option<String>,
    /// Seconds the measurement took.
    pub seconds: f64,
    /// What a reader should know before trusting the figures.
    pub warnings: Vec<String>,
}

impl Conditions {
    /// The conditions as a measurement on `gpu` begins.
    pub fn begin(gpu: &crate::gpu::Gpu) -> Conditions {
        let p = &gpu.properties;
        let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        Conditions {
            load_before: load_average(),
            load_after: None,
            cpu_model: cpu_model(),
            cpus,
            llvmpipe_threads: match std::env::var("LP_NUM_THREADS") {
                Ok(v) => format!("{v} (LP_NUM_THREADS)"),
                Err(_) => format!("{} (default: the CPU count)", cpus.min(32)),
            },
            device: p.name.clone(),
            driver: p.driver.clone(),
            gpu_clocks: gpu_clocks(),
            seconds: 0.0,
            warnings: Vec::new(),
        }
    }

    /// The conditions once the measurement has ended after `seconds`: the load after, and
    /// a warning when it rose past the cores; `drift` is the run's own finding of a speed
    /// change (bench::interleave::Run::drift), if any.
    pub fn end(mut self, seconds: f64, drift: Option<String>) -> Conditions {
        self.load_after = load_average();
        self.seconds = seconds;
        let own = self.llvmpipe_threads.split_whitespace().next().and_then(|n| n.parse().ok()).unwrap_or(1);
        self.warnings.extend(load_warning(self.load_before, self.load_after, self.cpus, own));
        self.warnings.extend(drift);
        self
    }

    /// One line for the printed report: "load 0.12 -> 1.98 (2 CPUs), llvmpipe threads 2".
    pub fn summary(&self) -> String {
        let load = |l: Option<[f64; 3]>| l.map(|l| format!("{:.2}", l[0])).unwrap_or_else(|| "?".into());
        let mut line = format!(
            "conditions: load {} -> {} ({} CPUs{}), llvmpipe threads {}, {} s",
            load(self.load_before),
            load(self.load_after),
            self.cpus,
            self.cpu_model.as_deref().map(|m| format!(", {m}")).unwrap_or_default(),
            self.llvmpipe_threads,
            format_args!("{:.1}", self.seconds)
        );
        if let Some(c) = &self.gpu_clocks {
            line += &format!(", clocks {c}");
        }
        for w in &self.warnings {
            line += &format!("\nwarning: {w}");
        }
        line
    }
}

/// A warning when the 1-minute load average, before or after the run, was past what the
/// run itself puts on the cores: the CPUs it may use, plus its own `threads` (llvmpipe's
/// rasterizer threads count in the load while they run, and the previous run's in the
/// average for a minute after). Beyond that, other work shared the cores.
pub fn load_warning(before: Option<[f64; 3]>, after: Option<[f64; 3]>, cpus: usize, threads: usize) -> Option<String> {
    let worst = [before, after].iter().flatten().map(|l| l[0]).fold(f64::NAN, f64::max);
    (worst > (cpus + threads) as f64).then(|| {
        format!(
            "the load average reached {worst:.2} on {cpus} CPUs (this run's own {threads} rasterizer thread(s) \
             included): other work shared the cores, and the times may be slower and wider than on an idle machine"
        )
    })
}

fn load_average() -> Option<[f64; 3]> {
    parse_loadavg(&std::fs::read_to_string("/proc/loadavg").ok()?)
}

/// The three averages of a /proc/loadavg line.
pub fn parse_loadavg(text: &str) -> Option<[f64; 3]> {
    let mut it = text.split_whitespace().map(|w| w.parse::<f64>().ok());
    Some([it.next()??, it.next()??, it.next()??])
}

fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

/// nvidia-smi's current SM and memory clocks, when the tool is there and answers.
fn gpu_clocks() -> Option<String> {
    let out = std::process::Command::new("nvidia-smi")
        .args(["--query-gpu=clocks.sm,clocks.mem", "--format=csv,noheader"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    (out.status.success() && !text.trim().is_empty()).then(|| format!("SM, memory: {}", text.trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    // Caught: the warning from the 15-minute average (it reads 0.40 below), a comparison
    // with the cores reversed, the run's own threads not allowed for (2.51 on 2 CPUs and
    // 2 threads then warns).
    #[test]
    fn the_load_is_parsed_and_judged_against_the_cores() {
        let l = parse_loadavg("4.51 1.02 0.40 3/211 4242\n").unwrap();
        assert_eq!(l, [4.51, 1.02, 0.40]);
        assert!(parse_loadavg("nonsense").is_none());
        assert!(load_warning(Some([0.1; 3]), Some(l), 2, 2).unwrap().contains("4.51 on 2 CPUs"));
        assert!(load_warning(Some([4.2, 0.0, 0.0]), Some([0.1; 3]), 2, 2).is_some(), "already loaded before");
        assert!(load_warning(Some([0.1; 3]), Some([2.51, 5.0, 5.0]), 2, 2).is_none(), "the run's own load");
        assert!(load_warning(None, None, 2, 2).is_none());
    }
}
