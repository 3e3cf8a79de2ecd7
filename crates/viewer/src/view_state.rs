//! The viewer as a pure state machine: input goes in as [`Key`]s, button changes, cursor
//! positions and wheel steps, dispatched to the [`Techniques`] and the [`OrbitCamera`]; out
//! come an [`Effect`], the [`render::FrameOptions`] and the [`scene::Camera`] of the next
//! frame. Nothing here touches a window, so all of it is unit-tested.

use render::EnvProjection;
use scene::{Camera, Scene};
use vocab::Vocabulary;

use crate::keys::{Action, KEY_ORBIT_DEGREES, Key, action_for};
use crate::orbit_camera::{ORBIT_RADIANS_PER_PIXEL, OrbitCamera};
use crate::techniques::{EXPOSURE_STEP, Techniques, ior_presets};

/// What the window should do after an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    /// Nothing changed.
    None,
    /// The picture changed: draw a frame.
    Redraw,
    /// Print the key list.
    Help,
    /// Close the window.
    Quit,
}

/// A mouse button.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Button {
    /// The left button: orbit (pan with shift).
    Left,
    /// The right button: pan.
    Right,
    /// The middle button: pan.
    Middle,
}

/// What a drag does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drag {
    /// Orbit around the target.
    Orbit,
    /// Move eye and target together.
    Pan,
}

/// The turntable spin: frame `frame` of `frames` of a full turn from `base`, exactly
/// [`Camera::turntable_frame`] (what `speculum render --turntable` renders).
#[derive(Clone, Debug, PartialEq)]
pub struct Spin {
    /// The camera the turn starts from.
    pub base: Camera,
    /// Frames per full turn.
    pub frames: u32,
    /// The frame shown next.
    pub frame: u32,
}

/// The whole viewer state: techniques, camera, spin and the drag in progress.
#[derive(Clone, Debug)]
pub struct ViewState {
    /// The technique choices.
    pub techniques: Techniques,
    /// The camera controller.
    pub camera: OrbitCamera,
    /// The turntable spin, when on.
    pub spin: Option<Spin>,
    /// Frames per turn when the spin is started with a key.
    pub spin_frames: u32,
    /// Render scale while dragging (1: full resolution).
    pub drag_scale: f32,
    /// Whether [`ViewState::drag_scale`] is used.
    pub reduce_while_dragging: bool,
    drag: Option<Drag>,
    cursor: Option<(f32, f32)>,
    shift: bool,
    viewport: (u32, u32),
}

impl ViewState {
    /// The viewer at the scene's camera and settings, a 120-frame spin, half resolution
    /// while dragging.
    pub fn new(scene: &Scene) -> ViewState {
        ViewState {
            techniques: Techniques::from_scene(scene),
            camera: OrbitCamera::new(scene.camera.clone()),
            spin: None,
            spin_frames: 120,
            drag_scale: 0.5,
            reduce_while_dragging: true,
            drag: None,
            cursor: None,
            shift: false,
            viewport: (1, 1),
        }
    }

    /// The camera of the next frame.
    pub fn frame_camera(&self) -> Camera {
        match &self.spin {
            Some(s) => s.base.turntable_frame(s.frame, s.frames),
            None => self.camera.camera().clone(),
        }
    }

    /// The frame options of the next frame.
    pub fn frame_options(&self) -> render::FrameOptions {
        self.techniques.frame_options()
    }

    /// Starts spinning from the current camera, `frames` frames per turn (at least 1).
    pub fn start_spin(&mut self, frames: u32) {
        self.spin = Some(Spin {
            base: self.camera.camera().clone(),
            frames: frames.max(1),
            frame: 0,
        });
    }

    /// Stops spinning, keeping the camera where the spin had it.
    pub fn stop_spin(&mut self) {
        if self.spin.is_some() {
            let at = self.frame_camera();
            self.spin = None;
            self.camera.set(at);
        }
    }

