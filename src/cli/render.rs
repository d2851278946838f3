//! `gbshade render`: one or many models, one or many views of each (`--turntable`), to
//! PNG (8 or 16 bits), OpenEXR, animated PNG or GIF, on one device opened once. `gbshade
//! batch` renders its jobs through the same `run`.

use super::args::{stats_on, warn, ParamArgs, SceneArgs};
use super::progress::Progress;
use super::stdout;
use clap::Args;
use gbshade::bench::conditions::Conditions;
use gbshade::bench::interleave;
use gbshade::gpu::capture::FrameCapture;
use gbshade::output::{self, ImageKind};
use gbshade::params::table::heading;
use gbshade::params::{self, RenderParams};
use gbshade::{lod_check, scene, srgb, Error, GpuOptions, RenderOutput, Renderer, RunOptions};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RenderArgs {
    /// Model files, or glob patterns (expanded here too, so quoted ones work), rendered
    /// after the --model ones.
    #[arg(value_name = "MODEL")]
    pub models: Vec<String>,
    #[command(flatten)]
    pub technique: ParamArgs,
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output: FILE.png; FILE.exr (linear colour, or a study view's raw values); FILE.apng
    /// or FILE.gif (every --turntable view in one file); a folder ending in /, or one that
    /// exists (NAME.png per model); or a pattern with {name} (the model's file stem),
    /// {index} (the model's position, from 0) and {frame} (the view, from 000); or - for
    /// one PNG on standard output (everything else printed then goes to standard error).
    /// Missing folders are created. [default: gbshade.png, {name}.png for several models]
    #[arg(help_heading = heading::OUTPUT, long, short = 'o', value_name = "FILE|DIR/|PATTERN")]
    pub out: Option<String>,
    /// Bits per channel of a .png: 8 (the colour target as stored) or 16 (the linear
    /// colour, sRGB-encoded to 16 bits).
    #[arg(help_heading = heading::OUTPUT, long, value_name = "BITS", default_value_t = 8, value_parser = parse_png_depth)]
    pub png_depth: u8,
    /// Render N views around the model, yaw steps of 360/N degrees from --yaw, 1 to 3600:
    /// numbered files (NAME-000.png, ...) or one .apng or .gif.
    #[arg(help_heading = heading::OUTPUT, long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=3600))]
    pub turntable: Option<u32>,
    /// Milliseconds each view shows in a .apng or .gif, 10 to 10000. [default: 100]
    #[arg(help_heading = heading::OUTPUT, long, value_name = "MS", value_parser = clap::value_parser!(u16).range(10..=10000))]
    pub frame_ms: Option<u16>,
    /// Also write the frame's float buffers and frame.json in this folder, created if
    /// missing: normal.exr and enhanced_normal.exr always, blurred_normal.exr and
    /// sharpen_difference.exr when the normals are blurred, curvature.exr when the
    /// curvature pass runs (in a folder per image, named after it, when several images are
    /// rendered).
    #[arg(help_heading = heading::OUTPUT, long, value_name = "DIR")]
    pub dump: Option<PathBuf>,
    /// Print each pass's GPU milliseconds and the frame's (over 5 frames after 2 warm-up
    /// frames unless --frames/--warmup say).
    #[arg(help_heading = heading::TIMING, long)]
    pub timings: bool,
    /// Write every measured frame's pass, frame and CPU wall milliseconds here, with what
    /// was measured (model, size, technique, estimator, kernel, passes, style, device):
    /// .csv one row per frame, .json with the statistics too (as --timings, 5 frames after
    /// 2 warm-up frames by default; one image).
    #[arg(help_heading = heading::TIMING, long, value_name = "FILE.json|FILE.csv")]
    pub timings_out: Option<PathBuf>,
    /// Write a timeline of the run here in the Chrome trace-event format (open it in
    /// ui.perfetto.dev or chrome://tracing): every frame's GPU passes on the CPU's clock,
    /// and the CPU's load, record, submit, wait, read-back and output.
    #[arg(help_heading = heading::TIMING, long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
    /// Count each pass's work with pipeline statistics queries (input-assembly vertices and
    /// primitives, vertex shader invocations, primitives into and out of clipping, fragment
    /// and compute shader invocations) and print them, a line per pass; --timings-out
    /// writes them too. Exact counts, the same every frame; a device without the queries
    /// gets a warning and timings only.
    #[arg(help_heading = heading::TIMING, long)]
    pub stats: bool,
    /// Print the frame as recorded: each pass with the images it read and wrote and the
    /// barriers before it (stage / access / layout, from -> to).
    #[arg(help_heading = heading::OUTPUT, long)]
    pub print_frame: bool,
    /// Capture the frame in RenderDoc to FILE.rdc (one frame, one image), when gbshade runs
    /// under RenderDoc: `renderdoccmd capture gbshade render --capture frame.rdc`. Its
    /// passes are labelled regions named as --print-frame names them. Outside RenderDoc it
    /// is an error.
    #[arg(help_heading = heading::OUTPUT, long, value_name = "FILE.rdc")]
    pub capture: Option<PathBuf>,
    /// How --print-frame writes the frame: text (the listing), dot (a Graphviz graph of
    /// the passes, the targets each reads and writes and the barriers between them) or
    /// mermaid (the same graph as a Mermaid flowchart).
    #[arg(help_heading = heading::OUTPUT, long, value_name = "FORMAT", default_value = "text", requires = "print_frame")]
    pub format: super::args::FrameFormat,
}

fn parse_png_depth(text: &str) -> Result<u8, String> {
    match text.trim() {
        "8" => Ok(8),
        "16" => Ok(16),
        other => Err(format!("{other:?}; allowed: 8 or 16")),
    }
}

/// `--out -`: the PNG goes to standard output.
pub const STDOUT: &str = "-";

/// The Vulkan device, opened on first use and kept for every render after it, so that a
/// batch or a list of models pays for start-up once.
pub struct Device {
    options: GpuOptions,
    renderer: Option<Renderer>,
    failed: Option<String>,
}

impl Device {
    /// Nothing opened yet; `device` picks one by name.
    pub fn new(device: Option<String>) -> Device {
        Device { options: GpuOptions::from_env(device), renderer: None, failed: None }
    }

    /// The renderer, opened now if it was not. A failure is kept, so later jobs fail at
    /// once with the same message instead of retrying.
    pub fn get(&mut self) -> Result<&mut Renderer, Error> {
        if let Some(message) = &self.failed {
            return Err(Error::Device(message.clone()));
        }
        if self.renderer.is_none() {
            match Renderer::new(&self.options) {
                Ok(r) => self.renderer = Some(r),
                Err(e) => {
                    self.failed = Some(e.to_string());
                    return Err(e);
                }
            }
        }
        Ok(self.renderer.as_mut().expect("opened above"))
    }

    /// An error when the validation layer reported anything.
    pub fn finish(self) -> Result<(), Error> {
        self.renderer.map(|r| r.check_validation()).unwrap_or(Ok(()))
    }
}

/// `gbshade render`.
pub fn command(args: RenderArgs, quiet: bool) -> Result<(), Error> {
    super::args::start_trace(args.trace.as_deref(), "gbshade render")?;
    let mut device = Device::new(args.scene.device.clone());
    let progress = Progress::new(0, quiet);
    let result = run(&args, &mut device, &progress, true);
    progress.finish();
    // The trace of a failed run is written too: it shows how far it got.
    let traced = super::args::finish_trace(args.trace.as_deref(), quiet);
    result?;
    device.finish()?;
    traced
}

/// Where one model's views go.
#[derive(Debug, PartialEq)]
pub enum Target {
    /// One file per view.
    Files(Vec<PathBuf>),
    /// Every view in one animated file.
    Animation(PathBuf),
}

impl Target {
    fn paths(&self) -> Vec<&PathBuf> {
        match self {
            Target::Files(files) => files.iter().collect(),
            Target::Animation(file) => vec![file],
        }
    }
}

/// The name {name} stands for: a file's stem, a builtin's name.
pub fn model_name(model: &str) -> String {
    match model.strip_prefix(scene::BUILTIN_PREFIX) {
        Some(name) => name.to_string(),
        None => {
            Path::new(model).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "model".into())
        }
    }
}

