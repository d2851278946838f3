//! The viewer's event loop (winit 0.30): one window, its swapchain, and the state the
//! input changes. A frame is drawn only when something changed (input, a resize, a script
//! step); a minimized or zero-sized window draws nothing and the loop sleeps in the event
//! wait.

mod input;
mod steps;

use super::super::stdout;
use super::command_line;
use super::inspector::{self, Inspector};
use super::levels::Levels;
use super::panel::{self, Panel};
use super::script::Line;
use super::thumbnails::Thumbnails;
use super::timing::History;
use gbshade::gpu::swapchain::{Acquired, PresentMode, Swapchain};
use gbshade::gpu::{GpuOptions, Stats};
use gbshade::params::{Limits, RenderParams};
use gbshade::passes::GpuMesh;
use gbshade::pixel_probe::PixelValues;
use gbshade::scene::{CameraParams, Mesh};
use gbshade::{output, Error, Renderer, RunOptions};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawWindowHandle};
use std::collections::VecDeque;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use steps::apply;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::MouseButton;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::ModifiersState;
use winit::window::Window;

/// What `gbshade view` was started with.
pub struct Options {
    pub model: String,
    pub params: RenderParams,
    pub limits: Limits,
    pub device: Option<String>,
    pub present_mode: PresentMode,
    pub script: Vec<Line>,
    pub print_frame: Option<crate::cli::args::FrameFormat>,
    pub quiet: bool,
    /// The panel shown at the start.
    pub panel: bool,
    /// Redraw continuously from the start (the timing graph runs).
    pub timing_graph: bool,
    /// The frames the live timing covers.
    pub timing_frames: usize,
    /// Count the passes' pipeline statistics in every frame shown (--stats).
    pub stats: bool,
}

/// Set by the SIGINT handler; the event loop looks at it at least every `INTERRUPT_POLL`.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
const INTERRUPT_POLL: Duration = Duration::from_millis(250);

