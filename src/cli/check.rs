//! `gbshade check MANIFEST.toml`: golden-image checks for CI. The manifest lists renders
//! (`[[render]]`: a name, render's arguments, a reference image relative to the manifest,
//! FLIP tolerances); every render runs in one process on one device (batch's parser and
//! device: cli/batch.rs, cli/render.rs), is compared with its reference by FLIP
//! (gbshade::image_diff), and a report is written (cli/check_report.rs: Markdown and an
//! HTML page with reference, new and heat map side by side). Exit code 3 on any
//! regression or missing reference; `--bless` writes the references instead.

use super::batch::{self, JobFlags};
use super::check_report::{self, Row, Verdict};
use super::progress::Progress;
use super::render::{self, Device};
use super::stdout;
use super::suggest;
use clap::{Args, CommandFactory, Parser};
use gbshade::image_diff::{self, DEFAULT_THRESHOLD};
use gbshade::{output, Error};
use std::path::{Path, PathBuf};

/// FLIP's mean a render may differ from its reference by unless its entry says
/// otherwise. Reruns on lavapipe give exactly 0 (docs/ci.md, measured); this leaves room
/// for another CPU's or Mesa's rounding while a change of a render's parameters trips it
/// (measured on the default scene at 160x120: kernel 3 for 5 gives a mean of 0.0146, 7
/// for 5 gives 0.0103).
pub const DEFAULT_MAX_MEAN: f64 = 0.005;
/// FLIP's 99th percentile a render may reach unless its entry says otherwise.
pub const DEFAULT_MAX_P99: f64 = 0.1;

/// The keys of a `[[render]]` table.
const KEYS: [&str; 5] = ["name", "args", "reference", "max_mean", "max_p99"];

#[derive(Args)]
pub struct CheckArgs {
    /// The manifest: [[render]] tables, each with name, args (render's arguments, paths
    /// relative to the manifest), reference (a PNG relative to the manifest) and optional
    /// max_mean and max_p99 (FLIP tolerances).
    #[arg(value_name = "MANIFEST.toml")]
    pub manifest: PathBuf,
    /// Write the report here: report.md, index.html, and the new images, the references
    /// and the heat maps beside them.
    #[arg(long, value_name = "DIR", default_value = "check-report")]
    pub report: PathBuf,
    /// Write each render as its reference (creating or replacing it) instead of comparing.
    #[arg(long)]
    pub bless: bool,
    /// Use the first Vulkan device whose name contains this.
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
}

/// One `[[render]]` of a manifest.
#[derive(Debug)]
pub struct Entry {
    /// Its name (a file name: letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// render's arguments as given.
    pub args: Vec<String>,
    /// The reference, relative to the manifest's folder already.
    pub reference: PathBuf,
    /// FLIP's mean it may reach.
    pub max_mean: f64,
    /// FLIP's 99th percentile it may reach.
    pub max_p99: f64,
}

