//! `gbshade compare`: one scene rendered with several techniques or parameter sets into
//! one labelled montage, with each variant's GPU timings from the same run.

use super::args::{stats_on, warn, MeasureArgs, ParamArgs, SceneArgs};
use super::stdout;
use super::suggest;
use clap::{Args, CommandFactory, Parser};
use gbshade::bench::conditions::Conditions;
use gbshade::bench::interleave;
use gbshade::montage::{self, Tile};
use gbshade::{lod_check, output, Error, GpuOptions, RenderParams, Renderer};
use std::path::PathBuf;

#[derive(Args)]
pub struct CompareArgs {
    /// The model, as --model (one: every tile shows it).
    #[arg(value_name = "MODEL")]
    pub model_arg: Option<String>,
    /// Technique and style flags here are the base every variant starts from.
    #[command(flatten)]
    pub technique: ParamArgs,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub measure: MeasureArgs,
    /// One tile: "LABEL: FLAGS", FLAGS being technique, style, camera, material and
    /// --light options (for example "enhanced: --technique gbs --style toon"; a variant's
    /// --light replaces the base's lights); repeat for more tiles. Without
    /// any, the tiles are the four techniques: none, normal, rs, gbs.
    #[arg(long, value_name = "LABEL: FLAGS")]
    pub variant: Vec<String>,
    /// Tiles per row. [default: all in one row, up to 4]
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub columns: Option<u32>,
    /// Output PNG; the variants' parameters and timings go to the same name with .json.
    #[arg(long, short = 'o', value_name = "FILE.png", default_value = "compare.png")]
    pub out: PathBuf,
    /// Write a timeline of every variant's frames here (Chrome trace-event format, as
    /// `render --trace`).
    #[arg(long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
    /// Count each variant's passes with pipeline statistics queries (as render --stats):
    /// printed as a table per variant and written to the JSON as each variant's `counters`.
    #[arg(long)]
    pub stats: bool,
}

/// A variant's flags parse with the same definitions as the command line's.
#[derive(Parser)]
#[command(name = "variant", no_binary_name = true)]
struct VariantFlags {
    #[command(flatten)]
    technique: ParamArgs,
    /// The variant's lights, replacing the base's (as --light on the command line).
    #[arg(long, value_parser = gbshade::params::parse_light, allow_hyphen_values = true)]
    light: Vec<gbshade::scene::DirectionalLight>,
}

/// Warns of the base flags that no variant reads. A base flag that some variant reads
/// changes the montage, so it is not worth a warning for the variants that ignore it.
fn warn_base_flags(base: &ParamArgs, variants: &[(String, gbshade::RenderParams)]) {
    let per_variant: Vec<_> = variants.iter().map(|(label, params)| (label, base.ignored(params))).collect();
    let Some((_, first)) = per_variant.first() else { return };
    for (flag, why) in first {
        let reasons: Vec<(&String, &String)> = per_variant
            .iter()
            .filter_map(|(label, ignored)| ignored.iter().find(|(f, _)| f == flag).map(|(_, w)| (*label, w)))
            .collect();
        if reasons.len() < variants.len() {
            continue;
        }
        if reasons.iter().all(|(_, w)| *w == why) {
            warn(&format!("{flag} has no effect in any variant: {why}"));
        } else {
            let each: Vec<String> = reasons.iter().map(|(label, w)| format!("{label:?}: {w}")).collect();
            warn(&format!("{flag} has no effect in any variant: {}", each.join("; ")));
        }
    }
}

/// The size of each tile when --size is absent.
const DEFAULT_TILE: (u32, u32) = (400, 300);