extern "C" fn on_interrupt(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Ctrl-C ends the loop like closing the window (everything freed, the leak report run)
/// instead of killing the process mid-frame.
fn catch_interrupt() {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe { libc::signal(libc::SIGINT, on_interrupt as *const () as libc::sighandler_t) };
}

/// The window, its panel and its swapchain (dropped before the renderer; the surface
/// before the window).
struct Live {
    /// None where the window's images cannot be drawn into.
    panel: Option<Panel>,
    swapchain: Swapchain,
    window: Window,
}

struct App {
    // Field order is drop order: the window's objects, the mesh, then the renderer.
    live: Option<Live>,
    levels: Levels,
    renderer: Renderer,
    options: Options,
    params: RenderParams,
    start_camera: CameraParams,
    script: VecDeque<Line>,
    waiting_frames: u32,
    waiting_size: Option<(u32, u32)>,
    recreate: bool,
    drag: Option<(MouseButton, PhysicalPosition<f64>)>,
    cursor: PhysicalPosition<f64>,
    modifiers: ModifiersState,
    frames: u64,
    first_frame: Option<Instant>,
    last_frame: Option<Instant>,
    frame_ms: Vec<f64>,
    present_ms: Vec<f64>,
    panel_ms: Vec<f64>,
    screenshots: u32,
    error: Option<Error>,
    /// The panel is shown (F1, `panel on|off`).
    show_panel: bool,
    /// Redraw continuously (the panel's timing switch, --timing-graph).
    continuous: bool,
    /// The frames the live timing covers (the panel's setting).
    timing_frames: usize,
    history: History,
    /// The panel's last change that could not be applied.
    panel_error: Option<String>,
    /// When egui asked to be drawn again (an animation, a tooltip's delay).
    redraw_at: Option<Instant>,
    /// When each frame's present returned.
    frame_ends: Vec<Instant>,
    /// Which target the window shows (the buffer inspector).
    inspector: Inspector,
    /// The P key: the probe follows the cursor (a probe frame when it rests after moving).
    probe_follows_cursor: bool,
    /// The cursor moved since the last probe.
    probe_due: bool,
    /// The last probe's values.
    probe: Option<PixelValues>,
    /// The last model that failed to load, and why (shown in the title until a load works).
    load_error: Option<String>,
    /// The window's title as last set.
    title: String,
    /// The inspector's thumbnails, while shown (T, `thumbnails on`).
    thumbnails: Option<Thumbnails>,
    /// The script waits for real input (`wait-input`).
    waiting_input: bool,
}

/// What a viewer run leaves: its frames' times, and the renderer and mesh it showed (for
/// the viewer benchmark to time `render` on, once the window is gone).
pub struct Finished {
    /// When each frame's present returned, in order.
    pub frame_ends: Vec<Instant>,
    /// Each frame's GPU time (the technique's frame, the present apart).
    pub frame_ms: Vec<f64>,
    /// Each present step's GPU time.
    pub present_ms: Vec<f64>,
    /// Each panel step's GPU time (none while the panel is hidden).
    pub panel_ms: Vec<f64>,
    /// The state shown last.
    pub params: RenderParams,
    /// The mesh shown last (dropped before the renderer).
    pub mesh: GpuMesh,
    /// The renderer.
    pub renderer: Renderer,
}

/// Runs the viewer until the window closes, the script quits or Ctrl-C.
pub fn run(options: Options) -> Result<Finished, Error> {
    let (event_loop, renderer) = open(options.device.clone())?;
    run_on(event_loop, renderer, options)
}

/// The display's event loop (one a process: winit makes no second) and a renderer on a
/// device opened with its surface extensions.
pub fn open(device: Option<String>) -> Result<(EventLoop<()>, Renderer), Error> {
    let event_loop = EventLoop::new().map_err(|e| {
        Error::Device(format!("gbshade view cannot open the display: {e} (this build draws through X11)"))
    })?;
    let display = event_loop.display_handle().map_err(|e| Error::Device(format!("the display: {e}")))?.as_raw();
    let extensions = ash_window::enumerate_required_extensions(display)
        .map_err(|e| Error::Device(format!("no Vulkan surface for this display: {e}")))?;
    // SAFETY: ash-window's extension names are static, NUL-terminated strings.
    let window_extensions = extensions.iter().map(|&p| unsafe { std::ffi::CStr::from_ptr(p) }).collect();
    let renderer = Renderer::new(&GpuOptions { window_extensions, ..GpuOptions::from_env(device) })?;
    Ok((event_loop, renderer))
}

/// Runs the viewer on `open`'s event loop and renderer.
pub fn run_on(event_loop: EventLoop<()>, renderer: Renderer, options: Options) -> Result<Finished, Error> {
    let mut renderer = renderer;
    let params = options.params.clone();
    // The level of detail is checked at the starting view (lod_check); the zoom then
    // picks among levels built once (levels.rs).
    let limits = options.limits;
    let (levels, load) = Levels::load(&mut renderer, &options.model, &options.limits, &params, |r, m| {
        check_window_memory(r, m, &params, &limits)
    })?;
    for note in load.notes().iter().filter(|_| !options.quiet) {
        eprintln!("{}: {note}", options.model);
    }
    let stats = super::super::args::stats_on(&renderer, options.stats);
    renderer.set_window_stats(stats);
    catch_interrupt();
    let inspector = Inspector::new(&params);
    let mut app = App {
        inspector,
        probe_follows_cursor: false,
        probe_due: false,
        probe: None,
        load_error: None,
        title: String::new(),
        thumbnails: None,
        waiting_input: false,
        live: None,
        levels,
        renderer,
        start_camera: params.camera,
        params,
        script: options.script.iter().cloned().collect(),
        waiting_frames: 0,
        waiting_size: None,
        recreate: false,
        drag: None,
        cursor: PhysicalPosition::new(0.0, 0.0),
        modifiers: ModifiersState::empty(),
        frames: 0,
        first_frame: None,
        last_frame: None,
        frame_ms: Vec::new(),
        present_ms: Vec::new(),
        panel_ms: Vec::new(),
        frame_ends: Vec::new(),
        screenshots: 0,
        error: None,
        show_panel: options.panel,
        continuous: options.timing_graph,
        timing_frames: options.timing_frames,
        history: History::new(options.timing_frames),
        panel_error: None,
        redraw_at: None,
        options,
    };
    event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + INTERRUPT_POLL));
    let ran = event_loop.run_app(&mut app);
    app.live = None;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    ran.map_err(|e| Error::Device(format!("the window's event loop: {e}")))?;
    if !app.options.quiet {
        eprintln!("{}", app.summary());
    }
    app.renderer.check_validation()?;
    let App { frame_ends, frame_ms, present_ms, panel_ms, params, levels, renderer, .. } = app;
    Ok(Finished { frame_ends, frame_ms, present_ms, panel_ms, params, mesh: levels.into_mesh(), renderer })
}