/// Reads a manifest: a usage error (exit code 2) naming the render and key for anything
/// that is not the manifest's form; an I/O error when it cannot be read.
pub fn read_manifest(path: &Path) -> Result<Vec<Entry>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let malformed = |m: String| Error::usage(format!("manifest {}: {m}", path.display()));
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| malformed(e.to_string().trim_end().to_string()))?;
    let renders = table.remove("render");
    if let Some(key) = table.keys().next() {
        let hint = suggest::did_you_mean(key, ["render"], |k| format!("{k:?}"));
        return Err(malformed(format!("unknown top-level key {key:?}{hint}; a manifest is [[render]] tables")));
    }
    let renders = match renders {
        Some(toml::Value::Array(r)) if !r.is_empty() => r,
        Some(toml::Value::Array(_)) | None => return Err(malformed("no renders: expected [[render]] tables".into())),
        Some(_) => return Err(malformed("\"render\" must be a list of tables ([[render]])".into())),
    };
    let folder = output::parent_dir(path);
    let mut entries: Vec<Entry> = Vec::new();
    for (index, render) in renders.into_iter().enumerate() {
        let toml::Value::Table(mut keys) = render else {
            return Err(malformed(format!("render {index} is not a table")));
        };
        let what = |keys: &toml::Table| match keys.get("name").and_then(|n| n.as_str()) {
            Some(name) => format!("render {index} ({name:?})"),
            None => format!("render {index}"),
        };
        let at = what(&keys);
        if let Some(key) = keys.keys().find(|k| !KEYS.contains(&k.as_str())) {
            let hint = suggest::did_you_mean(key, KEYS, |k| format!("{k:?}"));
            let hint = if hint.is_empty() { format!("; the keys are {}", KEYS.join(", ")) } else { hint };
            return Err(malformed(format!("{at}: unknown key {key:?}{hint}")));
        }
        let string = |keys: &mut toml::Table, key: &str| -> Result<String, Error> {
            match keys.remove(key) {
                Some(toml::Value::String(s)) => Ok(s),
                Some(v) => Err(malformed(format!("{at}: {key} = {v} is not a string"))),
                None => Err(malformed(format!("{at}: no {key}"))),
            }
        };
        let name = string(&mut keys, "name")?;
        if name.is_empty()
            || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            || name.starts_with('.')
        {
            return Err(malformed(format!(
                "{at}: name {name:?}: a name is a file name of letters, digits, '-', '_' and '.'"
            )));
        }
        if entries.iter().any(|e| e.name == name) {
            return Err(malformed(format!("{at}: a second render named {name:?}; give each its own name")));
        }
        let reference = string(&mut keys, "reference")?;
        let args = match keys.remove("args") {
            Some(toml::Value::Array(items)) => items
                .into_iter()
                .map(|v| match v {
                    toml::Value::String(s) => Ok(s),
                    v => Err(malformed(format!("{at}: args: {v} is not a string (quote it: \"{v}\")"))),
                })
                .collect::<Result<Vec<_>, _>>()?,
            Some(v) => return Err(malformed(format!("{at}: args = {v} is not a list of strings"))),
            None => return Err(malformed(format!("{at}: no args (render's arguments, as a list of strings)"))),
        };
        let tolerance = |keys: &mut toml::Table, key: &str, default: f64| -> Result<f64, Error> {
            let value = match keys.remove(key) {
                None => return Ok(default),
                Some(toml::Value::Float(v)) => v,
                Some(toml::Value::Integer(v)) => v as f64,
                Some(v) => return Err(malformed(format!("{at}: {key} = {v} is not a number"))),
            };
            if !(0.0..=1.0).contains(&value) {
                return Err(malformed(format!("{at}: {key} = {value} is outside FLIP's range; allowed: 0 to 1")));
            }
            Ok(value)
        };
        let max_mean = tolerance(&mut keys, "max_mean", DEFAULT_MAX_MEAN)?;
        let max_p99 = tolerance(&mut keys, "max_p99", DEFAULT_MAX_P99)?;
        let reference = folder.join(reference);
        if reference.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("png") {
            return Err(malformed(format!("{at}: reference {}: a reference is a .png file", reference.display())));
        }
        entries.push(Entry { name, args, reference, max_mean, max_p99 });
    }
    Ok(entries)
}

/// An entry's arguments parsed by render's definitions (as a batch job's are), its models
/// taken from the manifest's folder and its output the report's `new/NAME.png`: a usage
/// error for an argument render refuses, for an `--out` or `--dump` of its own, and for
/// arguments that render more than one image.
fn render_args(entry: &Entry, folder: &Path, out: &Path) -> Result<render::RenderArgs, Error> {
    let refused = |m: String| Error::usage(format!("render {:?}: {m}", entry.name));
    let mut flags = JobFlags::try_parse_from(&entry.args)
        .map_err(|e| refused(suggest::clap_message(&e, &JobFlags::command())))?
        .render;
    if flags.out.is_some() || flags.dump.is_some() {
        return Err(refused("args: --out and --dump are check's to choose (the report's folder)".into()));
    }
    for model in flags.models.iter_mut().chain(flags.scene.model.iter_mut()) {
        *model = batch::relative_to(folder, model);
    }
    flags.out = Some(out.to_string_lossy().into_owned());
    let plan = render::plan(&flags).map_err(|e| if e.is_usage() { refused(e.to_string()) } else { e })?;
    let outputs = plan.outputs(&flags);
    if outputs.len() != 1 || plan.models.len() * plan.views as usize != 1 || flags.png_depth != 8 {
        return Err(refused(
            "args: check compares one 8-bit PNG a render (one model, no --turntable, --timings-out or 16-bit PNG)"
                .into(),
        ));
    }
    Ok(flags)
}

