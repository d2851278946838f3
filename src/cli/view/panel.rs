//! The viewer's panel: egui, fed the window's events by egui-winit, laid out each frame
//! (the parameter widgets from the table and the live timing), tessellated on the CPU and
//! drawn over the window's image by egui-ash-renderer on our device and gpu-allocator, as
//! frame.rs's last viewer step ("panel", an `Overlay`: timed in a scope of its own, never
//! counted in the technique's frame). The panel is a column at the window's right edge;
//! outside it the window shows the frame untouched.

use super::thumbnails::{self, Thumbnails};
use super::timing::{self, History};
use super::widgets::{Change, Placed, Widgets};
use ash::vk;
use egui_ash_renderer::{DynamicRendering, Options, RenderMode, Renderer};
use gbshade::frame::Overlay;
use gbshade::gpu::{Gpu, Image, Owned};
use gbshade::params::{RenderParams, Style};
use gbshade::Error;
use std::cell::RefCell;
use std::sync::Arc;
use std::time::Duration;
use winit::window::Window;

/// The panel's width, points.
pub const WIDTH: f32 = 330.0;

/// The panel's column in physical pixels at `scale` (pixels a point): what it takes of
/// the window's width, the 3D view having the rest (app::view_area).
pub fn column(scale: f64) -> u32 {
    (WIDTH * scale as f32).ceil() as u32
}

/// What the panel asked for in one frame.
#[derive(Default)]
pub struct Asked {
    /// Parameter and light changes, in the order made.
    pub changes: Vec<Change>,
    /// Draw again after this long (egui's animations, a tooltip's delay).
    pub repaint: Option<Duration>,
    /// The thumbnail clicked: its view (None: the final colour), to open full-window.
    pub picked: Option<Option<Style>>,
}

/// What the panel shows besides the parameters, and the viewer's switches it holds.
pub struct Shown<'a> {
    pub params: &'a RenderParams,
    pub history: &'a History,
    /// The last change that could not be applied, shown in red.
    pub error: Option<&'a str>,
    /// Redraw continuously (the timing graph runs).
    pub live: &'a mut bool,
    /// The frames the timing covers.
    pub frames: &'a mut usize,
    /// The last probe's lines (P, or the script's `probe X Y`): every target's floats at
    /// one pixel; empty before the first probe.
    pub probe: Vec<String>,
    /// The column of parameters and timing is shown (F1).
    pub side: bool,
    /// The level of detail drawn (levels.rs's line).
    pub level: String,
    /// The inspector's thumbnails, over the rest of the window (T).
    pub thumbnails: Option<&'a mut Thumbnails>,
}

/// egui's context, input and renderer, and the last frame's drawing.
pub struct Panel {
    // Field order is drop order: the renderer (its buffers and textures on the allocator)
    // before the pool; both before the `Gpu` the viewer drops last.
    renderer: RefCell<Renderer<egui_ash_renderer::allocator::GpuAllocator>>,
    pool: Owned<vk::CommandPool>,
    ctx: egui::Context,
    input: egui_winit::State,
    widgets: Widgets,
    primitives: Vec<egui::ClippedPrimitive>,
    pixels_per_point: f32,
    to_free: Vec<egui::TextureId>,
    /// The thumbnails' images as egui textures, in their cells' order.
    thumbnail_textures: Vec<egui::TextureHandle>,
    /// The panel's rect and each widget's, physical pixels, from the last layout.
    pub rect: Option<egui::Rect>,
    pub placed: Vec<Placed>,
    gpu: Arc<Gpu>,
    format: vk::Format,
}

fn failed(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Device(format!("the viewer's panel: {what}: {e}"))
}

