//! `gbshade batch JOBS`: a list of renders from a TOML or JSON file, rendered in one
//! process on one device, with a summary at the end.
//!
//! A job's keys are `render`'s flags without the dashes (`model`, `out`, `size`, `kernel`,
//! `technique`, ...), and each job is parsed by the same clap definitions as the command
//! line, so its keys, ranges and messages are the command line's (params/table.rs).
//! A job file that cannot be read as jobs (bad syntax, an unknown key, a value that is a
//! table), a job whose values are refused (`kernel = 4`), and two jobs that would write
//! the same file are refused whole, before anything renders: exit code 2 (`check`). A
//! job without `out` writes `job{N}-{name}.png` in the job file's folder (N its number in
//! the file, {name} its model's). A job whose render fails (a missing model file, the
//! device) is reported and the others still run: exit code 1.

use super::progress::Progress;
use super::render::{self, Device, RenderArgs};
use super::stdout;
use super::suggest;
use clap::{ArgAction, Args, CommandFactory, Parser};
use gbshade::Error;
use serde_json::{Map, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Args)]
pub struct BatchArgs {
    /// The job file: TOML ([[job]] tables, and an optional [defaults] table every job
    /// starts from) or JSON ({"defaults": {...}, "job": [...]}, or a list of jobs).
    #[arg(value_name = "JOBS.toml|JOBS.json")]
    pub file: PathBuf,
    /// Render only jobs I, I+N, I+2N, ... (jobs count from 0, I from 0 to N-1), so that N
    /// machines can split one job file with no coordination.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Use the first Vulkan device whose name contains this, for every job.
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
    /// Write a timeline of every job's frames here (Chrome trace-event format, as `render
    /// --trace`).
    #[arg(long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
}

/// A job's flags parse with the render command's definitions.
#[derive(Parser)]
#[command(name = "job", no_binary_name = true)]
pub(super) struct JobFlags {
    #[command(flatten)]
    pub(super) render: RenderArgs,
}

/// Parses "I/N": shard I of N, 0 <= I < N.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let parsed = text.split_once('/').and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
    match parsed {
        Some((i, n)) if n >= 1 && i < n => Ok((i, n)),
        Some((i, n)) => Err(format!("shard {i}/{n}: allowed: I/N with N at least 1 and I from 0 to N-1")),
        None => Err(format!("{text:?} is not I/N (for example 0/4: jobs 0, 4, 8, ...)")),
    }
}

/// One job as command-line arguments, with its number in the file (from 0).
#[derive(Debug)]
pub struct Job {
    /// Its position in the file, from 0.
    pub index: usize,
    /// The render flags its keys stand for.
    pub args: Vec<String>,
}

/// Reads the job file: a usage error (exit code 2) when it is not a list of jobs whose keys
/// are render flags; an I/O error when it cannot be read.
pub fn read_jobs(path: &Path) -> Result<Vec<Job>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let malformed = |m: String| Error::usage(format!("job file {}: {m}", path.display()));
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let document: Value = if is_json {
        serde_json::from_str(&text).map_err(|e| malformed(e.to_string()))?
    } else {
        let table: toml::Table = toml::from_str(&text).map_err(|e| malformed(e.to_string().trim_end().to_string()))?;
        serde_json::to_value(table).map_err(|e| malformed(e.to_string()))?
    };
    let (defaults, jobs) = match document {
        Value::Array(jobs) => (Map::new(), jobs),
        Value::Object(mut top) => {
            let (jobs, defaults) = (top.remove("job"), top.remove("defaults"));
            if let Some(key) = top.keys().next() {
                return Err(malformed(format!("unknown top-level key {key:?}; expected \"job\" and \"defaults\"")));
            }
            let jobs = match jobs {
                Some(Value::Array(jobs)) => jobs,
                Some(_) => return Err(malformed("\"job\" must be a list of tables ([[job]] in TOML)".into())),
                None => return Err(malformed("no jobs: expected [[job]] tables (a \"job\" list in JSON)".into())),
            };
            let defaults = match defaults {
                Some(Value::Object(d)) => d,
                None => Map::new(),
                Some(_) => return Err(malformed("\"defaults\" must be a table".into())),
            };
            (defaults, jobs)
        }
        _ => return Err(malformed("expected a table of jobs".into())),
    };
    let folder = gbshade::output::parent_dir(path);
    let flags = Flags::new();
    let defaults = flags.args(&defaults, &folder).map_err(|e| malformed(format!("defaults: {e}")))?;
    jobs.iter()
        .enumerate()
        .map(|(index, job)| {
            let Value::Object(keys) = job else { return Err(malformed(format!("job {index} is not a table"))) };
            let own = flags.args(keys, &folder).map_err(|e| malformed(format!("job {index}: {e}")))?;
            // A job's own keys override the defaults: clap keeps the last value given for a
            // single-valued flag; repeatable ones (model, light) are replaced, not added to.
            let replaced: Vec<&String> = own.iter().filter(|a| a.starts_with("--")).collect();
            let mut args = Vec::new();
            let mut kept = true;
            for a in &defaults {
                if a.starts_with("--") {
                    kept = !replaced.contains(&a) || !flags.repeatable(a);
                }
                if kept {
                    args.push(a.clone());
                }
            }
            args.extend(own);
            // Without an out, each job its own file (the render default, gbshade.png, is
            // one name for every job).
            if !args.iter().any(|a| a == "--out") {
                args.extend(["--out".to_string(), relative_to(&folder, &default_out(index))]);
            }
            Ok(Job { index, args })
        })
        .collect()
}