/// Renders the montage; with `quiet`, no progress and no "wrote" line (errors still print).
pub fn run(args: CompareArgs, quiet: bool) -> Result<(), Error> {
    let limits = args.scene.limits()?;
    let mut base = args.scene.params(DEFAULT_TILE);
    args.technique.apply(&mut base);
    let specs: Vec<String> = if args.variant.is_empty() {
        [
            "original: --technique none",
            "normal enhancement: --technique normal",
            "Radiance Scaling: --technique rs",
            "GBS: --technique gbs",
        ]
        .map(String::from)
        .to_vec()
    } else {
        args.variant.clone()
    };
    let mut variants = Vec::new();
    for spec in &specs {
        let (label, flags) = spec
            .split_once(':')
            .ok_or_else(|| Error::usage(format!("--variant {spec:?}: expected \"LABEL: FLAGS\"")))?;
        let parsed = VariantFlags::try_parse_from(flags.split_whitespace()).map_err(|e| {
            let message = suggest::clap_message(&e, &VariantFlags::command());
            Error::usage(format!("--variant {label:?}: {message}"))
        })?;
        let mut params = base.clone();
        parsed.technique.apply(&mut params);
        if !parsed.light.is_empty() {
            params.lights = parsed.light.clone();
        }
        params.validate().map_err(|e| Error::usage(format!("--variant {label:?}: {e}")))?;
        let label = label.trim().to_string();
        for (flag, why) in parsed.technique.ignored(&params) {
            warn(&format!("--variant {label:?}: {flag} has no effect: {why}"));
        }
        variants.push((label, params));
    }
    warn_base_flags(&args.technique, &variants);
    output::prepare_png(&args.out)?;
    super::args::start_trace(args.trace.as_deref(), "gbshade compare")?;

    let mut scene_models = args.scene.model.clone();
    scene_models.extend(args.model_arg.clone());
    let model = match scene_models.as_slice() {
        [_, _, ..] => return Err(Error::usage(format!("{} models given; compare renders one", scene_models.len()))),
        [one] => one.clone(),
        [] => args.scene.single_model()?,
    };
    // One mesh for every tile: simplified for the finest pixel of them, so every variant
    // draws the same triangles.
    let lod = variants.first().map(|(_, p)| p.lod).unwrap_or(base.lod);
    if let Some((label, _)) = variants.iter().find(|(_, p)| p.lod != lod) {
        return Err(Error::usage(format!(
            "--variant {label:?}: --lod differs from the first variant's; the variants share one mesh, give --lod once"
        )));
    }
    let views: Vec<RenderParams> = variants.iter().map(|(_, p)| p.clone()).collect();
    let crease = variants.first().map(|(_, p)| p.crease_angle).unwrap_or(base.crease_angle);
    if let Some((label, _)) = variants.iter().find(|(_, p)| p.crease_angle != crease) {
        return Err(Error::usage(format!(
            "--variant {label:?}: --crease-angle differs from the first variant's; the variants share one mesh, give \
             --crease-angle once"
        )));
    }
    let mut renderer = Renderer::new(&GpuOptions::from_env(args.scene.device.clone()))?;
    let (mesh, load) = lod_check::load_for_views(&mut renderer, &model, &limits, crease, lod, &views)?;
    for note in load.notes().iter().filter(|_| !quiet) {
        gbshade::error::eprint_line(&format!("{model}: {note}"));
    }
    for (_, p) in &variants {
        renderer.check_memory(&mesh, p, false, &limits)?;
    }
    let gpu_mesh = renderer.upload(&mesh)?;
    // Every variant recorded into its own targets, then measured in interleaved rounds
    // (bench::interleave): each round renders every variant once, in an order drawn
    // afresh, so a change in the machine's speed falls on all of them, and each ratio to
    // the first variant comes from the pairs of frames of one round; in epochs, each with
    // the variants prepared anew, whose spread widens the intervals. Each epoch's first
    // round is untimed: a variant's first frame compiles its shaders (lavapipe, at first
    // dispatch) and touches its targets. Prepared once first, so that every pipeline is
    // made before anything is timed.
    let stats = stats_on(&renderer, args.stats);
    let made = |renderer: &Renderer| renderer.pipeline_counts().iter().map(|(_, n)| n).sum::<usize>();
    drop(renderer.prepare_variants(&gpu_mesh, &views, stats)?);
    let before = made(&renderer);
    let settings = args.measure.settings(args.scene.warmup, args.scene.frames);
    if !quiet {
        let until = match args.measure.precision {
            Some(p) => format!(
                "at least {} and until every interval is within ±{p} % (at most {} s)",
                settings.frames, settings.max_seconds
            ),
            None => settings.frames.to_string(),
        };
        gbshade::error::eprint_line(&format!(
            "measuring {} variants in interleaved rounds: 1 untimed and {} warm-up round(s), then {until} measured",
            variants.len(),
            settings.warmup
        ));
    }
    let conditions = Conditions::begin(renderer.gpu());
    let cells: Vec<_> = views.iter().map(|p| (&gpu_mesh, p)).collect();
    let (run, prepared) = interleave::measure(&mut renderer, &cells, stats, &settings, |_, _| {})?;
    let conditions = conditions.end(run.seconds, run.drift());
    let summaries = interleave::summarize(&run);
    let pipelines_made = made(&renderer) - before;
    let mut text = format!("{} on {}: {} triangles\n", model, renderer.device_name(), mesh.triangle_count());
    let mut tiles = Vec::new();
    let mut report = Vec::new();
    let first_label = variants.first().map(|(l, _)| l.clone()).unwrap_or_default();
    for (i, ((label, params), summary)) in variants.iter().zip(&summaries).enumerate() {
        let out = prepared.output(i, run.frames[i].clone(), run.wall_ms[i].clone())?;
        let passes_size = if (out.buffer_width, out.buffer_height) == (out.width, out.height) {
            String::new()
        } else {
            format!(" (passes at {}x{})", out.buffer_width, out.buffer_height)
        };
        text += &format!("\n{label}: {}x{}{passes_size}\n{}", out.width, out.height, out.timings.table());
        text += &counters_text(&out.timings);
        if let Some(ratio) = &summary.ratio_to_first {
            text += &format!(
                "frame against {first_label:?}: {} (95 % interval over {} paired rounds)\n",
                ratio.format(3),
                ratio.ratio.n
            );
        }
        report.push(serde_json::json!({
            "label": label,
            "params": params,
            "passes_size": [out.buffer_width, out.buffer_height],
            "passes_run": out.plan,
            "timings_ms": out.timings,
            "ratio_to_first": summary.ratio_to_first,
            "wall_seconds": out.wall_ms.iter().sum::<f64>() / 1e3,
            // Round by round, so that a reader can pair them again: frame r of every variant
            // was measured in round r (measurement.order gives each round's order).
            "frame_ms_per_round": run.frame_ms(i),
            "pipelines_made_while_timed": pipelines_made,
        }));
        add_counters(report.last_mut(), &out.timings);
        tiles.push(Tile { label: label.clone(), width: out.width, height: out.height, rgba: out.color });
    }
    if let interleave::Stop::Limit { short } = &run.stop {
        let list: Vec<String> = short.iter().map(|(what, w)| format!("{what} ±{:.1} %", 100.0 * w)).collect();
        text += &format!(
            "\nprecision ±{} % not reached after {} rounds in {:.0} s: {}\n",
            args.measure.precision.unwrap_or_default(),
            run.rounds(),
            run.seconds,
            list.join(", ")
        );
    }
    text += &format!("\n{}\n", conditions.summary());
    // The files first, then what is printed: a closed or full stdout cannot cost them.
    let columns = args.columns.map(|c| c as usize).unwrap_or(tiles.len().min(4));
    let (w, h, page) = montage::compose(&tiles, columns);
    output::write_png(&args.out, w, h, &page)?;
    let json_path = args.out.with_extension("json");
    let json = serde_json::json!({
        "model": model,
        "triangles": mesh.triangle_count(),
        "lod": load.lod,
        "device": renderer.device_name(),
        "frames": { "warmup": settings.warmup, "measured": run.rounds() },
        "untimed_first": "every variant was rendered once, untimed, before any was timed",
        "measurement": {
            "method": "interleaved rounds: each round renders every variant once, in an order drawn afresh; ratios from the pairs of one round; 95 % intervals of medians from order statistics",
            "rounds": run.rounds(),
            "seconds": run.seconds,
            "precision": args.measure.precision.map(|p| p / 100.0),
            "stop": run.stop,
            "order": run.order,
            "seed": settings.seed,
            "first_variant_block_medians_ms": run.block_medians,
        },
        "conditions": conditions,
        "variants": report,
        "gbshade_version": env!("CARGO_PKG_VERSION"),
    });
    output::write_json(&json_path, &json)?;
    if !quiet {
        stdout::print(&text);
        gbshade::error::eprint_line(&format!("wrote {} and {}", args.out.display(), json_path.display()));
    }
    super::args::finish_trace(args.trace.as_deref(), quiet)?;
    renderer.check_validation()
}

/// A variant's pipeline statistics table (--stats), or nothing when it did not count.
fn counters_text(timings: &gbshade::TimingReport) -> String {
    timings.counters_table().unwrap_or_default()
}

/// Puts a variant's per-pass counters (--stats) into its JSON record as `counters` (and
/// `counters_differ` when some pass's counts were not the same every frame).
fn add_counters(record: Option<&mut serde_json::Value>, timings: &gbshade::TimingReport) {
    let Some(serde_json::Value::Object(record)) = record else { return };
    if timings.counters.is_empty() {
        return;
    }
    record.insert("counters".into(), gbshade::gpu::timing::counters_json(&timings.counters));
    if !timings.counters_differ.is_empty() {
        record.insert("counters_differ".into(), timings.counters_differ.clone().into());
    }
}