    /// After a frame was shown: the spin moves on a frame. Returns whether another frame is
    /// wanted (spinning).
    pub fn frame_done(&mut self) -> bool {
        match &mut self.spin {
            Some(s) => {
                s.frame = (s.frame + 1) % s.frames;
                true
            }
            None => false,
        }
    }

    /// The window's inner size, for pan speed and the render size.
    pub fn set_viewport(&mut self, width: u32, height: u32) {
        self.viewport = (width.max(1), height.max(1));
    }

    /// The shift key's state (shift + left drag pans).
    pub fn set_shift(&mut self, down: bool) {
        self.shift = down;
    }

    /// The drag in progress.
    pub fn dragging(&self) -> Option<Drag> {
        self.drag
    }

    /// The fraction of the window's resolution to render the next frame at: reduced while
    /// dragging (so the view follows the mouse), full when idle.
    pub fn render_scale(&self) -> f32 {
        if self.drag.is_some() && self.reduce_while_dragging {
            self.drag_scale.clamp(0.05, 1.0)
        } else {
            1.0
        }
    }

    /// The size to render at for a window `width` x `height`: [`ViewState::render_scale`]
    /// of it, at least 1 x 1.
    pub fn render_size(&self, width: u32, height: u32) -> (u32, u32) {
        let s = self.render_scale();
        if s >= 1.0 {
            return (width, height);
        }
        let scaled = |v: u32| ((v as f32 * s).round() as u32).clamp(1, v.max(1));
        (scaled(width), scaled(height))
    }

    /// A key press.
    pub fn on_key(&mut self, key: Key) -> Effect {
        let Some(action) = action_for(key) else {
            return Effect::None;
        };
        let step = KEY_ORBIT_DEGREES.to_radians();
        let s = &mut self.techniques;
        match action {
            Action::CycleProjection => {
                // From the automatic choice to as loaded, then round every projection.
                s.projection = Some(s.projection.map_or(EnvProjection(None), |p| p.next()));
            }
            Action::ToggleInterp => {
                s.interp = s.interp.next();
            }
            Action::ToggleMirrors => {
                s.mirrors = s.mirrors.next();
            }
            Action::DepthUp => {
                if s.mirror_depth >= scene::settings::MAX_MIRROR_DEPTH {
                    return Effect::None;
                }
                s.mirror_depth += 1;
            }
            Action::DepthDown => {
                if s.mirror_depth == 0 {
                    return Effect::None;
                }
                s.mirror_depth -= 1;
            }
            Action::DepthDigit => {
                let Key::Char(c) = key else {
                    return Effect::None;
                };
                let Some(d) = c.to_digit(10) else {
                    return Effect::None;
                };
                if s.mirror_depth == d {
                    return Effect::None;
                }
                s.mirror_depth = d;
            }
            Action::CycleIor => {
                let presets = ior_presets();
                s.ior = match s.ior {
                    None => presets.first().copied(),
                    Some(p) => {
                        let i = presets.iter().position(|q| q.name == p.name);
                        i.and_then(|i| presets.get(i + 1)).copied()
                    }
                };
            }
            Action::CycleToneMap => s.tone_map = s.tone_map.next(),
            Action::ExposureDown | Action::ExposureUp => {
                let step = if action == Action::ExposureUp {
                    EXPOSURE_STEP
                } else {
                    -EXPOSURE_STEP
                };
                let ev = s.exposure + step;
                // Within `--exposure`'s range (beyond it every pixel is black or white).
                if ev.abs() > scene::settings::MAX_EXPOSURE {
                    return Effect::None;
                }
                s.exposure = ev;
            }
            Action::CycleBuffer => s.shown = s.shown.next(),
            Action::ToggleProbeVolumes => s.probe_volumes = !s.probe_volumes,
            Action::CycleMsaa => {
                use vocab::Vocabulary;
                let all = raster::SampleCount::ALL;
                let at = all.iter().position(|&n| n == s.msaa).unwrap_or(0);
                s.msaa = all[(at + 1) % all.len()];
            }
            Action::ToggleShadows => s.shadows = !s.shadows,
            Action::ResetCamera => {
                self.spin = None;
                self.camera.reset();
            }
            Action::OrbitLeft => self.move_camera(|c| c.orbit(-step, 0.0)),
            Action::OrbitRight => self.move_camera(|c| c.orbit(step, 0.0)),
            Action::OrbitUp => self.move_camera(|c| c.orbit(0.0, step)),
            Action::OrbitDown => self.move_camera(|c| c.orbit(0.0, -step)),
            Action::ZoomIn => self.move_camera(|c| c.zoom(1.0)),
            Action::ZoomOut => self.move_camera(|c| c.zoom(-1.0)),
            Action::ToggleSpin => {
                if self.spin.is_some() {
                    self.stop_spin();
                } else {
                    self.start_spin(self.spin_frames);
                }
            }
            Action::ToggleDragScale => {
                self.reduce_while_dragging = !self.reduce_while_dragging;
                // Nothing to redraw: it shows at the next drag.
                return Effect::None;
            }
            Action::Help => return Effect::Help,
            Action::Quit => return Effect::Quit,
        }
        Effect::Redraw
    }