/// The render flags a job may use, and how each takes its value.
struct Flags {
    command: clap::Command,
}

impl Flags {
    fn new() -> Flags {
        Flags { command: JobFlags::command() }
    }

    fn arg(&self, key: &str) -> Option<&clap::Arg> {
        self.command.get_arguments().find(|a| a.get_long() == Some(key))
    }

    /// Every key a job may have and its help's first line, in the help's order.
    fn keys(&self) -> Vec<(&str, String)> {
        self.command
            .get_arguments()
            .filter(|a| !a.is_hide_set())
            .filter_map(|a| {
                let key = a.get_long().filter(|&k| !matches!(k, "help" | "device" | "trace"))?;
                let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
                Some((key, summary_of(&help)))
            })
            .collect()
    }

    fn repeatable(&self, flag: &str) -> bool {
        self.arg(flag.trim_start_matches('-')).is_some_and(|a| matches!(a.get_action(), ArgAction::Append))
    }

    /// The command-line arguments for one table of keys. Paths (model, out, dump) that are
    /// relative are taken from the job file's folder.
    fn args(&self, keys: &Map<String, Value>, folder: &Path) -> Result<Vec<String>, String> {
        let mut out = Vec::new();
        for (key, value) in keys {
            if key == "device" {
                return Err("\"device\" is chosen once for the batch: gbshade batch --device NAME".into());
            }
            if key == "trace" {
                return Err("\"trace\" is one file for the whole batch: gbshade batch --trace FILE.json".into());
            }
            let arg = self.arg(key).ok_or_else(|| {
                let keys = self.keys().into_iter().map(|(key, _)| key);
                match suggest::did_you_mean(key, keys, |k| format!("{k:?}")) {
                    hint if !hint.is_empty() => format!("unknown key {key:?}{hint}"),
                    _ => format!("unknown key {key:?}; the keys are render's flags without the dashes (gbshade batch --help lists them)"),
                }
            })?;
            let flag = format!("--{key}");
            let scalar = |v: &Value| -> Result<String, String> {
                let text = match v {
                    Value::String(s) => s.clone(),
                    Value::Number(n) => n.to_string(),
                    Value::Bool(b) => b.to_string(),
                    _ => return Err(format!("{key}: {v} is not a string, number or boolean")),
                };
                Ok(if matches!(key.as_str(), "model" | "out" | "dump") { relative_to(folder, &text) } else { text })
            };
            match (arg.get_action(), value) {
                (ArgAction::SetTrue, Value::Bool(true)) => out.push(flag),
                (ArgAction::SetTrue, Value::Bool(false)) => {}
                (ArgAction::SetTrue, v) => return Err(format!("{key}: {v} is not true or false")),
                (ArgAction::Append, Value::Array(items)) => {
                    for item in items {
                        out.extend([flag.clone(), scalar(item)?]);
                    }
                }
                // A list for a single value is its items joined by commas: colours, sizes.
                (_, Value::Array(items)) => {
                    let parts = items.iter().map(scalar).collect::<Result<Vec<_>, _>>()?;
                    out.extend([flag, parts.join(",")]);
                }
                (_, v) => out.extend([flag, scalar(v)?]),
            }
        }
        Ok(out)
    }
}

/// The `out` of job `index` when it has none: `job{index}-{name}.png`, {name} its model's.
pub fn default_out(index: usize) -> String {
    format!("job{index}-{{name}}.png")
}

/// `text` taken from `folder` when it is a relative path (builtin models are not paths).
pub(super) fn relative_to(folder: &Path, text: &str) -> String {
    if text.starts_with(gbshade::scene::BUILTIN_PREFIX)
        || text == render::STDOUT
        || Path::new(text).is_absolute()
        || folder == Path::new(".")
    {
        return text.to_string();
    }
    format!("{}/{text}", folder.display())
}

/// One job's outcome: its number, the files it wrote or its error, its wall time.
pub type Outcome = (usize, Result<Vec<PathBuf>, Error>, Duration);

