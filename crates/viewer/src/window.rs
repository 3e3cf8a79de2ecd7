//! The window: winit's event loop and a softbuffer surface. The only code that touches a
//! window; everything it decides comes from [`ViewState`].
//!
//! It waits for input (`ControlFlow::Wait`) and draws a frame when something changed, never
//! in a busy loop; only a spin or a scripted run (`frames`) asks for the next frame itself.
//! Frames render on this thread into reused framebuffers (rayon parallelizes inside).

use std::num::NonZeroU32;
use std::rc::Rc;
use std::time::Instant;

use raster::Framebuffer;
use render::Renderer;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key as WKey, NamedKey};
use winit::window::{Window, WindowId};

use crate::present::{blit_scaled, framebuffer_pixels, pixels_to_rgb};
use crate::view_state::{Button, Effect, ViewState};
use crate::{
    FrameTiming, Key, ScreenshotSource, ViewerError, ViewerOptions, ViewerReport, help_text,
};

/// Pixels per wheel "line" for touchpads that scroll by pixels.
const PIXELS_PER_LINE: f64 = 40.0;

pub(crate) fn run(
    renderer: Renderer<'_>,
    state: ViewState,
    options: &ViewerOptions,
) -> Result<ViewerReport, ViewerError> {
    let event_loop = EventLoop::new()?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App {
        renderer,
        state,
        options,
        window: None,
        surface: None,
        full: None,
        reduced: None,
        pixels: Vec::new(),
        shown: Vec::new(),
        shown_size: (0, 0),
        report: ViewerReport::default(),
        error: None,
    };
    event_loop.run_app(&mut app)?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if app.options.screenshot.is_some() && app.report.screenshot.is_none() {
        // Closed before any frame was shown.
        return Err(ViewerError::Screenshot {
            path: app.options.screenshot.clone().unwrap_or_default(),
            message: "no frame was presented".into(),
        });
    }
    Ok(app.report)
}

type Surface = softbuffer::Surface<Rc<Window>, Rc<Window>>;

struct App<'r, 's> {
    renderer: Renderer<'s>,
    state: ViewState,
    options: &'r ViewerOptions,
    window: Option<Rc<Window>>,
    surface: Option<Surface>,
    /// The framebuffer at the window's size, and the one for reduced-resolution drags: two,
    /// so switching between them allocates nothing.
    full: Option<Framebuffer>,
    reduced: Option<Framebuffer>,
    /// The rendered buffer as pixels, at render size.
    pixels: Vec<u32>,
    /// The last presented window pixels (kept only for a screenshot).
    shown: Vec<u32>,
    shown_size: (u32, u32),
    report: ViewerReport,
    error: Option<ViewerError>,
}

impl App<'_, '_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: ViewerError) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    fn request_redraw(&self) {
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let (w, h) = self.options.size;
        let attrs = Window::default_attributes()
            .with_title(self.state.title(&self.options.name, None, 1.0))
            .with_inner_size(PhysicalSize::new(w, h));
        let window = Rc::new(event_loop.create_window(attrs)?);
        let context = softbuffer::Context::new(window.clone())?;
        let surface = softbuffer::Surface::new(&context, window.clone())?;
        self.window = Some(window.clone());
        self.surface = Some(surface);
        window.request_redraw();
        Ok(())
    }

    /// Renders and presents one frame. Returns whether the run is over (scripted frames).
    fn draw(&mut self) -> Result<bool, ViewerError> {
        let (Some(window), Some(surface)) = (self.window.clone(), self.surface.as_mut()) else {
            return Ok(false);
        };
        let size = window.inner_size();
        let (Some(nw), Some(nh)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height))
        else {
            // Minimized: nothing to draw.
            return Ok(false);
        };
        let (w, h) = (size.width, size.height);
        self.state.set_viewport(w, h);
        let (rw, rh) = self.state.render_size(w, h);
        let slot = if (rw, rh) == (w, h) {
            &mut self.full
        } else {
            &mut self.reduced
        };
        let samples = self.state.techniques.msaa;
        if slot
            .as_ref()
            .is_none_or(|fb| (fb.width(), fb.height(), fb.samples()) != (rw, rh, samples))
        {
            *slot = Some(Framebuffer::with_samples(rw, rh, samples)?);
        }
        let fb = slot.as_mut().expect("made above");
        let camera = self.state.frame_camera();
        let frame_options = self.state.frame_options();

        let t0 = Instant::now();
        self.renderer.render(fb, &camera, &frame_options)?;
        let t1 = Instant::now();
        framebuffer_pixels(
            fb,
            self.state.techniques.shown,
            self.state.techniques.look(),
            &mut self.pixels,
        );
        if self.state.techniques.probe_volumes {
            crate::overlay::draw_probes(
                &mut self.pixels,
                rw,
                rh,
                camera.view_projection(rw as f32 / rh as f32),
                &self.renderer.scene().probes,
            );
        }
        surface.resize(nw, nh)?;
        let mut buffer = surface.buffer_mut()?;
        blit_scaled(&self.pixels, rw, rh, &mut buffer, w, h);
        if self.options.screenshot.is_some() {
            self.shown.clear();
            self.shown.extend_from_slice(&buffer);
            self.shown_size = (w, h);
        }
        buffer.present()?;
        let t2 = Instant::now();

        let timing = FrameTiming {
            size: (rw, rh),
            render_ms: (t1 - t0).as_secs_f64() * 1e3,
            present_ms: (t2 - t1).as_secs_f64() * 1e3,
        };
        self.report.frames.push(timing);
        let scale = rw as f32 / w as f32;
        window.set_title(&self.state.title(
            &self.options.name,
            Some(timing.render_ms + timing.present_ms),
            scale,
        ));

        let spinning = self.state.frame_done();
        let presented = self.report.frames.len() as u32;
        if self.options.frames.is_some_and(|k| presented >= k) {
            return Ok(true);
        }
        if spinning || self.options.frames.is_some() {
            window.request_redraw();
        }
        Ok(false)
    }

    /// Writes the last presented frame, read back from the window where the platform can.
    fn screenshot(&mut self) -> Result<(), ViewerError> {
        let Some(path) = self.options.screenshot.clone() else {
            return Ok(());
        };
        if self.shown.is_empty() {
            return Ok(());
        }
        let (w, h) = self.shown_size;
        let fail = |message: String| ViewerError::Screenshot {
            path: path.clone(),
            message,
        };
        let fetched = self
            .surface
            .as_mut()
            .and_then(|s| s.fetch().ok())
            .filter(|px| px.len() == (w * h) as usize);
        let (pixels, source) = match fetched {
            // X11 hands back the window's pixels with the unused top byte undefined.
            Some(px) => (
                px.iter().map(|p| p & 0x00ff_ffff).collect::<Vec<u32>>(),
                ScreenshotSource::Window,
            ),
            None => (self.shown.clone(), ScreenshotSource::Presented),
        };
        let img = pixels_to_rgb(&pixels, w, h).ok_or_else(|| fail("size mismatch".into()))?;
        // The format follows the extension, as every output of the command line does.
        let bytes = envmap::io::encode_rgb8(&path, &img).map_err(|e| fail(e.to_string()))?;
        envmap::io::write_file_atomic(&path, &bytes).map_err(|e| fail(e.to_string()))?;
        self.report.screenshot = Some((path, (w, h), source));
        Ok(())
    }

    fn apply(&mut self, event_loop: &ActiveEventLoop, effect: Effect) {
        match effect {
            Effect::None => {}
            Effect::Redraw => self.request_redraw(),
            Effect::Help => say(&help_text()),
            Effect::Quit => event_loop.exit(),
        }
    }
}