impl Panel {
    /// A panel for `window`, drawing into swapchain images of `format`.
    pub fn new(gpu: &Arc<Gpu>, window: &Window, format: vk::Format) -> Result<Panel, Error> {
        let ctx = egui::Context::default();
        let input = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.properties.max_image_dimension_2d as usize),
        );
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let pool = unsafe { gpu.device.create_command_pool(&info, None) }.map_err(|e| failed("a command pool", e))?;
        let pool = Owned::new(gpu, pool, "panel.uploads");
        let renderer = Self::renderer(gpu, format)?;
        Ok(Panel {
            renderer: RefCell::new(renderer),
            pool,
            ctx,
            input,
            widgets: Widgets::new(),
            primitives: Vec::new(),
            pixels_per_point: window.scale_factor() as f32,
            to_free: Vec::new(),
            thumbnail_textures: Vec::new(),
            rect: None,
            placed: Vec::new(),
            gpu: gpu.clone(),
            format,
        })
    }

    fn renderer(
        gpu: &Arc<Gpu>,
        format: vk::Format,
    ) -> Result<Renderer<egui_ash_renderer::allocator::GpuAllocator>, Error> {
        let srgb = matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB);
        let mode = RenderMode::DynamicRendering(DynamicRendering {
            color_attachment_format: format,
            depth_attachment_format: None,
            stencil_attachment_format: None,
        });
        let options = Options { in_flight_frames: 1, srgb_framebuffer: srgb, ..Default::default() };
        let allocator = (*gpu.allocator).clone();
        Renderer::with_gpu_allocator(allocator, gpu.device.clone(), mode, options)
            .map_err(|e| failed("its renderer", e))
    }

    /// Passes a window event to egui: (egui used it, so the viewer must not; egui wants a redraw).
    /// A redraw request is not passed on: egui answers it with "redraw", which would draw
    /// forever.
    pub fn on_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> (bool, bool) {
        if matches!(event, winit::event::WindowEvent::RedrawRequested) {
            return (false, false);
        }
        let r = self.input.on_window_event(window, event);
        (r.consumed, r.repaint)
    }

    /// Whether egui has the keyboard (a text field has focus).
    pub fn wants_keyboard(&self) -> bool {
        self.ctx.text_edit_focused()
    }

    /// Lays the panel out for this frame, uploads what its textures need, and keeps its
    /// drawing for `Overlay::record`; swapchain images of another `format` than before
    /// rebuild the renderer.
    pub fn prepare(&mut self, window: &Window, format: vk::Format, shown: Shown) -> Result<Asked, Error> {
        if format != self.format {
            *self.renderer.get_mut() = Self::renderer(&self.gpu, format)?;
            self.format = format;
        }
        let raw = self.input.take_egui_input(window);
        let mut asked = Asked::default();
        let mut placed = Vec::new();
        let mut panel_rect = None;
        let widgets = &mut self.widgets;
        let Shown { params, history, error, live, frames, probe, side, level, mut thumbnails } = shown;
        match thumbnails.as_deref_mut() {
            Some(t) if t.fresh => {
                t.fresh = false;
                self.thumbnail_textures = t
                    .cells
                    .iter()
                    .map(|(cell, rgba)| {
                        let size = [cell.width as usize, cell.height as usize];
                        let image = egui::ColorImage::from_rgba_unmultiplied(size, rgba);
                        self.ctx.load_texture(cell.name, image, egui::TextureOptions::NEAREST)
                    })
                    .collect();
            }
            Some(_) => {}
            None => self.thumbnail_textures.clear(),
        }
        let cells: Vec<thumbnails::Cell> = match thumbnails.as_deref() {
            Some(t) => t.cells.iter().map(|(c, _)| c.clone()).collect(),
            None => Vec::new(),
        };
        let textures = &self.thumbnail_textures;
        let picked = &mut asked.picked;
        let (size, scale) = (window.inner_size(), window.scale_factor());
        let mut output = self.ctx.run_ui(raw, |ui| {
            if !side {
                draw_thumbnails(ui, &cells, textures, picked);
                return;
            }
            // The column the 3D view leaves (app::view_area), filled behind the panel: at a
            // fractional scale egui's panel may start a part of a pixel right of it.
            let ppp = ui.ctx().pixels_per_point();
            let left = size.width.saturating_sub(column(scale)).max(1) as f32 / ppp;
            let behind = egui::Rect::from_min_max(
                egui::pos2(left, 0.0),
                egui::pos2(size.width as f32 / ppp, size.height as f32 / ppp),
            );
            ui.ctx().layer_painter(egui::LayerId::background()).rect_filled(behind, 0.0, ui.visuals().panel_fill);
            let inner = egui::Panel::right("gbshade panel").exact_size(WIDTH).resizable(false).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    ui.heading("gbshade view");
                    ui.label("F1 hides the panel; drag orbits, shift or right drag pans, wheel zooms");
                    let r = ui.label(&level);
                    placed.push(("level-of-detail".into(), r.rect));
                    if let Some(e) = error {
                        ui.colored_label(egui::Color32::from_rgb(255, 110, 90), e);
                    }
                    let timing = egui::CollapsingHeader::new("Timing").default_open(true).show(ui, |ui| {
                        ui.horizontal(|ui| {
                            let r = ui.checkbox(live, "run (redraw continuously)");
                            placed.push(("timing-graph".into(), r.rect));
                            ui.label("frames");
                            ui.add(egui::DragValue::new(frames).range(2..=10_000));
                        });
                        timing::ui(ui, history);
                    });
                    placed.push(("heading:live-timing".into(), timing.header_response.rect));
                    if !probe.is_empty() {
                        let shown = egui::CollapsingHeader::new("Probe").default_open(true).show(ui, |ui| {
                            for line in &probe {
                                ui.monospace(line);
                            }
                        });
                        placed.push(("probe".into(), shown.header_response.rect));
                    }
                    widgets.ui(ui, params, &mut asked.changes, &mut placed);
                });
            });
            panel_rect = Some(inner.response.rect);
            draw_thumbnails(ui, &cells, textures, picked);
        });
        self.input.handle_platform_output(window, output.platform_output);
        let ppp = output.pixels_per_point;
        let to_pixels = |r: egui::Rect| egui::Rect::from_min_max((r.min * ppp).floor(), (r.max * ppp).ceil());
        self.rect = panel_rect.map(to_pixels);
        let clip = self.rect.unwrap_or(egui::Rect::NOTHING);
        // An open combo box's entries (`--FLAG=CHOICE`) float over the window, maybe
        // beyond the column: those in the window count.
        let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size.width as f32, size.height as f32));
        self.placed = placed
            .into_iter()
            .map(|(n, r)| (n, to_pixels(r)))
            .filter(|(n, r)| if n.contains('=') { screen.contains_rect(*r) } else { clip.contains_rect(*r) })
            .collect();
        let renderer = self.renderer.get_mut();
        // Taken out of the delta, which must be empty when dropped.
        let set: Vec<_> = output.textures_delta.set.drain().collect();
        self.to_free = output.textures_delta.free.drain().collect();
        for (id, deltas) in &set {
            for delta in deltas {
                renderer
                    .set_texture(self.gpu.queue, self.pool.raw(), *id, delta)
                    .map_err(|e| failed("a texture", e))?;
            }
        }
        self.primitives = self.ctx.tessellate(output.shapes, ppp);
        self.pixels_per_point = ppp;
        let delay = output.viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay);
        asked.repaint = delay.filter(|d| *d < Duration::from_secs(3600));
        Ok(asked)
    }

    /// After the frame that drew the panel is done: frees the textures egui let go.
    pub fn finish(&mut self) -> Result<(), Error> {
        let renderer = self.renderer.get_mut();
        for id in std::mem::take(&mut self.to_free) {
            renderer.free_texture(id).map_err(|e| failed("freeing a texture", e))?;
        }
        Ok(())
    }
}