/// Every job's flags parsed and its values checked, before anything renders: a usage
/// error naming each job refused, or two jobs that would write the same file (over every
/// job of the file, not only a shard's: shards often share one output folder). A job
/// whose plan fails otherwise (a model pattern matching no file here) keeps its error, to
/// be reported as that job's failure when it would run.
pub fn check(jobs: &[Job]) -> Result<Vec<Result<RenderArgs, Error>>, Error> {
    let mut refused: Vec<(usize, String)> = Vec::new();
    let mut parsed = Vec::new();
    let mut writers: HashMap<PathBuf, usize> = HashMap::new();
    for job in jobs {
        let flags = match JobFlags::try_parse_from(&job.args) {
            Ok(flags) => flags.render,
            Err(e) => {
                refused.push((job.index, suggest::clap_message(&e, &JobFlags::command())));
                parsed.push(Err(Error::usage("refused")));
                continue;
            }
        };
        if flags.out.as_deref() == Some(render::STDOUT) {
            refused.push((job.index, "out = \"-\" writes to standard output, where the batch's summary goes".into()));
        }
        match render::plan(&flags) {
            Err(e) if e.is_usage() => refused.push((job.index, e.to_string())),
            Err(e) => {
                parsed.push(Err(e));
                continue;
            }
            Ok(plan) => {
                for path in plan.outputs(&flags) {
                    if let Some(other) = writers.insert(path.clone(), job.index) {
                        refused.push((
                            job.index,
                            format!(
                                "jobs {other} and {} would both write {}; give each its own out",
                                job.index,
                                path.display()
                            ),
                        ));
                    }
                }
            }
        }
        parsed.push(Ok(flags));
    }
    let Some(((last, message), others)) = refused.split_last() else { return Ok(parsed) };
    for (index, message) in others {
        gbshade::error::eprint_line(&format!("gbshade: error: job {index}: {message}"));
    }
    Err(Error::usage(format!(
        "job {last}: {message} ({} of {} jobs refused; nothing rendered)",
        refused.iter().map(|(i, _)| i).collect::<std::collections::BTreeSet<_>>().len(),
        jobs.len()
    )))
}

/// `gbshade batch`.
pub fn command(args: BatchArgs, quiet: bool) -> Result<(), Error> {
    let jobs = read_jobs(&args.file)?;
    let mut checked = check(&jobs)?;
    let (shard, shards) = args.shard.unwrap_or((0, 1));
    let mine: Vec<&Job> = jobs.iter().filter(|j| j.index % shards == shard).collect();
    super::args::start_trace(args.trace.as_deref(), "gbshade batch")?;
    let progress = Progress::new(0, quiet);
    progress.set_total(mine.len() as u64);
    let mut device = Device::new(args.device.clone());
    let mut results: Vec<Outcome> = Vec::new();
    for job in &mine {
        progress.doing(&format!("job {}", job.index));
        let start = Instant::now();
        let flags = std::mem::replace(&mut checked[job.index], Err(Error::usage("rendered")));
        let result = flags.and_then(|flags| render::run(&flags, &mut device, &progress, false));
        if let Err(e) = &result {
            progress.suspend(|| gbshade::error::eprint_line(&format!("gbshade: error: job {}: {e}", job.index)));
        }
        progress.step();
        results.push((job.index, result, start.elapsed()));
    }
    progress.finish();
    let traced = super::args::finish_trace(args.trace.as_deref(), quiet);
    let failed = results.iter().filter(|(_, r, _)| r.is_err()).count();
    if !quiet {
        stdout::println(&summary(&results, shard, shards, jobs.len()));
    }
    let validation = device.finish();
    if failed > 0 {
        return Err(Error::Output(format!("{failed} of {} jobs failed", results.len())));
    }
    validation?;
    traced
}

/// The table printed at the end: per job, ok or the error, and its wall time.
pub fn summary(results: &[Outcome], shard: usize, shards: usize, total: usize) -> String {
    let mut text = String::from(" job  result  seconds  output or error\n");
    for (index, result, time) in results {
        let (status, detail) = match result {
            Ok(files) => {
                let first = files.first().map(|f| f.display().to_string()).unwrap_or_default();
                let more = if files.len() > 1 { format!(" (+{} more)", files.len() - 1) } else { String::new() };
                ("ok", format!("{first}{more}"))
            }
            Err(e) => ("failed", e.to_string().lines().next().unwrap_or_default().to_string()),
        };
        text.push_str(&format!("{index:>4}  {status:<6}  {:>7.3}  {detail}\n", time.as_secs_f64()));
    }
    let failed = results.iter().filter(|(_, r, _)| r.is_err()).count();
    let seconds: f64 = results.iter().map(|(_, _, t)| t.as_secs_f64()).sum();
    let which = if shards > 1 {
        format!(" (shard {shard}/{shards}: every {shards}th job from job {shard})")
    } else {
        String::new()
    };
    text.push_str(&format!(
        "{} ok, {failed} failed, of {} jobs in the file{which}; {seconds:.3} s",
        results.len() - failed,
        total
    ));
    text
}