/// The models of a render: --model, then the positional ones, globs expanded (in sorted
/// order); the default model when there are none.
pub fn models(args: &RenderArgs) -> Result<Vec<String>, Error> {
    let mut out = args.scene.model.clone();
    for spec in &args.models {
        if spec.starts_with(scene::BUILTIN_PREFIX) || !spec.contains(['*', '?', '[']) {
            out.push(spec.clone());
            continue;
        }
        let paths = glob::glob(spec).map_err(|e| Error::usage(format!("model pattern {spec:?}: {e}")))?;
        let mut matched: Vec<String> = paths.filter_map(|p| p.ok()).map(|p| p.to_string_lossy().into_owned()).collect();
        if matched.is_empty() {
            return Err(Error::model(spec, "no file matches this pattern"));
        }
        matched.sort();
        out.extend(matched);
    }
    if out.is_empty() {
        out.push(args.scene.single_model()?);
    }
    Ok(out)
}

/// Each model's output paths, from --out (see its help), for `views` views of each.
/// Refuses patterns that would write two images to one file.
pub fn targets(
    out: Option<&str>,
    models: &[String],
    views: u32,
    png_depth: u8,
) -> Result<(ImageKind, Vec<Target>), Error> {
    if out == Some(STDOUT) {
        if models.len() * views as usize != 1 {
            return Err(Error::usage(format!(
                "--out - writes one PNG to standard output; this run renders {} images",
                models.len() * views as usize
            )));
        }
        let kind = if png_depth == 16 { ImageKind::Png16 } else { ImageKind::Png8 };
        return Ok((kind, vec![Target::Files(vec![PathBuf::from(STDOUT)])]));
    }
    let pattern = match out {
        None if models.len() == 1 => "gbshade.png".to_string(),
        None => "{name}.png".to_string(),
        Some(o) if o.ends_with('/') || Path::new(o).is_dir() => format!("{}/{{name}}.png", o.trim_end_matches('/')),
        Some(o) => o.to_string(),
    };
    let mut rest = pattern.as_str();
    while let Some(start) = rest.find('{') {
        let end = rest[start..].find('}').map(|e| start + e + 1).unwrap_or(rest.len());
        let placeholder = &rest[start..end];
        if !matches!(placeholder, "{name}" | "{index}" | "{frame}") {
            return Err(Error::usage(format!(
                "--out {pattern:?}: unknown placeholder {placeholder:?}; the placeholders are {{name}}, {{index}} and {{frame}}"
            )));
        }
        rest = &rest[end..];
    }
    let kind = ImageKind::from_path(Path::new(&pattern.replace(['{', '}'], "")), png_depth)?;
    if models.len() > 1 && !pattern.contains("{name}") && !pattern.contains("{index}") {
        return Err(Error::usage(format!(
            "--out {pattern:?} names one file for {} models; give a folder ending in / or a pattern with {{name}}",
            models.len()
        )));
    }
    if kind.is_animation() && pattern.contains("{frame}") {
        return Err(Error::usage(format!(
            "--out {pattern:?}: an animation holds every view in one file; drop {{frame}}"
        )));
    }
    // Several views into single-image files: number them before the extension.
    let pattern = if views > 1 && !kind.is_animation() && !pattern.contains("{frame}") {
        let name_start = pattern.rfind('/').map(|i| i + 1).unwrap_or(0);
        match pattern[name_start..].rfind('.') {
            Some(dot) => format!("{}-{{frame}}{}", &pattern[..name_start + dot], &pattern[name_start + dot..]),
            None => format!("{pattern}-{{frame}}"),
        }
    } else {
        pattern
    };
    let digits = (views.saturating_sub(1).to_string().len()).max(3);
    let mut seen: HashMap<PathBuf, &str> = HashMap::new();
    let mut out = Vec::new();
    for (index, model) in models.iter().enumerate() {
        let named = pattern.replace("{name}", &model_name(model)).replace("{index}", &index.to_string());
        let target = if kind.is_animation() {
            Target::Animation(PathBuf::from(named))
        } else {
            Target::Files(
                (0..views).map(|v| PathBuf::from(named.replace("{frame}", &format!("{v:0digits$}")))).collect(),
            )
        };
        for path in target.paths() {
            if let Some(other) = seen.insert(path.clone(), model) {
                return Err(Error::usage(format!(
                    "models {other:?} and {model:?} would both write {}; add {{index}} to --out",
                    path.display()
                )));
            }
        }
        out.push(target);
    }
    Ok((kind, out))
}