/// The 3D view's rectangle of a window of `extent` (physical pixels): the whole window,
/// or with the panel shown the part at its left that the panel's column leaves (at least
/// one pixel wide). The frame renders at this size, so the camera's aspect and centre are
/// the view's, and screenshots, the probe and the inspector see the pixels shown.
pub(super) fn view_area(extent: ash::vk::Extent2D, panel: bool, scale: f64) -> ash::vk::Rect2D {
    let column = if panel { panel::column(scale) } else { 0 };
    let width = extent.width.saturating_sub(column).max(1);
    ash::vk::Rect2D { offset: ash::vk::Offset2D::default(), extent: ash::vk::Extent2D { width, height: extent.height } }
}

/// Fails unless `mesh` and a frame of `params` (its own technique, layout and
/// supersampling) fit the GPU's memory in one piece: `render` tiles a frame that does not,
/// the window does not.
fn check_window_memory(renderer: &Renderer, mesh: &Mesh, params: &RenderParams, limits: &Limits) -> Result<(), Error> {
    let whole = RenderParams { tile: [0, 0], ..params.clone() };
    match renderer.check_memory(mesh, &whole, false, limits)? {
        None => Ok(()),
        Some(_) => Err(Error::Memory(format!(
            "a {}x{} frame does not fit the GPU's memory in one piece, and the window does not render in tiles: \
             make the window or --supersample smaller (gbshade render tiles it)",
            params.width, params.height
        ))),
    }
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error.get_or_insert(e);
        event_loop.exit();
    }

    fn redraw(&self) {
        if let Some(live) = &self.live {
            live.window.request_redraw();
        }
    }

    /// The viewer's frame rate and GPU times since the first frame shown.
    fn summary(&self) -> String {
        let seconds = match (self.first_frame, self.last_frame) {
            (Some(a), Some(b)) => (b - a).as_secs_f64(),
            _ => 0.0,
        };
        let fps = if seconds > 0.0 { (self.frames.saturating_sub(1)) as f64 / seconds } else { 0.0 };
        let panel = match self.panel_ms.is_empty() {
            true => String::new(),
            false => format!(", panel {:.3} ms ({} frame(s))", Stats::of(&self.panel_ms).median, self.panel_ms.len()),
        };
        format!(
            "gbshade: view: {} frame(s) shown, {fps:.1} per second; GPU median: frame {:.3} ms, present {:.3} ms{panel}",
            self.frames,
            Stats::of(&self.frame_ms).median,
            Stats::of(&self.present_ms).median
        )
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Error> {
        // --size is the 3D view's: the window is wider by the panel's column while it is
        // shown (the scale factor known once the window exists: asked again if it differs).
        let scale = event_loop.primary_monitor().map_or(1.0, |m| m.scale_factor());
        let column = |scale: f64| if self.show_panel { panel::column(scale) } else { 0 };
        let size = PhysicalSize::new(self.params.width + column(scale), self.params.height);
        let attributes = Window::default_attributes().with_title("gbshade view").with_inner_size(size);
        let window = event_loop.create_window(attributes).map_err(|e| Error::Device(format!("a window: {e}")))?;
        if column(window.scale_factor()) != column(scale) {
            let size = PhysicalSize::new(self.params.width + column(window.scale_factor()), self.params.height);
            let _ = window.request_inner_size(size);
        }
        let display = window.display_handle().map_err(|e| Error::Device(format!("the display: {e}")))?.as_raw();
        let handle = window.window_handle().map_err(|e| Error::Device(format!("the window: {e}")))?.as_raw();
        let surface = self.renderer.gpu().create_surface(display, handle)?;
        let inner = window.inner_size();
        let extent = ash::vk::Extent2D { width: inner.width.max(1), height: inner.height.max(1) };
        let (swapchain, warning) = Swapchain::new(self.renderer.gpu(), surface, extent, self.options.present_mode)?;
        if let Some(w) = warning {
            super::warn(&w);
        }
        let panel = match swapchain.drawable() {
            true => Some(Panel::new(self.renderer.gpu(), &window, swapchain.format)?),
            false => {
                super::warn("this window's images cannot be drawn into: no panel");
                None
            }
        };
        self.live = Some(Live { panel, swapchain, window });
        self.redraw();
        Ok(())
    }

    /// Draws and presents one frame; nothing when the window has no area.
    fn draw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Error> {
        let Some(live) = &mut self.live else { return Ok(()) };
        let size = live.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(()); // minimized: wait for the next event
        }
        let wanted = ash::vk::Extent2D { width: size.width, height: size.height };
        if self.recreate || live.swapchain.extent != wanted {
            live.swapchain.recreate(wanted)?;
            self.recreate = false;
        }
        let (index, suboptimal) = match live.swapchain.acquire()? {
            Acquired::Image(i, s) => (i, s),
            Acquired::OutOfDate => {
                self.recreate = true;
                live.window.request_redraw();
                return Ok(());
            }
        };
        let sc = &live.swapchain;
        // The frame is the 3D view's size: the part of the window beside the panel.
        let area = view_area(sc.extent, self.show_panel && live.panel.is_some(), live.window.scale_factor());
        self.params.width = area.extent.width;
        self.params.height = area.extent.height;
        if self.levels.select(&self.params) && !self.options.quiet {
            eprintln!("gbshade: view: {}", self.levels.line());
        }
        let started = Instant::now();
        if let Some(thumbnails) = &mut self.thumbnails {
            // Rendered again only when the state or the grid changed.
            let mut lighting = self.params.clone();
            lighting.style.style = self.inspector.lighting();
            lighting.lod = self.levels.lod();
            let command = command_line::render_command(&self.options.model, &lighting);
            let cells = (area.offset.x as u32, area.offset.y as u32, area.extent.width, area.extent.height);
            thumbnails.update(&mut self.renderer, self.levels.mesh(), &lighting, &command, cells)?;
        }
        let overlay = self.show_panel || self.thumbnails.is_some();
        // The panel first: what it changed is this frame's state.
        let panel = live.panel.as_mut().filter(|_| overlay);
        let asked = match panel {
            Some(panel) => {
                let shown = panel::Shown {
                    params: &self.params,
                    history: &self.history,
                    error: self.panel_error.as_deref(),
                    live: &mut self.continuous,
                    frames: &mut self.timing_frames,
                    probe: self.probe.as_ref().map_or_else(Vec::new, |p| {
                        std::iter::once(format!("pixel ({}, {})", p.pixel.0, p.pixel.1)).chain(p.lines()).collect()
                    }),
                    side: self.show_panel,
                    level: self.levels.line(),
                    thumbnails: self.thumbnails.as_mut(),
                };
                let asked = panel.prepare(&live.window, sc.format, shown)?;
                self.history.capacity = self.timing_frames;
                for change in &asked.changes {
                    self.panel_error = apply(&mut self.params, change).err().map(|e| e.to_string());
                }
                if let Some(view) = asked.picked {
                    // A thumbnail clicked: its view full-window, drawn next frame (the
                    // thumbnails show only the views the technique serves).
                    self.panel_error = self.inspector.show(&mut self.params, view).err().map(|e| e.to_string());
                    self.thumbnails = None;
                    live.window.request_redraw();
                }
                Some(asked)
            }
            None => None,
        };
        let overlay =
            self.show_panel || self.thumbnails.is_some() || asked.as_ref().is_some_and(|a| a.picked.is_some());
        let panel = live.panel.as_ref().filter(|_| overlay).map(|p| p as &dyn gbshade::frame::Overlay);
        let (image, acquired, rendered) =
            (&sc.images[index as usize], sc.acquired_semaphore(), sc.rendered_semaphore(index));
        let window = gbshade::frame::Present { image, area };
        let (times, listing) =
            self.renderer.render_to_window_with(self.levels.mesh(), &self.params, window, panel, acquired, rendered)?;
        if let Some(panel) = live.panel.as_mut().filter(|_| overlay) {
            panel.finish()?;
        }
        if sc.present(index)? || suboptimal {
            self.recreate = true;
        }
        let now = Instant::now();
        self.first_frame.get_or_insert(started);
        self.last_frame = Some(now);
        self.frame_ends.push(now);
        self.frames += 1;
        self.frame_ms.push(times.frame_ms);
        for p in &times.viewer {
            match p.name {
                "present" => self.present_ms.push(p.ms),
                "panel" => self.panel_ms.push(p.ms),
                _ => {}
            }
        }
        self.history.push(times.clone(), (now - started).as_secs_f64() * 1e3, now);
        match asked.and_then(|a| a.repaint) {
            Some(d) if d.is_zero() => live.window.request_redraw(),
            Some(d) => self.redraw_at = Some(now + d),
            None => {}
        }
        if self.continuous {
            live.window.request_redraw();
        }
        if self.frames == 1 {
            if let Some(format) = self.options.print_frame {
                stdout::print(&format.write(&listing));
            }
            if !self.options.quiet {
                let id = match live.window.window_handle().map(|h| h.as_raw()) {
                    Ok(RawWindowHandle::Xlib(h)) => h.window,
                    Ok(RawWindowHandle::Xcb(h)) => h.window.get() as u64,
                    _ => 0,
                };
                eprintln!(
                    "gbshade: view: window 0x{id:x} shows {} at {}x{}",
                    self.options.model, size.width, size.height
                );
            }
        }
        if self.waiting_frames > 0 {
            self.waiting_frames -= 1;
            if self.waiting_frames > 0 {
                live.window.request_redraw();
            }
        }
        self.update_title();
        self.probe_due |= self.probe_follows_cursor;
        self.advance(event_loop)
    }

    /// Renders the current view as `gbshade render` would (no float buffers read back:
    /// neither file needs them) and writes its PNG and, beside it, its frame.json (PATH
    /// with the extension .frame.json).
    fn screenshot(&mut self, path: &Path) -> Result<(), Error> {
        let out = self.renderer.render(self.levels.mesh(), &self.params, &RunOptions::default())?;
        output::prepare_dir(&output::parent_dir(path))?;
        output::write_png(path, out.width, out.height, &out.color)?;
        let json = path.with_extension("frame.json");
        let lod = self.levels.report();
        let report = output::frame_report(
            &self.options.model,
            &self.params,
            &out,
            self.renderer.device_name(),
            &self.renderer.vulkan(),
            Some(&lod),
        );
        output::write_json(&json, &report)?;
        if !self.options.quiet {
            eprintln!("gbshade: view: wrote {} and {}", path.display(), json.display());
        }
        Ok(())
    }

    /// Every target's values at window pixel (`x`, `y`) of the current view (N times
    /// that in the passes' buffers under `--supersample N`).
    fn probe_at(&mut self, x: u32, y: u32) -> Result<PixelValues, Error> {
        let n = self.params.supersample.max(1);
        let probe = self.renderer.probe_pixel(self.levels.mesh(), &self.params, x * n, y * n)?;
        self.probe = Some(probe.clone());
        self.update_title();
        if self.show_panel {
            self.redraw(); // the panel's Probe section shows the new values
        }
        Ok(probe)
    }

    /// The last probe's values, one line a target ("normal_depth = (x, y, z, w)"), for the
    /// title; empty before the first probe.
    pub fn probe_lines(&self) -> Vec<String> {
        self.probe.as_ref().map(|p| p.lines()).unwrap_or_default()
    }

    /// The window's title: what it shows, the last load's error, the last probe.
    fn update_title(&mut self) {
        let mut title = format!("gbshade view: {} showing {}", self.options.model, inspector::shown_name(&self.params));
        if let Some(e) = &self.load_error {
            title.push_str(&format!(" | {e}"));
        }
        if let Some(p) = &self.probe {
            let (x, y) = p.pixel;
            title.push_str(&format!(" | probe ({x}, {y}): {}", self.probe_lines().join(", ")));
        } else if self.probe_follows_cursor {
            title.push_str(" | probe: move the cursor");
        }
        match &self.live {
            Some(live) if title != self.title => {
                live.window.set_title(&title);
                self.title = title;
            }
            _ => {}
        }
    }

    /// Shows the model at `path` instead of the current one; when it fails to load (or
    /// does not fit), says why on stderr and in the title and keeps the current one.
    /// True when the model changed.
    fn load(&mut self, path: &str) -> bool {
        match self.try_load(path) {
            Ok(mesh) => {
                self.levels = mesh;
                self.options.model = path.to_string();
                self.load_error = None;
                self.probe = None;
                if !self.options.quiet {
                    eprintln!("gbshade: view: shows {path}");
                }
                self.update_title();
                true
            }
            Err(e) => {
                let message = format!("{e}; still showing {}", self.options.model);
                eprintln!("gbshade: error: {message}");
                self.load_error = Some(message);
                self.update_title();
                false
            }
        }
    }

    fn try_load(&mut self, path: &str) -> Result<Levels, Error> {
        let (p, limits) = (&self.params, self.options.limits);
        let (levels, load) =
            Levels::load(&mut self.renderer, path, &limits, p, |r, m| check_window_memory(r, m, p, &limits))?;
        for note in load.notes().iter().filter(|_| !self.options.quiet) {
            eprintln!("{path}: {note}");
        }
        Ok(levels)
    }
}

#[cfg(test)]
mod tests {
    use super::super::widgets::Change;
    use super::*;

    #[test]
    fn a_panel_change_is_parsed_and_checked_as_a_script_set_and_a_bad_one_changes_nothing() {
        let mut p = RenderParams::default();
        apply(&mut p, &Change::Set("kernel", "7".into())).unwrap();
        assert_eq!(p.enhancement.kernel, 7);
        let e = apply(&mut p, &Change::Set("kernel", "4".into())).unwrap_err().to_string();
        assert!(e.contains("--kernel"), "{e}");
        assert_eq!(p.enhancement.kernel, 7, "a value that fails is not applied");
        let light = gbshade::scene::DirectionalLight { direction: [0.0, 0.0, 1.0], color: [1.0, 0.5, 0.0] };
        apply(&mut p, &Change::Lights(vec![light; 2])).unwrap();
        assert_eq!(p.lights, vec![light; 2]);
        let e = apply(&mut p, &Change::Lights(vec![light; 9]));
        assert!(e.is_err() && p.lights.len() == 2, "nine lights are too many: {e:?}");
    }
}