impl ApplicationHandler for App<'_, '_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.fail(event_loop, e);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(_) | WindowEvent::ScaleFactorChanged { .. } => {
                self.request_redraw()
            }
            WindowEvent::RedrawRequested => match self.draw() {
                Ok(true) => event_loop.exit(),
                Ok(false) => {}
                Err(e) => self.fail(event_loop, e),
            },
            WindowEvent::KeyboardInput { event, .. } => {
                if event.state != ElementState::Pressed {
                    return;
                }
                if let Some(key) = map_key(&event) {
                    let before = self.state.techniques.clone();
                    let effect = self.state.on_key(key);
                    if self.options.echo_settings && self.state.techniques != before {
                        say(&format!("{}\n", self.state.techniques.describe()));
                    }
                    self.apply(event_loop, effect);
                }
            }
            WindowEvent::ModifiersChanged(m) => self.state.set_shift(m.state().shift_key()),
            WindowEvent::MouseInput { state, button, .. } => {
                let button = match button {
                    MouseButton::Left => Button::Left,
                    MouseButton::Right => Button::Right,
                    MouseButton::Middle => Button::Middle,
                    _ => return,
                };
                let effect = self.state.on_button(button, state == ElementState::Pressed);
                self.apply(event_loop, effect);
            }
            WindowEvent::CursorMoved { position, .. } => {
                let effect = self.state.on_cursor(position.x as f32, position.y as f32);
                self.apply(event_loop, effect);
            }
            WindowEvent::CursorLeft { .. } => self.state.on_cursor_left(),
            WindowEvent::Focused(false) => {
                // A release outside the window may never arrive: end the drag here.
                let effect = self.state.on_button(Button::Left, false);
                self.apply(event_loop, effect);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / PIXELS_PER_LINE) as f32,
                };
                let effect = self.state.on_scroll(steps);
                self.apply(event_loop, effect);
            }
            _ => {}
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        if self.error.is_none()
            && let Err(e) = self.screenshot()
        {
            self.error = Some(e);
        }
        // Drop the surface before the window it draws into.
        self.surface = None;
        self.window = None;
    }
}

/// winit's key as the viewer's [`Key`]: characters as typed (so `?` is shift + `/` on any
/// layout), and the named keys the table binds.
fn map_key(event: &KeyEvent) -> Option<Key> {
    match &event.logical_key {
        WKey::Character(s) => {
            let mut chars = s.chars();
            let c = chars.next()?;
            chars.next().is_none().then_some(Key::Char(c))
        }
        WKey::Named(named) => Some(match named {
            NamedKey::Escape => Key::Escape,
            NamedKey::ArrowLeft => Key::Left,
            NamedKey::ArrowRight => Key::Right,
            NamedKey::ArrowUp => Key::Up,
            NamedKey::ArrowDown => Key::Down,
            NamedKey::PageUp => Key::PageUp,
            NamedKey::PageDown => Key::PageDown,
            NamedKey::Home => Key::Home,
            NamedKey::F1 => Key::F1,
            NamedKey::Space => Key::Char(' '),
            _ => return None,
        }),
        _ => None,
    }
}

/// Prints to the terminal the viewer was started from; a closed or full stdout is no reason to
/// stop exploring (and must not panic), so a failed write is dropped.
fn say(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}