/// The yaw of view `k` of `views`: steps of 360 / views from `start`, kept inside
/// --yaw's range (a turn more or less is the same view).
pub fn view_yaw(start: f32, k: u32, views: u32) -> f32 {
    let yaw = start + 360.0 * k as f32 / views as f32;
    if yaw > 3600.0 {
        yaw - 360.0
    } else {
        yaw
    }
}

/// The frame's colour before the 8-bit encode, linear RGBA.
///
/// The frame reads back only the RGBA8 sRGB colour target today, so this decodes it: exact
/// for every code, but no finer than the 8-bit image and clipped to [0, 1]. When the frame
/// fills `RenderOutput::color_linear` (requested), this returns it instead.
fn linear_color(out: &RenderOutput) -> Vec<f32> {
    match &out.color_linear {
        Some(linear) => linear.clone(),
        None => srgb::linear_from_srgb8(&out.color),
    }
}

/// How long each view of an animation shows without --frame-ms.
pub const DEFAULT_FRAME_MS: u16 = 100;

/// The flags given that a render with `params` into `kind` does not read, each with the
/// reason: the table's (params/table.rs), the scene's (args.rs SCENE_READS) and render's own.
pub fn ignored(args: &RenderArgs, params: &RenderParams, kind: ImageKind) -> Vec<(&'static str, String)> {
    let mut out = args.technique.ignored(params);
    out.extend(args.scene.ignored(params));
    if args.frame_ms.is_some() && !kind.is_animation() {
        out.push((
            "--frame-ms",
            "only an animation (--turntable with --out FILE.apng or FILE.gif) shows its views for a time".into(),
        ));
    }
    out
}