/// `gbshade check`.
pub fn run(args: CheckArgs, quiet: bool) -> Result<(), Error> {
    let entries = read_manifest(&args.manifest)?;
    let folder = output::parent_dir(&args.manifest);
    let new_dir = args.report.join("new");
    let parsed: Vec<render::RenderArgs> = entries
        .iter()
        .map(|e| render_args(e, &folder, &new_dir.join(format!("{}.png", e.name))))
        .collect::<Result<_, _>>()?;
    output::prepare_dir(&new_dir)?;
    let progress = Progress::new(entries.len() as u64, quiet);
    let mut device = Device::new(args.device.clone());
    let mut rows = Vec::new();
    for (entry, flags) in entries.iter().zip(&parsed) {
        progress.doing(&entry.name);
        let new = new_dir.join(format!("{}.png", entry.name));
        let verdict = match render::run(flags, &mut device, &progress, false) {
            Err(e) => Verdict::Failed(e.to_string()),
            Ok(_) if args.bless => {
                output::prepare_dir(&output::parent_dir(&entry.reference))?;
                std::fs::copy(&new, &entry.reference).map_err(|e| Error::io(&entry.reference, e))?;
                progress.note(&format!("blessed {}", entry.reference.display()));
                Verdict::Blessed
            }
            Ok(_) if !entry.reference.exists() => Verdict::Missing,
            Ok(_) => {
                let reference = image_diff::read_png(&entry.reference)?;
                let rendered = image_diff::read_png(&new)?;
                match image_diff::compare(&reference, &rendered, DEFAULT_THRESHOLD) {
                    Err(e) => Verdict::Failed(format!("{}: {e}", entry.reference.display())),
                    Ok(c) => {
                        let over = c.exceeded(Some(entry.max_mean), Some(entry.max_p99));
                        Verdict::Compared { comparison: c, exceeded: over }
                    }
                }
            }
        };
        if let Verdict::Failed(e) = &verdict {
            progress.suspend(|| gbshade::error::eprint_line(&format!("gbshade: error: render {:?}: {e}", entry.name)));
        }
        progress.step();
        rows.push(Row {
            name: entry.name.clone(),
            args: entry.args.clone(),
            reference: entry.reference.clone(),
            new,
            verdict,
            max_mean: entry.max_mean,
            max_p99: entry.max_p99,
        });
    }
    progress.finish();
    let validation = device.finish();
    if args.bless {
        let blessed = rows.iter().filter(|r| matches!(r.verdict, Verdict::Blessed)).count();
        if !quiet {
            stdout::println(&format!("blessed {blessed} of {} references", rows.len()));
        }
        if blessed < rows.len() {
            return Err(Error::Output(format!("{} of {} renders failed", rows.len() - blessed, rows.len())));
        }
        return validation;
    }
    let written = check_report::write(&args.report, &args.manifest, &mut rows)?;
    if !quiet {
        stdout::print(&check_report::summary(&rows));
        gbshade::error::eprint_line(&format!(
            "wrote {}",
            written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" and ")
        ));
    }
    validation?;
    let failed = rows.iter().filter(|r| matches!(r.verdict, Verdict::Failed(_))).count();
    if failed > 0 {
        return Err(Error::Output(format!("{failed} of {} renders failed", rows.len())));
    }
    let missing: Vec<&str> =
        rows.iter().filter(|r| matches!(r.verdict, Verdict::Missing)).map(|r| r.name.as_str()).collect();
    let regressed: Vec<&str> = rows.iter().filter(|r| r.regressed()).map(|r| r.name.as_str()).collect();
    let report = args.report.join("index.html");
    match (regressed.is_empty(), missing.is_empty()) {
        (true, true) => Ok(()),
        (false, _) => Err(Error::Differs(format!(
            "{} of {} renders differ from their references beyond their tolerances: {}{} (report: {})",
            regressed.len(),
            rows.len(),
            regressed.join(", "),
            if missing.is_empty() { String::new() } else { format!("; no reference for {}", missing.join(", ")) },
            report.display()
        ))),
        (true, false) => Err(Error::Differs(format!(
            "no reference for {} of {} renders: {} (gbshade check --bless {} writes them)",
            missing.len(),
            rows.len(),
            missing.join(", "),
            args.manifest.display()
        ))),
    }
}
