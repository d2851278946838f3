//! The viewer's input: the window's events (the panel sees them first), the keys, the
//! mouse's orbit, pan and zoom.

use super::super::controls;
use super::{App, INTERRUPTED, INTERRUPT_POLL};
use gbshade::params::Style;
use gbshade::Error;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalPosition;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::{Key, NamedKey};
use winit::window::WindowId;

impl App {
    pub(super) fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) -> Result<(), Error> {
        let camera = &mut self.params.camera;
        match key.as_ref() {
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Named(NamedKey::F1) => self.show_panel = !self.show_panel,
            Key::Character(c) => match c.to_lowercase().as_str() {
                "q" => event_loop.exit(),
                "r" => *camera = self.start_camera,
                "o" => controls::toggle_projection(camera),
                "b" => {
                    self.inspector.next(&mut self.params);
                    self.thumbnails = None;
                }
                "t" => {
                    let on = self.thumbnails.is_none();
                    self.set_thumbnails(on);
                }
                "p" => {
                    self.probe_follows_cursor = !self.probe_follows_cursor;
                    self.probe_due = self.probe_follows_cursor;
                    self.probe = None;
                    self.update_title();
                    return Ok(());
                }
                "c" => {
                    self.print_command();
                    return Ok(());
                }
                "s" => {
                    let path = loop {
                        let candidate = format!("gbshade-view-{:03}.png", self.screenshots);
                        self.screenshots += 1;
                        if !Path::new(&candidate).exists() {
                            break candidate;
                        }
                    };
                    return self.screenshot(Path::new(&path));
                }
                digit => {
                    // 1 to 9: the styles in the order --style lists them.
                    let styles = <Style as clap::ValueEnum>::value_variants();
                    match digit.parse::<usize>().ok().and_then(|d| d.checked_sub(1)).and_then(|i| styles.get(i)) {
                        Some(style) => {
                            // As a panel change: a style the technique refuses (a buffer view
                            // under --technique unsharp-radiance) leaves the view as it was.
                            let mut next = self.params.clone();
                            next.style.style = *style;
                            if let Err(e) = next.validate() {
                                eprintln!("gbshade: error: {e}; still showing the last style");
                                return Ok(());
                            }
                            self.params = next;
                            self.inspector.follow(&self.params);
                        }
                        None => return Ok(()),
                    }
                }
            },
            _ => return Ok(()),
        }
        self.redraw();
        Ok(())
    }

    /// Real input arrived: a script waiting for it goes on after the next frame.
    pub(super) fn input_seen(&mut self) {
        if self.waiting_input {
            self.waiting_input = false;
            self.redraw();
        }
    }

    /// Whether window pixel `at` lies in the 3D view (not on the panel's column).
    pub(super) fn in_view(&self, at: PhysicalPosition<f64>) -> bool {
        let Some(live) = &self.live else { return false };
        let size = live.window.inner_size();
        let extent = ash::vk::Extent2D { width: size.width, height: size.height };
        let area = super::view_area(extent, self.show_panel && live.panel.is_some(), live.window.scale_factor());
        let (x, y) = (at.x - area.offset.x as f64, at.y - area.offset.y as f64);
        x >= 0.0 && y >= 0.0 && x < area.extent.width as f64 && y < area.extent.height as f64
    }

    pub(super) fn moved(&mut self, position: PhysicalPosition<f64>) {
        let (dx, dy) = ((position.x - self.cursor.x) as f32, (position.y - self.cursor.y) as f32);
        self.cursor = position;
        let Some((button, _)) = self.drag else {
            self.probe_due |= self.probe_follows_cursor;
            return;
        };
        let camera = &mut self.params.camera;
        match button {
            MouseButton::Left if !self.modifiers.shift_key() => {
                controls::orbit(camera, dx * controls::ORBIT_DEGREES_PER_PIXEL, dy * controls::ORBIT_DEGREES_PER_PIXEL)
            }
            _ => controls::pan_pixels(camera, dx, dy, self.params.height),
        }
        self.redraw();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.live.is_none() {
            if let Err(e) = self.open(event_loop) {
                self.fail(event_loop, e);
            }
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if INTERRUPTED.load(Ordering::SeqCst) {
            event_loop.exit();
        }
        if self.probe_due && self.drag.is_none() {
            self.probe_due = false;
            let size = self.live.as_ref().map(|l| l.window.inner_size()).unwrap_or_default();
            let (x, y) = (self.cursor.x.floor(), self.cursor.y.floor());
            if x >= 0.0
                && y >= 0.0
                && (x as u32) < size.width.min(self.params.width)
                && (y as u32) < size.height.min(self.params.height)
            {
                if let Err(e) = self.probe_at(x as u32, y as u32) {
                    self.fail(event_loop, e);
                }
            }
        }
        let now = Instant::now();
        if self.redraw_at.is_some_and(|at| at <= now) {
            self.redraw_at = None;
            self.redraw();
        }
        let wake = self.redraw_at.map_or(now + INTERRUPT_POLL, |at| at.min(now + INTERRUPT_POLL));
        event_loop.set_control_flow(ControlFlow::WaitUntil(wake));
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        // The panel sees the input first; what it uses (a click on a widget, typing into a
        // field) does not also turn the camera.
        let mut used = false;
        let overlay = self.show_panel || self.thumbnails.is_some();
        if let Some(live) = self.live.as_mut().filter(|_| overlay) {
            if let Some(panel) = &mut live.panel {
                let (consumed, repaint) = panel.on_event(&live.window, &event);
                used = consumed;
                if repaint {
                    live.window.request_redraw();
                }
            }
        }
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    if self.waiting_size == Some((size.width, size.height)) {
                        self.waiting_size = None;
                    }
                    self.redraw();
                }
                Ok(())
            }
            WindowEvent::RedrawRequested => self.draw(event_loop),
            WindowEvent::DroppedFile(path) => {
                if self.load(&path.to_string_lossy()) {
                    self.redraw();
                }
                Ok(())
            }
            WindowEvent::ModifiersChanged(m) => {
                self.modifiers = m.state();
                Ok(())
            }
            WindowEvent::MouseInput { state, button, .. } => {
                if state == ElementState::Released {
                    self.input_seen();
                }
                // A press on the panel's column is the panel's, whether or not a widget
                // took it: only a press in the 3D view starts a drag of the camera.
                self.drag = match state {
                    ElementState::Pressed if !used && self.in_view(self.cursor) => Some((button, self.cursor)),
                    _ => None,
                };
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.moved(position);
                Ok(())
            }
            WindowEvent::MouseWheel { .. } if used || !self.in_view(self.cursor) => Ok(()),
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 50.0,
                };
                controls::zoom(&mut self.params.camera, controls::ZOOM_PER_LINE.powf(lines));
                self.redraw();
                Ok(())
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.input_seen();
                let typing = self.live.as_ref().and_then(|l| l.panel.as_ref()).is_some_and(|p| p.wants_keyboard());
                match typing && self.show_panel {
                    true => Ok(()),
                    false => self.key(event_loop, &event.logical_key),
                }
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }
}