/// What a render will do, decided from its arguments alone (no device, no file written):
/// `batch` plans every job before the first renders.
pub struct Plan {
    /// The parameters, validated.
    pub params: RenderParams,
    /// The load and memory ceilings.
    pub limits: gbshade::params::Limits,
    /// The models, globs expanded.
    pub models: Vec<String>,
    /// Views of each model (--turntable).
    pub views: u32,
    /// What the images are written as.
    pub kind: ImageKind,
    /// Each model's output files.
    pub targets: Vec<Target>,
}

impl Plan {
    /// Every file and folder the render writes: its images, its --timings-out and --dump.
    pub fn outputs<'a>(&'a self, args: &'a RenderArgs) -> Vec<PathBuf> {
        let mut out: Vec<PathBuf> = self.targets.iter().flat_map(|t| t.paths()).cloned().collect();
        out.extend(args.timings_out.iter().cloned());
        out.extend(args.dump.iter().cloned());
        out
    }
}

/// Checks every value of `args` and decides its outputs; usage errors for values out of
/// range, an error of the model when a pattern matches no file.
pub fn plan(args: &RenderArgs) -> Result<Plan, Error> {
    let mut params = args.scene.params((params::DEFAULT_WIDTH, params::DEFAULT_HEIGHT));
    args.technique.apply(&mut params);
    params.validate()?;
    let limits = args.scene.limits()?;
    let models = models(args)?;
    let views = args.turntable.unwrap_or(1);
    let (kind, targets) = targets(args.out.as_deref(), &models, views, args.png_depth)?;
    if let Some(path) = &args.timings_out {
        if models.len() * views as usize > 1 {
            return Err(Error::usage("--timings-out writes the samples of one image; this run renders several"));
        }
        gbshade::bench::samples::Format::of(path)?;
    }
    Ok(Plan { params, limits, models, views, kind, targets })
}