/// The thumbnails over what the column leaves of the window (nothing when there are none):
/// each image pixel for pixel at its cell, its name under it; a click on either picks it.
fn draw_thumbnails(
    ui: &mut egui::Ui,
    cells: &[thumbnails::Cell],
    textures: &[egui::TextureHandle],
    picked: &mut Option<Option<Style>>,
) {
    if cells.is_empty() || textures.len() != cells.len() {
        return;
    }
    let ppp = ui.ctx().pixels_per_point();
    let fill = egui::Color32::from_gray(24);
    egui::CentralPanel::default().frame(egui::Frame::NONE.fill(fill)).show(ui, |ui| {
        for (cell, texture) in cells.iter().zip(textures) {
            let at = |x: u32, y: u32| egui::pos2(x as f32 / ppp, y as f32 / ppp);
            let image = egui::Rect::from_min_max(at(cell.x, cell.y), at(cell.x + cell.width, cell.y + cell.height));
            let whole = image.union(egui::Rect::from_min_max(
                image.left_bottom(),
                at(cell.x + cell.width, cell.y + cell.height + thumbnails::LABEL),
            ));
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            ui.painter().image(texture.id(), image, uv, egui::Color32::WHITE);
            ui.painter().text(
                whole.center_bottom() - egui::vec2(0.0, 2.0),
                egui::Align2::CENTER_BOTTOM,
                cell.name,
                egui::FontId::proportional(11.0),
                egui::Color32::from_gray(230),
            );
            let response = ui.interact(whole, ui.id().with(cell.name), egui::Sense::click());
            if response.clicked() {
                *picked = Some(cell.view);
            }
        }
    });
}

impl Overlay for Panel {
    fn record(&self, cmd: vk::CommandBuffer, window: &Image) -> gbshade::Result<()> {
        let mut renderer = self.renderer.borrow_mut();
        renderer.cmd_draw(cmd, window.extent, self.pixels_per_point, &self.primitives).map_err(|e| failed("drawing", e))
    }
}
