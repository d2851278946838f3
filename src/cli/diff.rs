//! `gbshade diff A.png B.png`: two images compared with FLIP (gbshade::image_diff): the
//! mean and percentiles, the share of pixels over a threshold, the largest channel
//! difference, a heat map, and exit code 3 when a bound is exceeded.

use super::stdout;
use clap::Args;
use gbshade::image_diff::{self, DEFAULT_THRESHOLD};
use gbshade::{output, Error};
use std::path::PathBuf;

#[derive(Args)]
pub struct DiffArgs {
    /// The reference image (PNG).
    #[arg(value_name = "A.png")]
    pub reference: PathBuf,
    /// The image compared with it (PNG, of the same size).
    #[arg(value_name = "B.png")]
    pub test: PathBuf,
    /// Write FLIP's heat map here (black where nothing changed, through purple and orange
    /// to pale yellow at an error of 1).
    #[arg(long, value_name = "OUT.png")]
    pub heatmap: Option<PathBuf>,
    /// Exit with 3 when FLIP's mean is above this.
    #[arg(long, value_name = "FLIP", value_parser = unit_interval)]
    pub max_mean: Option<f64>,
    /// Exit with 3 when FLIP's 99th percentile is above this.
    #[arg(long, value_name = "FLIP", value_parser = unit_interval)]
    pub max_p99: Option<f64>,
    /// The FLIP error above which a pixel counts as differing, for the share printed.
    #[arg(long, value_name = "FLIP", default_value_t = DEFAULT_THRESHOLD as f64, value_parser = unit_interval)]
    pub threshold: f64,
    /// Print the figures as JSON (width, height, mean, p50, p95, p99, max, threshold,
    /// share_above, max_channel_difference, exceeded).
    #[arg(long)]
    pub json: bool,
}

/// A FLIP value: a number in [0, 1].
pub fn unit_interval(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is outside FLIP's range; allowed: 0 to 1")),
        Err(_) => Err(format!("{text:?} is not a number; allowed: 0 to 1")),
    }
}

/// `gbshade diff`.
pub fn run(args: DiffArgs, quiet: bool) -> Result<(), Error> {
    if let Some(path) = &args.heatmap {
        output::prepare_png(path)
            .map_err(|_| Error::usage(format!("--heatmap {path:?}: the heat map is a .png file")))?;
    }
    let a = image_diff::read_png(&args.reference)?;
    let b = image_diff::read_png(&args.test)?;
    let c = image_diff::compare(&a, &b, args.threshold as f32).map_err(|e| match e {
        Error::Usage(m) => Error::usage(format!("{} and {}: {m}", args.reference.display(), args.test.display())),
        e => e,
    })?;
    if let Some(path) = &args.heatmap {
        output::write_png(path, c.width, c.height, &c.heat_map_rgba())?;
        if !quiet {
            gbshade::error::eprint_line(&format!("wrote {}", path.display()));
        }
    }
    let exceeded = c.exceeded(args.max_mean, args.max_p99);
    if args.json {
        let mut value = serde_json::to_value(&c).map_err(|e| Error::Output(e.to_string()))?;
        value["exceeded"] = exceeded.clone().into();
        stdout::println(&serde_json::to_string_pretty(&value).map_err(|e| Error::Output(e.to_string()))?);
    } else if !quiet || !exceeded.is_empty() {
        stdout::print(&c.text());
    }
    if exceeded.is_empty() {
        Ok(())
    } else {
        Err(Error::Differs(format!("the images differ beyond their bounds: {}", exceeded.join("; "))))
    }
}