/// Renders everything `args` asks for on `device` and returns the files written. With
/// `count_views`, each view is a step of `progress` (a batch counts jobs instead).
pub fn run(
    args: &RenderArgs,
    device: &mut Device,
    progress: &Progress,
    count_views: bool,
) -> Result<Vec<PathBuf>, Error> {
    let Plan { params, limits, models, views, kind, targets } = plan(args)?;
    for (flag, why) in ignored(args, &params, kind) {
        warn(&format!("{flag} has no effect: {why}"));
    }
    // Output locations are checked, and missing folders made, before any GPU work.
    let to_stdout = args.out.as_deref() == Some(STDOUT);
    if to_stdout && std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        return Err(Error::usage(
            "--out - writes a PNG to standard output, which is a terminal here: pipe or redirect it (| display, > a.png)",
        ));
    }
    // With the image on standard output, what would be printed there goes to standard error.
    let say = |text: &str| {
        if to_stdout {
            gbshade::error::eprint_text(text);
        } else {
            stdout::print(text);
        }
    };
    let mut folders: Vec<PathBuf> =
        targets.iter().flat_map(|t| t.paths()).filter(|_| !to_stdout).map(|p| output::parent_dir(p)).collect();
    folders.sort();
    folders.dedup();
    for folder in &folders {
        output::prepare_dir(folder)?;
    }
    if let Some(dir) = &args.dump {
        output::prepare_dir(dir)?;
    }
    let images = models.len() * views as usize;
    if let Some(path) = &args.timings_out {
        output::prepare_file(path)?;
    }
    if count_views {
        progress.set_total(images as u64);
    }
    let mut capture = match &args.capture {
        Some(path) => Some(open_capture(path, images, args.scene.warmup, args.scene.frames)?),
        None => None,
    };
    let run = RunOptions {
        warmup: args.scene.warmup,
        frames: args.scene.frames,
        // Float and 16-bit outputs need the float buffers: the linear colour, or a study
        // view's raw values.
        read_buffers: args.dump.is_some() || kind == ImageKind::Exr || args.png_depth == 16,
        stats: args.stats && stats_on(device.get()?, true),
    };

    let mut written = Vec::new();
    for (model, target) in models.iter().zip(&targets) {
        progress.doing(model);
        // Every view of a turntable has the same pixel size (the camera orbits at one distance).
        let renderer = device.get()?;
        let (mesh, load) =
            lod_check::load_for_views(renderer, model, &limits, params.crease_angle, params.lod, &[params.clone()])?;
        for note in load.notes() {
            progress.note(&format!("{model}: {note}"));
        }
        // A frame too large for the GPU's memory renders in tiles that fit.
        let tile = renderer.check_memory(&mesh, &params, run.read_buffers, &limits)?;
        if let Some([w, h]) = tile.filter(|_| params.tile == [0, 0]) {
            progress.note(&format!(
                "{model}: the {}x{} frame does not fit the GPU's memory in one piece: rendering it in tiles of {w}x{h}",
                params.width, params.height
            ));
        }
        let gpu_mesh = renderer.upload(&mesh)?;
        let mut frames = Vec::new();
        for k in 0..views {
            let mut view = params.clone();
            view.camera.yaw = view_yaw(params.camera.yaw, k, views);
            if let Some(tile) = tile {
                view.tile = tile;
            }
            let timed = args.timings || args.timings_out.is_some();
            let began = timed.then(|| Conditions::begin(renderer.gpu()));
            let started = std::time::Instant::now();
            let out = match capture.take() {
                Some(mut capture) => {
                    let gpu = renderer.gpu().clone();
                    let (out, path) = capture.record(&gpu, || renderer.render(&gpu_mesh, &view, &run))?;
                    progress.note(&format!("wrote {} (RenderDoc capture of the frame)", path.display()));
                    out
                }
                None => renderer.render(&gpu_mesh, &view, &run)?,
            };
            let conditions = began.map(|c| {
                let frame_ms: Vec<f64> = out.frame_times.iter().map(|f| f.frame_ms).collect();
                c.end(started.elapsed().as_secs_f64(), interleave::drift(&interleave::block_medians(&frame_ms)))
            });
            let label = match target {
                Target::Files(files) => {
                    let path = &files[k as usize];
                    if to_stdout {
                        write_stdout(kind, &out)?;
                    } else {
                        write_image(path, kind, &view, &out)?;
                        progress.note(&format!("wrote {}", path.display()));
                    }
                    written.push(path.clone());
                    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
                }
                Target::Animation(path) => {
                    frames.push(out.color.clone());
                    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                    format!("{stem}-{k:03}")
                }
            };
            if let Some(dir) = &args.dump {
                let dir = if images == 1 { dir.clone() } else { dir.join(&label) };
                output::prepare_dir(&dir)?;
                let written =
                    write_dump(&dir, model, &view, &out, (renderer.device_name(), &renderer.vulkan()), &load.lod)?;
                progress.note(&format!("wrote {} in {}", written.join(", "), dir.display()));
            }
            if args.print_frame {
                progress.suspend(|| say(&args.format.write(&out.listing)));
            }
            let which = if views > 1 { format!(", view {k} (yaw {})", view.camera.yaw) } else { String::new() };
            let header = format!(
                "{model} on {} ({}): {} triangles, {}x{}{which}",
                renderer.device_name(),
                renderer.vulkan(),
                mesh.triangle_count(),
                out.width,
                out.height
            );
            if args.timings {
                let summary = conditions.as_ref().map(|c| c.summary()).unwrap_or_default();
                progress.suspend(|| say(&format!("{header}\n{}{summary}", out.timings.table())));
                if let Some(residuals) = &out.poisson_residuals {
                    let cycles: Vec<String> = residuals.iter().map(|r| format!("{r:.3e}")).collect();
                    let line = format!("poisson residual (RMS, before cycle 1 then after each): {}", cycles.join(" "));
                    progress.suspend(|| say(&format!("{line}\n")));
                }
            }
            if let Some(table) = out.timings.counters_table() {
                // Under --timings it follows the times, under their header.
                let text = if args.timings { table } else { format!("{header}\n{table}") };
                progress.suspend(|| say(&text));
            }
            if let Some(path) = &args.timings_out {
                let driver = renderer.gpu().properties.driver.clone();
                let context = gbshade::bench::samples::Context {
                    model,
                    triangles: mesh.triangle_count(),
                    lod: Some(&load.lod),
                    device: renderer.device_name(),
                    driver: &driver,
                    warmup: run.warmup,
                    params: &view,
                    conditions: conditions.as_ref().expect("measured with --timings-out"),
                };
                gbshade::bench::samples::write(path, &out, &context)?;
                progress.note(&format!("wrote {}", path.display()));
            }
            if count_views {
                progress.step();
            }
        }
        if let Target::Animation(path) = target {
            let (w, h) = (params.width, params.height);
            match kind {
                ImageKind::Apng => output::write_apng(path, w, h, &frames, args.frame_ms.unwrap_or(DEFAULT_FRAME_MS))?,
                _ => output::write_gif(path, w, h, &frames, args.frame_ms.unwrap_or(DEFAULT_FRAME_MS))?,
            }
            progress.note(&format!("wrote {} ({} views)", path.display(), frames.len()));
            written.push(path.clone());
        }
    }
    Ok(written)
}

