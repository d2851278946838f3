//! The viewer's script steps (`--script`; view/script.rs parses them): each run against the
//! view, until one waits for frames, a resize or input; and what its print steps print.

use super::super::super::stdout;
use super::super::command_line;
use super::super::controls;
use super::super::script::Step;
use super::super::thumbnails::Thumbnails;
use super::super::widgets::Change;
use super::App;
use gbshade::params::{table, RenderParams};
use gbshade::Error;
use std::path::Path;
use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;

impl App {
    /// Runs the script's next steps until one waits (frames or a resize) or it ends.
    pub(super) fn advance(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Error> {
        let mut changed = false;
        while self.waiting_frames == 0 && self.waiting_size.is_none() && !self.waiting_input {
            let Some((line, step)) = self.script.pop_front() else { break };
            let at = |e: Error| Error::usage(format!("script line {line}: {e}"));
            match step {
                Step::Set(flag, value) => {
                    set(&mut self.params, &flag, &value).map_err(at)?;
                    self.inspector.follow(&self.params);
                    changed = true;
                }
                Step::Orbit(dx, dy) => {
                    controls::orbit(&mut self.params.camera, dx, dy);
                    changed = true;
                }
                Step::Pan(dx, dy) => {
                    controls::pan(&mut self.params.camera, dx, dy);
                    changed = true;
                }
                Step::Zoom(f) => {
                    controls::zoom(&mut self.params.camera, f);
                    changed = true;
                }
                Step::Resize(w, h) => {
                    // The 3D view's size, as --size: the window is wider by the panel's
                    // column while it is shown.
                    let Some(live) = &self.live else { continue };
                    let column = match self.show_panel && live.panel.is_some() {
                        true => super::super::panel::column(live.window.scale_factor()),
                        false => 0,
                    };
                    let size = PhysicalSize::new(w + column, h);
                    if live.window.inner_size() != size {
                        let _ = live.window.request_inner_size(size);
                        self.waiting_size = Some((size.width, size.height));
                    }
                }
                Step::Screenshot(path) => self.screenshot(Path::new(&path)).map_err(at)?,
                Step::Wait(n) => {
                    self.waiting_frames = n;
                    changed |= n > 0;
                }
                Step::PrintCommand => self.print_command(),
                Step::WaitInput => self.waiting_input = true,
                Step::Thumbnails(on) => {
                    changed |= self.thumbnails.is_some() != on;
                    self.set_thumbnails(on);
                }
                Step::PrintThumbnails => self.print_thumbnails(),
                Step::Panel(on) => {
                    changed |= self.show_panel != on;
                    self.show_panel = on;
                }
                Step::PrintPanel => self.print_panel(),
                Step::PrintTimings => {
                    let json = self.history.summary().map(|s| s.json()).unwrap_or_default();
                    stdout::println(&json.to_string());
                }
                Step::Show(view) => {
                    self.inspector.show(&mut self.params, view).map_err(at)?;
                    self.thumbnails = None;
                    changed = true;
                }
                Step::Probe(x, y) => {
                    let probe = self.probe_at(x, y).map_err(at)?;
                    stdout::println(&probe.to_string());
                }
                Step::Load(path) => changed |= self.load(&path),
                Step::Quit => {
                    event_loop.exit();
                    return Ok(());
                }
            }
        }
        if changed {
            self.redraw();
        }
        Ok(())
    }

    /// The panel's rect and its widgets' (pixels) from the last frame that showed it.
    pub(super) fn print_panel(&self) {
        let panel = self.live.as_ref().and_then(|l| l.panel.as_ref()).filter(|_| self.show_panel);
        let text = |r: egui::Rect| format!("{} {} {} {}", r.min.x, r.min.y, r.width(), r.height());
        let mut out = match panel.and_then(|p| p.rect) {
            Some(rect) => format!("panel {}", text(rect)),
            None => "panel none".to_string(),
        };
        for (name, rect) in panel.map(|p| p.placed.as_slice()).unwrap_or_default() {
            out.push_str(&format!("\nwidget {} {}", name.replace(' ', "-"), text(*rect)));
        }
        out.push_str("\npanel end");
        stdout::println(&out);
    }

    /// Shows or hides the thumbnails.
    pub(super) fn set_thumbnails(&mut self, on: bool) {
        if on != self.thumbnails.is_some() {
            self.thumbnails = on.then(Thumbnails::default);
        }
    }

    /// Each thumbnail's image rect, from the last frame that showed them.
    pub(super) fn print_thumbnails(&self) {
        let mut out = String::new();
        for (c, _) in self.thumbnails.as_ref().map(|t| t.cells.as_slice()).unwrap_or_default() {
            out.push_str(&format!("thumbnail {} {} {} {} {}\n", c.name, c.x, c.y, c.width, c.height));
        }
        out.push_str("thumbnails end");
        stdout::println(&out);
    }

    pub(super) fn print_command(&self) {
        // The level of detail drawn, as the --lod that draws it (a budget, or off).
        let drawn = RenderParams { lod: self.levels.lod(), ..self.params.clone() };
        stdout::println(&command_line::render_command(&self.options.model, &drawn));
    }
}

/// A change the panel asked for, applied as `--script set` applies one (the table's parser
/// and validation): a value that fails leaves `params` as they were.
pub(super) fn apply(params: &mut RenderParams, change: &Change) -> Result<(), Error> {
    match change {
        Change::Set(flag, value) => set(params, flag, value),
        Change::Lights(lights) => {
            let mut next = params.clone();
            next.lights = lights.clone();
            next.validate()?;
            *params = next;
            Ok(())
        }
    }
}

/// `set FLAG VALUE`: one parameter of the table, parsed and checked as on the command line.
pub(super) fn set(params: &mut RenderParams, flag: &str, value: &str) -> Result<(), Error> {
    let command = clap::Command::new("set").no_binary_name(true).args(table::args());
    let matches = command.try_get_matches_from([format!("--{flag}"), value.to_string()]).map_err(|e| {
        Error::usage(e.render().to_string().lines().next().unwrap_or("").trim_start_matches("error: ").to_string())
    })?;
    let mut next = params.clone();
    table::apply(&mut next, &matches);
    next.validate()?;
    *params = next;
    Ok(())
}
