//! `gbshade compare`: one scene rendered with several techniques or parameter sets into
//! one labelled montage, with each variant's GPU timings from the same run.

use super::args::{stats_on, warn, ParamArgs, SceneArgs};
use super::stdout;
use super::suggest;
use clap::{Args, CommandFactory, Parser};
use gbshade::montage::{self, Tile};
use gbshade::{lod_check, output, Error, GpuOptions, RenderParams, Renderer, RunOptions};
use std::path::PathBuf;

#[derive(Args)]
pub struct CompareArgs {
    /// Technique and style flags here are the base every variant starts from.
    #[command(flatten)]
    pub technique: ParamArgs,
    #[command(flatten)]
    pub scene: SceneArgs,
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
    #[arg(long, value_name = "FILE.png", default_value = "compare.png")]
    pub out: PathBuf,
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

    let model = args.scene.single_model()?;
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
        eprintln!("{model}: {note}");
    }
    let (tile_w, tile_h) = variants.iter().fold((1, 1), |(w, h), (_, p)| {
        let n = p.supersample.max(1);
        ((p.width * n).max(w), (p.height * n).max(h))
    });
    renderer.check_memory(&mesh, tile_w, tile_h, &limits)?;
    let gpu_mesh = renderer.upload(&mesh)?;
    let stats = stats_on(&renderer, args.stats);
    let run = RunOptions { warmup: args.scene.warmup, frames: args.scene.frames, read_buffers: false, stats };
    // Every tile warmed before any is timed: a variant's first render builds its pipelines
    // and (lavapipe) compiles their shaders at first dispatch, which --warmup frames inside
    // the timed render do not hide: the first tile's G-buffer read about 3x slower, whichever
    // variant came first.
    let made = |renderer: &Renderer| renderer.pipeline_counts().iter().map(|(_, n)| n).sum::<usize>();
    let untimed = RunOptions { warmup: 0, frames: 1, read_buffers: false, stats: false };
    for (_, params) in &variants {
        renderer.render(&gpu_mesh, params, &untimed)?;
    }
    let mut text = format!("{} on {}: {} triangles\n", model, renderer.device_name(), mesh.triangle_count());
    let mut tiles = Vec::new();
    let mut report = Vec::new();
    for (n, (label, params)) in variants.iter().enumerate() {
        if !quiet {
            eprintln!("[{}/{}] {label}", n + 1, variants.len());
        }
        let before = made(&renderer);
        let started = std::time::Instant::now();
        let out = renderer.render(&gpu_mesh, params, &run)?;
        let seconds = started.elapsed().as_secs_f64();
        let passes_size = if (out.buffer_width, out.buffer_height) == (out.width, out.height) {
            String::new()
        } else {
            format!(" (passes at {}x{})", out.buffer_width, out.buffer_height)
        };
        text += &format!("\n{label}: {}x{}{passes_size}\n{}", out.width, out.height, out.timings.table());
        text += &counters_text(&out.timings);
        report.push(serde_json::json!({
            "label": label,
            "params": params,
            "passes_size": [out.buffer_width, out.buffer_height],
            "passes_run": out.plan,
            "timings_ms": out.timings,
            "wall_seconds": seconds,
            "pipelines_made_while_timed": made(&renderer) - before,
        }));
        add_counters(report.last_mut(), &out.timings);
        tiles.push(Tile { label: label.clone(), width: out.width, height: out.height, rgba: out.color });
    }
    // The files first, then what is printed: a closed or full stdout cannot cost them.
    let columns = args.columns.map(|c| c as usize).unwrap_or(tiles.len().min(4));
    let (w, h, page) = montage::compose(&tiles, columns);
    output::write_png(&args.out, w, h, &page)?;
    let json_path = args.out.with_extension("json");
    let json = serde_json::json!({
        "model": model,
        "triangles": mesh.triangle_count(),
        "device": renderer.device_name(),
        "frames": { "warmup": run.warmup, "measured": run.frames },
        "untimed_first": "every variant was rendered once, untimed, before any was timed",
        "variants": report,
        "gbshade_version": env!("CARGO_PKG_VERSION"),
    });
    output::write_json(&json_path, &json)?;
    if !quiet {
        stdout::print(&text);
        eprintln!("wrote {} and {}", args.out.display(), json_path.display());
    }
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