/// RenderDoc's API for `--capture`, checked before any GPU work: a file named .rdc, one
/// frame of one image, and gbshade under RenderDoc.
fn open_capture(path: &Path, images: usize, warmup: u32, frames: u32) -> Result<FrameCapture, Error> {
    if path.extension().and_then(|e| e.to_str()) != Some("rdc") {
        return Err(Error::usage(format!("--capture takes a FILE.rdc (RenderDoc's capture), not {}", path.display())));
    }
    if images != 1 || warmup != 0 || frames != 1 {
        return Err(Error::usage(format!(
            "--capture records one frame, and this render draws {} image(s) of {} frame(s) each: drop --views, the extra models, --warmup, --frames and --timings",
            images,
            warmup + frames
        )));
    }
    output::prepare_file(path)?;
    FrameCapture::new(path)
}

/// Writes one view as `kind` asks.
fn write_image(path: &Path, kind: ImageKind, params: &RenderParams, out: &RenderOutput) -> Result<(), Error> {
    let (w, h) = (out.width, out.height);
    match kind {
        ImageKind::Png8 => output::write_png(path, w, h, &out.color),
        ImageKind::Png16 => output::write_png16(path, w, h, &srgb::srgb16_from_linear(&linear_color(out))),
        ImageKind::Exr => match output::raw_view(params.style.style, out) {
            // A study view's raw values are the passes' own, at their resolution.
            Some(raw) => output::write_exr(path, out.buffer_width, out.buffer_height, &raw),
            None => output::write_exr(path, w, h, &linear_color(out)),
        },
        ImageKind::Apng | ImageKind::Gif => unreachable!("animations are written once all views are rendered"),
    }
}

/// Writes one view to standard output as a PNG of `kind`'s depth (`--out -`).
fn write_stdout(kind: ImageKind, out: &RenderOutput) -> Result<(), Error> {
    let (w, h) = (out.width, out.height);
    let bytes = match kind {
        ImageKind::Png16 => output::png16_bytes(w, h, &srgb::srgb16_from_linear(&linear_color(out)))?,
        _ => output::png_bytes(w, h, &out.color)?,
    };
    stdout::write(&bytes);
    Ok(())
}

