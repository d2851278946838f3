//! `gbshade view`: the frame, live, in a window. Above the renderer: one `Renderer` on a
//! `Gpu` opened with the window's surface extensions, the same frame as `render` plus its
//! present step (frame.rs), a swapchain (gpu/swapchain.rs), and the event loop and camera
//! controls here. The state the viewer changes is a `RenderParams` (camera included), so
//! "copy as command" and the screenshots are `gbshade render` of that state.
//!
//! The panel (panel.rs: egui drawn by our own viewer step after the present blit, timed
//! as the "panel" scope) holds the parameter widgets generated from the table
//! (widgets.rs) and the live timing (timing.rs). The buffer inspector (inspector.rs)
//! shows a target through its `--style` view; the probe is `Renderer::probe_pixel`, a
//! one-pixel readback; its thumbnails (thumbnails.rs) are the views rendered small and
//! drawn by the panel's egui.

mod app;
pub mod bench;
pub mod command_line;
pub mod controls;
pub mod inspector;
mod levels;
mod panel;
pub mod script;
pub mod thumbnails;
mod timing;
mod widgets;

use super::args::{warn, ParamArgs, SceneArgs};
use clap::Args;
use gbshade::gpu::swapchain::PresentMode;
use gbshade::params;
use gbshade::params::table::heading;
use gbshade::Error;
use std::path::PathBuf;

#[derive(Args)]
pub struct ViewArgs {
    /// The model to show (or --model); the first one given. [default: builtin:relief]
    #[arg(value_name = "MODEL")]
    pub models: Vec<String>,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub technique: ParamArgs,
    /// How frames reach the screen: fifo (waits for the display, never tears), mailbox or
    /// immediate; one the window lacks falls back to fifo with a warning.
    #[arg(help_heading = heading::OUTPUT, long, value_name = "MODE", default_value = "fifo")]
    pub present_mode: PresentMode,
    /// Run the commands of FILE, one a line (set FLAG VALUE, orbit DX DY, pan DX DY, zoom
    /// F, resize W H, screenshot PATH, wait N, wait-input, print-command, panel on|off,
    /// print-panel, print-timings, show TARGET, thumbnails on|off, print-thumbnails, probe
    /// X Y, load PATH, quit), then keep the window open unless it quits.
    #[arg(help_heading = heading::INPUT, long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Print the first shown frame as recorded, its present step included.
    #[arg(help_heading = heading::OUTPUT, long)]
    pub print_frame: bool,
    /// How --print-frame writes the frame: text, dot or mermaid (as render's --format).
    #[arg(help_heading = heading::OUTPUT, long, value_name = "FORMAT", default_value = "text", requires = "print_frame")]
    pub format: crate::cli::args::FrameFormat,
    /// Show the panel (every parameter, the lights, the live timing) at the start; F1
    /// shows or hides it.
    #[arg(help_heading = heading::OUTPUT, long, value_name = "on|off", default_value = "on", value_parser = on_off,
        action = clap::ArgAction::Set)]
    pub panel: bool,
    /// Start with the timing graph running: the window redraws continuously (otherwise
    /// only when something changed); the panel's "run" switch toggles it.
    #[arg(help_heading = heading::TIMING, long)]
    pub timing_graph: bool,
    /// The frames the live timing's graph, median and p95 cover.
    #[arg(help_heading = heading::TIMING, long, value_name = "N", default_value_t = timing::DEFAULT_FRAMES as u32,
        value_parser = clap::value_parser!(u32).range(2..=10_000))]
    pub timing_frames: u32,
    /// Write a timeline of every frame shown here when the viewer ends (Chrome trace-event
    /// format, as `render --trace`; the present and panel steps on the GPU track too).
    #[arg(help_heading = heading::TIMING, long, value_name = "FILE.json")]
    pub trace: Option<PathBuf>,
    /// Count each pass's work with pipeline statistics queries (as render --stats): the
    /// live timing shows the last frame's counters under its table, and print-timings
    /// writes them.
    #[arg(help_heading = heading::TIMING, long)]
    pub stats: bool,
}

pub fn on_off(text: &str) -> Result<bool, String> {
    match text {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("{text:?} is neither on nor off")),
    }
}

/// The message when there is no display to open a window on.
pub const NO_DISPLAY: &str = "gbshade view needs a display: set DISPLAY or WAYLAND_DISPLAY, or run it under xvfb-run";

/// `gbshade view`.
pub fn command(args: ViewArgs, quiet: bool) -> Result<(), Error> {
    let script = args.script.as_deref().map(script::read).transpose()?.unwrap_or_default();
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
        return Err(Error::Device(NO_DISPLAY.into()));
    }
    let mut params = args.scene.params((params::DEFAULT_WIDTH, params::DEFAULT_HEIGHT));
    args.technique.apply(&mut params);
    params.validate()?;
    for (flag, why) in args.technique.ignored(&params) {
        warn(&format!("{flag} has no effect: {why}"));
    }
    let model = match (args.scene.model.as_slice(), args.models.as_slice()) {
        ([], []) => args.scene.single_model()?,
        ([one, ..], _) | ([], [one, ..]) => one.clone(),
    };
    if args.scene.model.len() + args.models.len() > 1 {
        warn(&format!("gbshade view shows one model; showing {model}"));
    }
    let limits = args.scene.limits()?;
    let options = app::Options {
        model,
        params,
        limits,
        device: args.scene.device.clone(),
        present_mode: args.present_mode,
        script,
        print_frame: args.print_frame.then_some(args.format),
        quiet,
        panel: args.panel,
        timing_graph: args.timing_graph,
        timing_frames: args.timing_frames as usize,
        stats: args.stats,
    };
    super::args::start_trace(args.trace.as_deref(), "gbshade view")?;
    let result = app::run(options).map(|_| ());
    let traced = super::args::finish_trace(args.trace.as_deref(), quiet);
    result.and(traced)
}