    /// Moving the camera by hand stops the spin where it is first.
    fn move_camera(&mut self, f: impl FnOnce(&mut OrbitCamera)) {
        self.stop_spin();
        f(&mut self.camera);
    }

    /// A mouse button pressed or released. Releasing the button of a drag redraws at full
    /// resolution if the drag drew at reduced resolution.
    pub fn on_button(&mut self, button: Button, pressed: bool) -> Effect {
        if pressed {
            if self.drag.is_none() {
                self.drag = Some(match button {
                    Button::Left if !self.shift => Drag::Orbit,
                    _ => Drag::Pan,
                });
            }
            Effect::None
        } else if self.drag.take().is_some() && self.reduce_while_dragging {
            Effect::Redraw
        } else {
            Effect::None
        }
    }

    /// The cursor moved to `(x, y)` window pixels: drags by the difference from the last
    /// position.
    pub fn on_cursor(&mut self, x: f32, y: f32) -> Effect {
        let last = self.cursor.replace((x, y));
        match (self.drag, last) {
            (Some(drag), Some((lx, ly))) => self.on_drag(drag, x - lx, y - ly),
            _ => Effect::None,
        }
    }

    /// The cursor left the window: the next position starts afresh.
    pub fn on_cursor_left(&mut self) {
        self.cursor = None;
    }

    /// A drag by `(dx, dy)` pixels (x right, y down). Orbit: the scene turns with the
    /// mouse (dragging right turns the eye left, dragging down raises it). Pan: the scene
    /// follows the cursor.
    pub fn on_drag(&mut self, drag: Drag, dx: f32, dy: f32) -> Effect {
        if (dx == 0.0 && dy == 0.0) || !dx.is_finite() || !dy.is_finite() {
            return Effect::None;
        }
        let h = self.viewport.1 as f32;
        match drag {
            Drag::Orbit => self.move_camera(|c| {
                c.orbit(-dx * ORBIT_RADIANS_PER_PIXEL, dy * ORBIT_RADIANS_PER_PIXEL)
            }),
            Drag::Pan => self.move_camera(|c| c.pan(dx, dy, h)),
        }
        Effect::Redraw
    }

    /// The wheel turned by `steps` lines (positive: away from the user, zoom in).
    pub fn on_scroll(&mut self, steps: f32) -> Effect {
        if steps == 0.0 || !steps.is_finite() {
            return Effect::None;
        }
        let before = self.frame_camera();
        self.move_camera(|c| c.zoom(steps));
        if self.frame_camera() == before {
            Effect::None
        } else {
            Effect::Redraw
        }
    }