/// Writes the buffers of `--dump` into `dir`; returns the names written.
fn write_dump(
    dir: &Path,
    model: &str,
    params: &RenderParams,
    out: &RenderOutput,
    // The device's name and its Vulkan path (Renderer::vulkan).
    device: (&str, &str),
    lod: &gbshade::scene::lod::LodReport,
) -> Result<Vec<&'static str>, Error> {
    // The float buffers are the passes' own: under --supersample N, N times the image size.
    let (w, h) = (out.buffer_width, out.buffer_height);
    let mut written = vec!["normal.exr", "enhanced_normal.exr"];
    output::write_exr(&dir.join("normal.exr"), w, h, out.normal_depth.as_ref().expect("requested with --dump"))?;
    output::write_exr(&dir.join("enhanced_normal.exr"), w, h, out.enhanced.as_ref().expect("requested with --dump"))?;
    if let Some(blurred) = &out.blurred {
        output::write_exr(&dir.join("blurred_normal.exr"), w, h, blurred)?;
        let lambda = params.enhancement.sharpen;
        let normals = out.normal_depth.as_ref().expect("requested with --dump");
        output::write_exr(
            &dir.join("sharpen_difference.exr"),
            w,
            h,
            &output::sharpen_difference(normals, blurred, lambda),
        )?;
        written.extend(["blurred_normal.exr", "sharpen_difference.exr"]);
    }
    if let Some(curvature) = &out.curvature {
        output::write_exr(&dir.join("curvature.exr"), w, h, curvature)?;
        written.push("curvature.exr");
    }
    output::write_json(
        &dir.join("frame.json"),
        &output::frame_report(model, params, out, device.0, device.1, Some(lod)),
    )?;
    written.push("frame.json");
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paths(out: Option<&str>, models: &[&str], views: u32) -> Result<Vec<Target>, Error> {
        let models: Vec<String> = models.iter().map(|m| m.to_string()).collect();
        targets(out, &models, views, 8).map(|(_, t)| t)
    }

    #[test]
    fn one_model_keeps_the_old_default_and_several_take_their_names() {
        assert_eq!(paths(None, &["builtin:relief"], 1).unwrap(), vec![Target::Files(vec!["gbshade.png".into()])]);
        let t = paths(Some("out/"), &["a/bunny.obj", "builtin:torus"], 1).unwrap();
        assert_eq!(t, vec![Target::Files(vec!["out/bunny.png".into()]), Target::Files(vec!["out/torus.png".into()])]);
        let t = paths(Some("r/{index}-{name}.exr"), &["x.ply"], 1).unwrap();
        assert_eq!(t, vec![Target::Files(vec!["r/0-x.exr".into()])]);
    }

    #[test]
    fn turntables_number_their_views_or_animate() {
        let t = paths(Some("t.png"), &["m.stl"], 3).unwrap();
        assert_eq!(t, vec![Target::Files(vec!["t-000.png".into(), "t-001.png".into(), "t-002.png".into()])]);
        let t = paths(Some("d.x/{name}_{frame}.png"), &["m.stl"], 2).unwrap();
        assert_eq!(t, vec![Target::Files(vec!["d.x/m_000.png".into(), "d.x/m_001.png".into()])]);
        assert_eq!(paths(Some("spin.gif"), &["m.stl"], 8).unwrap(), vec![Target::Animation("spin.gif".into())]);
        assert_eq!(view_yaw(30.0, 2, 8), 120.0);
        assert_eq!(view_yaw(3500.0, 1, 2), 3320.0);
    }

    #[test]
    fn patterns_that_would_overwrite_are_usage_errors() {
        let e = paths(Some("one.png"), &["a.obj", "b.obj"], 1).unwrap_err();
        assert!(e.is_usage() && e.to_string().contains("names one file for 2 models"), "{e}");
        let e = paths(Some("o/{name}.png"), &["x/a.obj", "y/a.obj"], 1).unwrap_err();
        assert!(e.to_string().contains("would both write o/a.png"), "{e}");
        assert!(paths(Some("{frame}.gif"), &["a.obj"], 2).unwrap_err().to_string().contains("drop {frame}"));
        assert!(paths(Some("{nme}.png"), &["a.obj"], 1).unwrap_err().to_string().contains("unknown placeholder"));
        assert!(paths(Some("a.jpg"), &["a.obj"], 1).unwrap_err().to_string().contains(".png, .exr, .apng or .gif"));
    }
}
