//! `viewer`: a window onto a scene, drawn live by the software rasterizer, to explore
//! reflections by moving around.
//!
//! - [`view_state`]: the viewer as a pure state machine (keys, drags and wheel steps in;
//!   [`Effect`]s, frame options and cameras out), tested without a window, dispatching to
//!   [`techniques`] (what the keys switch) and [`orbit_camera`] (orbit, pan, zoom).
//! - [`keys`]: the key table, read both by the dispatcher and by the `?` help.
//! - [`present`]: framebuffer to window pixels (sRGB colour, depth, stencil) and back.
//! - `window`: winit + softbuffer, the only code that touches a window; [`run`] opens it.

pub mod keys;
pub mod orbit_camera;
pub mod overlay;
pub mod present;
pub mod techniques;
pub mod view_state;
mod window;

use std::path::PathBuf;

pub use keys::{Action, Key, help_text};
pub use orbit_camera::OrbitCamera;
pub use techniques::{IorPreset, Shown, Techniques};
pub use view_state::{Button, Drag, Effect, ViewState};

/// What can go wrong in the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// Neither an X11 nor a Wayland display is set.
    #[error("no display: set DISPLAY (X11) or WAYLAND_DISPLAY, or run under xvfb-run")]
    NoDisplay,
    /// The windowing system could not be reached.
    #[error("cannot open the windowing system: is DISPLAY right? (or run under xvfb-run)")]
    EventLoop(#[from] winit::error::EventLoopError),
    /// The window could not be made.
    #[error("cannot create the window")]
    Window(#[from] winit::error::OsError),
    /// softbuffer could not draw into the window.
    #[error("cannot draw into the window: {0}")]
    Surface(String),
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] render::RenderError),
    /// A framebuffer of the window's size could not be made.
    #[error(transparent)]
    Raster(#[from] raster::RasterError),
    /// The screenshot could not be written.
    #[error("{path}: cannot write the screenshot: {message}")]
    Screenshot {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// An option is out of range.
    #[error("{0}")]
    Options(String),
}

impl From<softbuffer::SoftBufferError> for ViewerError {
    fn from(e: softbuffer::SoftBufferError) -> Self {
        ViewerError::Surface(e.to_string())
    }
}

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The scene's name, for the title bar.
    pub name: String,
    /// The window's inner size in pixels (the window manager may change it).
    pub size: (u32, u32),
    /// The techniques to start with (`None`: the scene's settings).
    pub techniques: Option<Techniques>,
    /// Render scale while dragging, in (0, 1] (1: always full resolution).
    pub drag_scale: f32,
    /// Frames per turn of the turntable spin (`t`).
    pub spin_frames: u32,
    /// Start spinning.
    pub spin: bool,
    /// Close by itself after presenting this many frames.
    pub frames: Option<u32>,
    /// Write the last presented frame here when the viewer closes (format from the
    /// extension, as `envmap::io::encode_rgb8` writes it).
    pub screenshot: Option<PathBuf>,
    /// Print the settings to stdout when a key changes them (for window managers that show
    /// no title).
    pub echo_settings: bool,
    /// Where the image-based lighting of `pbr` materials is cached.
    pub ibl_cache: scene::ibl_cache::IblCache,
}

impl Default for ViewerOptions {
    fn default() -> Self {
        ViewerOptions {
            name: "scene".into(),
            size: (1280, 720),
            techniques: None,
            drag_scale: 0.5,
            spin_frames: 120,
            spin: false,
            frames: None,
            screenshot: None,
            echo_settings: true,
            ibl_cache: scene::ibl_cache::IblCache::disabled(),
        }
    }
}

/// Where a screenshot's pixels came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScreenshotSource {
    /// Read back from the window (X11): what the display really shows.
    Window,
    /// The pixels handed to the window (where the platform cannot read a window back).
    Presented,
}

/// Frame times of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTiming {
    /// Render size (reduced while dragging).
    pub size: (u32, u32),
    /// Rasterizing, milliseconds.
    pub render_ms: f64,
    /// Encoding, scaling and handing to the window, milliseconds.
    pub present_ms: f64,
}

/// What a viewer session did.
#[derive(Clone, Debug, Default)]
pub struct ViewerReport {
    /// Every frame presented, in order.
    pub frames: Vec<FrameTiming>,
    /// The screenshot written: file, size, source.
    pub screenshot: Option<(PathBuf, (u32, u32), ScreenshotSource)>,
}

impl ViewerReport {
    /// Median render and present milliseconds of the frames at `size` (`None` if none).
    pub fn median_at(&self, size: (u32, u32)) -> Option<(f64, f64)> {
        let mut r: Vec<f64> = Vec::new();
        let mut p: Vec<f64> = Vec::new();
        for f in self.frames.iter().filter(|f| f.size == size) {
            r.push(f.render_ms);
            p.push(f.present_ms);
        }
        Some((median(&mut r)?, median(&mut p)?))
    }

    /// The render sizes seen, in order of first appearance.
    pub fn sizes(&self) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = Vec::new();
        for f in &self.frames {
            if !out.contains(&f.size) {
                out.push(f.size);
            }
        }
        out
    }
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Fails with [`ViewerError::NoDisplay`] where a Unix desktop has neither an X11 nor a
/// Wayland display to open a window on (checked before any windowing code runs, so the
/// user gets a sentence, not a backend's panic).
pub fn check_display() -> Result<(), ViewerError> {
    #[cfg(all(
        unix,
        not(any(target_os = "macos", target_os = "ios", target_os = "android"))
    ))]
    {
        let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
        if !set("DISPLAY") && !set("WAYLAND_DISPLAY") && !set("WAYLAND_SOCKET") {
            return Err(ViewerError::NoDisplay);
        }
    }
    Ok(())
}

/// Opens a window on `scene` and runs until it is closed (or, with
/// [`ViewerOptions::frames`], until that many frames were presented). Must be called on the
/// main thread.
pub fn run(scene: &scene::Scene, options: &ViewerOptions) -> Result<ViewerReport, ViewerError> {
    if !(options.drag_scale > 0.0 && options.drag_scale <= 1.0) {
        return Err(ViewerError::Options(format!(
            "the drag scale must be in (0, 1], got {}",
            options.drag_scale
        )));
    }
    if options.frames == Some(0) {
        return Err(ViewerError::Options(
            "--frame-count must be at least 1".into(),
        ));
    }
    raster::check_size(options.size.0, options.size.1)?;
    check_display()?;
    let renderer = render::Renderer::new(scene)?;
    // Made before the window opens (it may take seconds): from the cache when it is there.
    renderer
        .environment()
        .ibl(&options.ibl_cache)
        .map_err(render::RenderError::from)?;
    let mut state = ViewState::new(scene);
    if let Some(s) = &options.techniques {
        state.techniques = s.clone();
    }
    state.drag_scale = options.drag_scale;
    state.spin_frames = options.spin_frames.max(1);
    if options.spin {
        state.start_spin(state.spin_frames);
    }
    window::run(renderer, state, options)
}