/// A help text without its "[default: ...]", cut at a word near 90 characters.
fn summary_of(help: &str) -> String {
    let text = help.split(" [default:").next().unwrap_or_default().trim_end_matches('.');
    if text.chars().count() <= 90 {
        return text.to_string();
    }
    let cut: String = text.chars().take(90).collect();
    format!("{} ...", cut.rsplit_once(' ').map(|(head, _)| head).unwrap_or(&cut))
}

/// The job-file keys for `batch --help` and its man page, generated from the definitions
/// the job parser reads (render's flags), with the first line of each one's help.
pub fn keys_help() -> String {
    let flags = Flags::new();
    let keys = flags.keys();
    let width = keys.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    let mut text = String::from(
        "Job-file keys (render's flags without the dashes; relative model, out and dump paths are taken from the \
         job file's folder, and a job without out writes job{N}-{name}.png there, N its number from 0; a list gives a repeatable key several values, or joins a single value's parts with \
         commas):\n",
    );
    for (key, help) in keys {
        text += &format!("  {key:<width$}  {help}\n");
    }
    text + "\nExample:\n  [defaults]\n  size = \"400x300\"\n\n  [[job]]\n  model = \"bunny.glb\"\n  out = \"out/bunny.png\"\n  style = \"toon\"\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jobs_from(name: &str, text: &str) -> Result<Vec<Job>, Error> {
        let dir = std::env::temp_dir().join(format!("gbshade-batch-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        read_jobs(&path)
    }

    #[test]
    fn keys_become_flags_and_jobs_override_defaults() {
        let text = "[defaults]\nsize = \"32x24\"\nlight = [\"0,0,1\"]\n\n[[job]]\nmodel = \"builtin:torus\"\n\
            kernel = 7\ntechnique = \"rs\"\ntimings = true\nambient = [0.1, 0.2, 0.3]\n\n\
            [[job]]\nmodel = \"m.obj\"\nlight = [\"1,0,0\", \"0,1,0\"]\nsize = \"8x8\"\n";
        let jobs = jobs_from("jobs.toml", text).unwrap();
        let args = |k: usize| jobs[k].args.join(" ");
        // The defaults first, then the job's own keys (each table's in key order).
        assert!(args(0).starts_with("--light 0,0,1 --size 32x24 --ambient"), "{}", args(0));
        assert!(args(0).contains("--model builtin:torus"), "{}", args(0));
        assert!(args(0).contains("--kernel 7") && args(0).contains("--technique rs"), "{}", args(0));
        assert!(args(0).contains("--timings") && args(0).contains("--ambient 0.1,0.2,0.3"), "{}", args(0));
        // The job's lights replace the defaults'; its size comes after (clap keeps the last).
        assert!(!args(1).contains("0,0,1") && args(1).contains("--size 8x8 --out"), "{}", args(1));
        // Fails if jobs without out share a default name: each its own, by its number.
        assert!(args(0).ends_with("/job0-{name}.png") && args(1).ends_with("/job1-{name}.png"), "{}", args(1));
        assert!(args(1).contains("gbshade-batch-") && args(1).contains("/m.obj"), "paths from the file's folder");
    }

    #[test]
    fn malformed_files_are_usage_errors() {
        for (name, text, message) in [
            ("a.toml", "[[job]\n", "job file"),
            ("b.toml", "[[job]]\nkernal = 7\n", "job 0: unknown key \"kernal\""),
            ("c.toml", "[[job]]\nkernel = { a = 1 }\n", "is not a string, number or boolean"),
            ("d.toml", "jobs = 1\n", "unknown top-level key \"jobs\""),
            ("g.toml", "[defaults]\nsize = \"8x8\"\n", "no jobs"),
            ("e.json", "[{\"device\": \"x\"}]", "chosen once for the batch"),
            ("f.json", "{\"job\": [1]}", "job 0 is not a table"),
        ] {
            let e = jobs_from(name, text).unwrap_err();
            assert!(e.is_usage() && e.to_string().contains(message), "{name}: {e}");
        }
    }

    #[test]
    fn shards_split_and_bad_ones_say_why() {
        assert_eq!(parse_shard("1/4"), Ok((1, 4)));
        assert!(parse_shard("4/4").unwrap_err().contains("I from 0 to N-1"));
        assert!(parse_shard("x").is_err());
    }
}