    /// The title bar: `speculum — NAME — 23.4 ms — SETTINGS`, with the reduced resolution
    /// and the spin when they apply.
    pub fn title(&self, name: &str, frame_ms: Option<f64>, render_scale: f32) -> String {
        let mut t = format!("speculum — {name}");
        if let Some(ms) = frame_ms {
            t.push_str(&format!(" — {ms:.1} ms"));
        }
        t.push_str(" — ");
        t.push_str(&self.techniques.describe());
        if render_scale < 1.0 {
            t.push_str(&format!(" — {:.0} % resolution", render_scale * 100.0));
        }
        if let Some(s) = &self.spin {
            t.push_str(&format!(" — spinning {}/{}", s.frame, s.frames));
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use envmap::Projection;
    use glam::Vec3;
    use scene::{EnvmapInterp, MirrorAlgorithm};

    use super::*;
    use crate::orbit_camera::MAX_ELEVATION_DEGREES;
    use crate::techniques::Shown;

    fn scene() -> Scene {
        scene::default_scene()
    }

    fn state() -> ViewState {
        let mut s = ViewState::new(&scene());
        s.set_viewport(640, 480);
        s
    }

    const EPS: f32 = 1e-4;

    fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
        (a - b).abs().max_element() <= eps
    }

    #[test]
    fn starts_at_the_scene_camera_and_settings() {
        let sc = scene();
        let s = ViewState::new(&sc);
        assert_eq!(s.frame_camera(), sc.camera);
        let o = s.frame_options();
        assert_eq!(o.projection, None);
        assert_eq!(o.mirrors, Some(sc.settings.mirrors));
        assert_eq!(o.mirror_depth, Some(sc.settings.mirror_depth));
        assert_eq!(o.envmap_interp, Some(sc.settings.envmap_interp));
        assert_eq!(o.ior, None);
        assert_eq!(s.techniques.shown, Shown::Color);
    }

    #[test]
    fn p_cycles_every_projection_and_wraps() {
        let mut s = state();
        assert_eq!(s.techniques.projection, None, "starts automatic");
        let mut seen = vec![];
        let all: Vec<Option<EnvProjection>> = <EnvProjection as Vocabulary>::ALL
            .iter()
            .map(|&p| Some(p))
            .collect();
        assert_eq!(all.len(), 6, "as loaded and five projections");
        for _ in 0..all.len() {
            assert_eq!(s.on_key(Key::Char('p')), Effect::Redraw);
            seen.push(s.techniques.projection);
        }
        assert_eq!(&seen[..], &all[..]);
        s.on_key(Key::Char('p'));
        assert_eq!(s.techniques.projection, all[0], "wraps back to as loaded");
        s.on_key(Key::Char('p'));
        assert_eq!(
            s.frame_options().projection,
            Some(EnvProjection(Some(Projection::Cube)))
        );
    }

    #[test]
    fn o_cycles_the_tone_mappers_and_brackets_step_the_exposure() {
        let mut s = state();
        // The default scene has pbr materials: its default is pbr-neutral, the last.
        assert_eq!(s.techniques.tone_map, tonemap::ToneMap::PbrNeutral);
        let mut seen = vec![];
        for _ in 0..<tonemap::ToneMap as Vocabulary>::ALL.len() {
            assert_eq!(s.on_key(Key::Char('o')), Effect::Redraw);
            seen.push(s.techniques.tone_map);
        }
        let want = <tonemap::ToneMap as Vocabulary>::ALL.to_vec();
        assert_eq!(
            seen, want,
            "every operator once from none, back to pbr-neutral"
        );
        assert_eq!(s.techniques.exposure, 0.0);
        s.on_key(Key::Char(']'));
        s.on_key(Key::Char(']'));
        assert_eq!(s.techniques.look().exposure, 1.0);
        s.on_key(Key::Char('['));
        assert_eq!(s.techniques.exposure, 0.5);
        assert!(
            s.title("x", None, 1.0)
                .contains("tone map pbr-neutral +0.5 EV")
        );
        // Not beyond --exposure's range.
        s.techniques.exposure = 64.0;
        assert_eq!(s.on_key(Key::Char('}')), Effect::None);
        assert_eq!(s.techniques.exposure, 64.0);
    }

    #[test]
    fn s_toggles_shadows() {
        let mut s = state();
        let before = s.frame_options().shadows;
        assert_eq!(s.on_key(Key::Char('s')), Effect::Redraw);
        assert_eq!(s.frame_options().shadows, before.map(|b| !b));
        s.on_key(Key::Char('S'));
        assert_eq!(s.frame_options().shadows, before);
    }

    #[test]
    fn i_and_m_toggle() {
        let mut s = state();
        assert_eq!(s.on_key(Key::Char('i')), Effect::Redraw);
        assert_eq!(s.frame_options().envmap_interp, Some(EnvmapInterp::Vertex));
        s.on_key(Key::Char('I'));
        assert_eq!(s.frame_options().envmap_interp, Some(EnvmapInterp::Pixel));
        s.on_key(Key::Char('m'));
        assert_eq!(
            s.frame_options().mirrors,
            Some(MirrorAlgorithm::ReflectFirst)
        );
        s.on_key(Key::Char('m'));
        assert_eq!(s.frame_options().mirrors, Some(MirrorAlgorithm::Stencil));
    }

    #[test]
    fn mirror_depth_steps_clamps_and_takes_digits() {
        let mut s = state();
        assert_eq!(s.techniques.mirror_depth, 3);
        assert_eq!(s.on_key(Key::Char('+')), Effect::Redraw);
        s.on_key(Key::Char('='));
        assert_eq!(s.techniques.mirror_depth, 5);
        s.on_key(Key::Char('0'));
        assert_eq!(s.techniques.mirror_depth, 0);
        assert_eq!(s.on_key(Key::Char('-')), Effect::None, "no depth below 0");
        assert_eq!(s.techniques.mirror_depth, 0);
        assert_eq!(s.on_key(Key::Char('0')), Effect::None, "unchanged");
        s.on_key(Key::Char('8'));
        assert_eq!(s.frame_options().mirror_depth, Some(8));
        for _ in 0..300 {
            s.on_key(Key::Char('+'));
        }
        assert_eq!(s.techniques.mirror_depth, 255, "the 8-bit stencil's limit");
        assert_eq!(s.on_key(Key::Char('+')), Effect::None);
    }

    #[test]
    fn n_cycles_the_ior_presets_then_back_to_the_scenes() {
        let mut s = state();
        let mut names = vec![];
        for _ in 0..6 {
            s.on_key(Key::Char('n'));
            names.push(s.techniques.ior.map(|p| p.name));
        }
        assert_eq!(
            names,
            [
                Some("vacuum"),
                Some("air"),
                Some("water"),
                Some("glass"),
                Some("diamond"),
                None
            ]
        );
        s.on_key(Key::Char('n'));
        s.on_key(Key::Char('n'));
        s.on_key(Key::Char('n'));
        assert_eq!(s.frame_options().ior, Some(scene::Ior::Scalar(1.3333)));
    }

    #[test]
    fn b_cycles_the_buffer_shown() {
        let mut s = state();
        let mut shown = vec![];
        for _ in 0..3 {
            s.on_key(Key::Char('b'));
            shown.push(s.techniques.shown);
        }
        assert_eq!(shown, [Shown::Depth, Shown::Stencil, Shown::Color]);
    }

    #[test]
    fn help_quit_and_unknown_keys() {
        let mut s = state();
        assert_eq!(s.on_key(Key::Char('?')), Effect::Help);
        assert_eq!(s.on_key(Key::F1), Effect::Help);
        assert_eq!(s.on_key(Key::Escape), Effect::Quit);
        assert_eq!(s.on_key(Key::Char('q')), Effect::Quit);
        assert_eq!(s.on_key(Key::Char('z')), Effect::None);
    }

    #[test]
    fn title_lists_the_settings() {
        let mut s = state();
        assert!(s.title("default scene", None, 1.0).contains(" auto, "));
        // From the automatic choice to as loaded, then cube.
        s.on_key(Key::Char('p'));
        s.on_key(Key::Char('p'));
        for _ in 0..4 {
            s.on_key(Key::Char('n'));
        }
        assert_eq!(
            s.title("default scene", Some(23.44), 1.0),
            "speculum — default scene — 23.4 ms — cube, per-pixel, stencil depth 3, IOR glass, tone map pbr-neutral, colour, shadows"
        );
        // The default scene casts shadows; `s` turns them off, and the title says so.
        s.on_key(Key::Char('s'));
        assert!(!s.title("x", None, 1.0).contains("shadows"));
        s.on_key(Key::Char('b'));
        s.on_key(Key::Char('m'));
        s.on_key(Key::Char('i'));
        assert!(s.title("x", None, 0.5).ends_with(
            "per-vertex, reflect-first depth 3, IOR glass, tone map pbr-neutral, depth — 50 % resolution"
        ));
    }

    #[test]
    fn left_drag_orbits_about_the_target_keeping_distance() {
        let mut s = state();
        let c0 = s.frame_camera();
        let d0 = (c0.eye - c0.target).length();
        s.on_button(Button::Left, true);
        s.on_cursor(100.0, 100.0);
        assert_eq!(s.on_cursor(150.0, 100.0), Effect::Redraw);
        let c1 = s.frame_camera();
        assert_eq!(c1.target, c0.target);
        assert!(((c1.eye - c1.target).length() - d0).abs() < EPS);
        // Dragging right by 50 px turns the eye by -0.5 rad about up: the same as orbit.
        assert!(close(c1.eye, c0.orbit(-0.5).eye, EPS), "{:?}", c1.eye);
        // Height above the target unchanged by a horizontal drag.
        assert!((c1.eye.y - c0.eye.y).abs() < EPS);
    }

    #[test]
    fn vertical_drag_changes_elevation_and_clamps_short_of_the_pole() {
        let mut s = state();
        let e0 = s.camera.elevation();
        s.on_drag(Drag::Orbit, 0.0, 20.0);
        assert!(
            (s.camera.elevation() - (e0 + 0.2)).abs() < EPS,
            "down raises the eye"
        );
        s.on_drag(Drag::Orbit, 0.0, 10_000.0);
        let max = MAX_ELEVATION_DEGREES.to_radians();
        assert!((s.camera.elevation() - max).abs() < EPS);
        s.on_drag(Drag::Orbit, 0.0, -30_000.0);
        assert!((s.camera.elevation() + max).abs() < EPS);
        let c = s.frame_camera();
        let d0 = {
            let h = s.camera.home();
            (h.eye - h.target).length()
        };
        assert!(((c.eye - c.target).length() - d0).abs() < 1e-3);
    }

    #[test]
    fn right_and_shift_drag_pan_eye_and_target_together() {
        for shift in [false, true] {
            let mut s = state();
            let c0 = s.frame_camera();
            s.set_shift(shift);
            let button = if shift { Button::Left } else { Button::Right };
            s.on_button(button, true);
            assert_eq!(s.dragging(), Some(Drag::Pan));
            s.on_cursor(0.0, 0.0);
            s.on_cursor(64.0, 0.0);
            let c1 = s.frame_camera();
            let moved = c1.eye - c0.eye;
            assert!(close(moved, c1.target - c0.target, EPS));
            // Dragging right moves the camera left (−x for this camera) by the width of 64
            // pixels at the target's distance.
            let d = (c0.eye - c0.target).length();
            let per_px = 2.0 * d * (c0.fov_y_degrees.to_radians() / 2.0).tan() / 480.0;
            assert!(
                close(moved, Vec3::new(-64.0 * per_px, 0.0, 0.0), 1e-4),
                "{moved:?}"
            );
        }
    }

    #[test]
    fn wheel_zooms_toward_the_target_and_clamps() {
        let mut s = state();
        let c0 = s.frame_camera();
        let d0 = (c0.eye - c0.target).length();
        assert_eq!(s.on_scroll(1.0), Effect::Redraw);
        let c1 = s.frame_camera();
        assert!(((c1.eye - c1.target).length() - d0 * 0.9).abs() < EPS);
        assert!(close(c1.forward(), c0.forward(), EPS), "same view line");
        let (lo, hi) = s.camera.distance_range();
        s.on_scroll(1000.0);
        assert!((s.camera.distance() - lo).abs() < EPS);
        assert_eq!(s.on_scroll(1.0), Effect::None, "already at the limit");
        s.on_scroll(-1000.0);
        assert!((s.camera.distance() - hi).abs() < 1e-2);
        assert!(lo > c0.near, "never through the near plane");
        assert_eq!(s.on_scroll(f32::NAN), Effect::None);
    }

    #[test]
    fn reset_returns_exactly_to_the_scene_camera() {
        let mut s = state();
        s.on_drag(Drag::Orbit, 33.0, -12.0);
        s.on_drag(Drag::Pan, 5.0, 7.0);
        s.on_scroll(3.0);
        assert_ne!(s.frame_camera(), scene().camera);
        assert_eq!(s.on_key(Key::Char('r')), Effect::Redraw);
        assert_eq!(s.frame_camera(), scene().camera);
    }

    #[test]
    fn arrow_keys_orbit_by_fifteen_degrees() {
        let mut s = state();
        let c0 = s.frame_camera();
        s.on_key(Key::Right);
        assert!(close(
            s.frame_camera().eye,
            c0.orbit(15f32.to_radians()).eye,
            EPS
        ));
        s.on_key(Key::Left);
        s.on_key(Key::Left);
        assert!(close(
            s.frame_camera().eye,
            c0.orbit(-15f32.to_radians()).eye,
            EPS
        ));
        let e = s.camera.elevation();
        s.on_key(Key::Up);
        assert!((s.camera.elevation() - e - 15f32.to_radians()).abs() < EPS);
        let d = s.camera.distance();
        s.on_key(Key::PageUp);
        assert!((s.camera.distance() - 0.9 * d).abs() < EPS);
    }

    #[test]
    fn spin_follows_the_turntable_frames_and_freezes_on_input() {
        let mut s = state();
        let c0 = s.frame_camera();
        s.start_spin(8);
        for i in 0..10 {
            assert_eq!(s.frame_camera(), c0.turntable_frame(i % 8, 8));
            assert!(s.frame_done());
        }
        // Frame 2 now; a key press freezes it there and applies.
        let at = s.frame_camera();
        assert_eq!(at, c0.turntable_frame(2, 8));
        s.on_key(Key::PageUp);
        assert!(s.spin.is_none());
        assert!(!s.frame_done());
        let c = s.frame_camera();
        assert!(close(c.forward(), at.forward(), EPS));
        // t toggles it.
        s.on_key(Key::Char('t'));
        assert!(s.spin.is_some());
        s.on_key(Key::Char(' '));
        assert!(s.spin.is_none());
    }

    #[test]
    fn reduced_resolution_only_while_dragging() {
        let mut s = state();
        assert_eq!(s.render_size(1280, 720), (1280, 720));
        s.on_button(Button::Left, true);
        assert_eq!(s.render_size(1280, 720), (640, 360));
        assert_eq!(s.render_size(1, 1), (1, 1));
        // A second button during the drag changes nothing; the release redraws at full size.
        s.on_button(Button::Right, true);
        assert_eq!(s.dragging(), Some(Drag::Orbit));
        assert_eq!(s.on_button(Button::Left, false), Effect::Redraw);
        assert_eq!(s.render_size(1280, 720), (1280, 720));
        assert_eq!(s.on_button(Button::Right, false), Effect::None);
        // l turns reduction off.
        assert_eq!(s.on_key(Key::Char('l')), Effect::None);
        s.on_button(Button::Left, true);
        assert_eq!(s.render_size(1280, 720), (1280, 720));
        assert_eq!(s.on_button(Button::Left, false), Effect::None);
    }

    #[test]
    fn cursor_without_a_drag_moves_nothing() {
        let mut s = state();
        let c0 = s.frame_camera();
        assert_eq!(s.on_cursor(10.0, 10.0), Effect::None);
        assert_eq!(s.on_cursor(200.0, 50.0), Effect::None);
        s.on_button(Button::Left, true);
        s.on_cursor_left();
        // The first position after re-entering starts afresh instead of jumping.
        assert_eq!(s.on_cursor(400.0, 400.0), Effect::None);
        assert_eq!(s.frame_camera(), c0);
    }
}
