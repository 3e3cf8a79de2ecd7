//! The key table: every key the viewer knows, what it does and its line of help. The
//! dispatcher ([`action_for`]) and the `?` help text ([`help_text`]) both read [`BINDINGS`],
//! so the help can never disagree with what the keys do.

/// A key as the viewer sees it, independent of the windowing library so that the state
/// machine can be driven (and tested) without a window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    /// A key that types a character, as typed (shift applied: `?`, `+`). Letters match
    /// either case, so caps lock changes nothing.
    Char(char),
    /// Escape.
    Escape,
    /// The left arrow.
    Left,
    /// The right arrow.
    Right,
    /// The up arrow.
    Up,
    /// The down arrow.
    Down,
    /// Page up.
    PageUp,
    /// Page down.
    PageDown,
    /// Home.
    Home,
    /// F1.
    F1,
}

/// What a key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Next env-map projection (from the default to as loaded, then each of the envmap
    /// crate's projections).
    CycleProjection,
    /// Env-map coordinates per pixel / per vertex.
    ToggleInterp,
    /// Mirror algorithm stencil / reflect-first.
    ToggleMirrors,
    /// Mirror depth + 1 (at most 255).
    DepthUp,
    /// Mirror depth − 1 (at least 0).
    DepthDown,
    /// Mirror depth set to the digit typed.
    DepthDigit,
    /// Next IOR preset (the scene's own, then the seed's named indices).
    CycleIor,
    /// Next tone mapper (in the order `--tonemap` lists them).
    CycleToneMap,
    /// Exposure − [`crate::techniques::EXPOSURE_STEP`] stops.
    ExposureDown,
    /// Exposure + [`crate::techniques::EXPOSURE_STEP`] stops.
    ExposureUp,
    /// Show colour, depth or stencil.
    CycleBuffer,
    /// Next multisample count: 1, 2, 4, 8, then 1 again.
    CycleMsaa,
    /// Shadow maps on / off.
    ToggleShadows,
    /// Show / hide the reflection probes' volumes.
    ToggleProbeVolumes,
    /// Back to the scene's camera.
    ResetCamera,
    /// Orbit the eye left by [`KEY_ORBIT_DEGREES`].
    OrbitLeft,
    /// Orbit the eye right.
    OrbitRight,
    /// Raise the eye.
    OrbitUp,
    /// Lower the eye.
    OrbitDown,
    /// Move the eye toward the target.
    ZoomIn,
    /// Move the eye away from the target.
    ZoomOut,
    /// Start / stop the turntable spin.
    ToggleSpin,
    /// Reduced resolution while dragging on / off.
    ToggleDragScale,
    /// Print the key list.
    Help,
    /// Close the window.
    Quit,
}

/// How far one arrow-key press orbits, in degrees.
pub const KEY_ORBIT_DEGREES: f32 = 15.0;

/// One line of the key table.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    /// The keys that do it.
    pub keys: &'static [Key],
    /// How the help names those keys.
    pub label: &'static str,
    /// What they do.
    pub action: Action,
    /// The help line.
    pub help: &'static str,
}

const fn bind(
    keys: &'static [Key],
    label: &'static str,
    action: Action,
    help: &'static str,
) -> Binding {
    Binding {
        keys,
        label,
        action,
        help,
    }
}

use Key::Char as C;

/// Every key binding, in the order the help lists them.
pub const BINDINGS: &[Binding] = &[
    bind(
        &[C('p')],
        "p",
        Action::CycleProjection,
        "env-map projection: from the default (auto) to as-loaded, then each projection `--projection` takes",
    ),
    bind(
        &[C('i')],
        "i",
        Action::ToggleInterp,
        "env-map coordinates per pixel / per vertex",
    ),
    bind(
        &[C('m')],
        "m",
        Action::ToggleMirrors,
        "mirror algorithm: stencil / reflect-first",
    ),
    bind(
        &[C('+'), C('=')],
        "+ =",
        Action::DepthUp,
        "mirror depth + 1 (at most 255)",
    ),
    bind(
        &[C('-'), C('_')],
        "- _",
        Action::DepthDown,
        "mirror depth - 1",
    ),
    bind(
        &[
            C('0'),
            C('1'),
            C('2'),
            C('3'),
            C('4'),
            C('5'),
            C('6'),
            C('7'),
            C('8'),
            C('9'),
        ],
        "0 .. 9",
        Action::DepthDigit,
        "mirror depth 0 .. 9",
    ),
    bind(
        &[C('n')],
        "n",
        Action::CycleIor,
        "index of refraction of glass: the scene's, vacuum, air, water, glass, diamond",
    ),
    bind(
        &[C('o')],
        "o",
        Action::CycleToneMap,
        "tone mapper: the next of those `--tonemap` takes, in its order",
    ),
    bind(
        &[C('['), C('{')],
        "[ {",
        Action::ExposureDown,
        "exposure - 0.5 EV",
    ),
    bind(
        &[C(']'), C('}')],
        "] }",
        Action::ExposureUp,
        "exposure + 0.5 EV",
    ),
    bind(
        &[C('b')],
        "b",
        Action::CycleBuffer,
        "buffer shown: colour, depth, stencil (sample 0 of each pixel when multisampled)",
    ),
    bind(
        &[C('a')],
        "a",
        Action::CycleMsaa,
        "antialiasing: 1 (off), 2, 4, 8 samples per pixel (MSAA)",
    ),
    bind(
        &[C('s')],
        "s",
        Action::ToggleShadows,
        "shadows (shadow maps) on / off",
    ),
    bind(
        &[C('v')],
        "v",
        Action::ToggleProbeVolumes,
        "reflection probes' volumes shown / hidden: proxy cyan, influence yellow, capture point white",
    ),
    bind(
        &[C('r'), Key::Home],
        "r Home",
        Action::ResetCamera,
        "reset the camera to the scene's",
    ),
    bind(
        &[Key::Left],
        "Left",
        Action::OrbitLeft,
        "orbit the eye 15 degrees left",
    ),
    bind(
        &[Key::Right],
        "Right",
        Action::OrbitRight,
        "orbit the eye 15 degrees right",
    ),
    bind(
        &[Key::Up],
        "Up",
        Action::OrbitUp,
        "raise the eye 15 degrees",
    ),
    bind(
        &[Key::Down],
        "Down",
        Action::OrbitDown,
        "lower the eye 15 degrees",
    ),
    bind(
        &[Key::PageUp],
        "PageUp",
        Action::ZoomIn,
        "move the eye toward the target",
    ),
    bind(
        &[Key::PageDown],
        "PageDown",
        Action::ZoomOut,
        "move the eye away from the target",
    ),
    bind(
        &[C('t'), C(' ')],
        "t Space",
        Action::ToggleSpin,
        "start / stop the turntable spin",
    ),
    bind(
        &[C('l')],
        "l",
        Action::ToggleDragScale,
        "reduced resolution while dragging on / off",
    ),
    bind(
        &[C('?'), C('h'), Key::F1],
        "? h F1",
        Action::Help,
        "print this list",
    ),
    bind(&[C('q'), Key::Escape], "q Esc", Action::Quit, "quit"),
];

/// The mouse, for the help (the state machine implements it: [`crate::ViewState::on_drag`],
/// [`crate::ViewState::on_scroll`]).
pub const MOUSE_HELP: &[(&str, &str)] = &[
    ("left drag", "orbit around the target"),
    ("right / middle / shift+left drag", "pan"),
    ("wheel", "zoom: move the eye toward / away from the target"),
];

/// The action bound to `key`, if any (letters of either case).
pub fn action_for(key: Key) -> Option<Action> {
    let key = match key {
        Key::Char(c) => Key::Char(c.to_ascii_lowercase()),
        other => other,
    };
    BINDINGS
        .iter()
        .find(|b| b.keys.contains(&key))
        .map(|b| b.action)
}

/// The key and mouse list that `?` prints.
pub fn help_text() -> String {
    let keys = BINDINGS.iter().map(|b| b.label.len()).max().unwrap_or(0);
    let mouse = MOUSE_HELP.iter().map(|(m, _)| m.len()).max().unwrap_or(0);
    let mut s = String::from("speculum view: keys\n");
    for b in BINDINGS {
        s.push_str(&format!("  {:keys$}  {}\n", b.label, b.help));
    }
    s.push_str("mouse\n");
    for (m, what) in MOUSE_HELP {
        s.push_str(&format!("  {m:mouse$}  {what}\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn no_key_is_bound_twice() {
        let mut seen = HashSet::new();
        for b in BINDINGS {
            for k in b.keys {
                assert!(seen.insert(*k), "{k:?} is bound twice");
            }
        }
    }

    #[test]
    fn every_action_has_a_key_and_a_help_line() {
        let actions = [
            Action::CycleProjection,
            Action::ToggleInterp,
            Action::ToggleMirrors,
            Action::DepthUp,
            Action::DepthDown,
            Action::DepthDigit,
            Action::CycleIor,
            Action::CycleToneMap,
            Action::ExposureDown,
            Action::ExposureUp,
            Action::CycleBuffer,
            Action::ResetCamera,
            Action::OrbitLeft,
            Action::OrbitRight,
            Action::OrbitUp,
            Action::OrbitDown,
            Action::ZoomIn,
            Action::ZoomOut,
            Action::ToggleSpin,
            Action::ToggleDragScale,
            Action::Help,
            Action::Quit,
        ];
        let help = help_text();
        for a in actions {
            let b = BINDINGS
                .iter()
                .find(|b| b.action == a)
                .unwrap_or_else(|| panic!("{a:?} has no key"));
            assert!(!b.keys.is_empty());
            assert!(help.contains(b.help), "{a:?} missing from the help");
        }
    }

    #[test]
    fn letters_match_either_case_and_symbols_exactly() {
        assert_eq!(action_for(Key::Char('P')), Some(Action::CycleProjection));
        assert_eq!(action_for(Key::Char('p')), Some(Action::CycleProjection));
        assert_eq!(action_for(Key::Char('?')), Some(Action::Help));
        assert_eq!(action_for(Key::Char('/')), None);
        assert_eq!(action_for(Key::Escape), Some(Action::Quit));
        assert_eq!(action_for(Key::Char('z')), None);
    }

    #[test]
    fn help_labels_name_their_keys() {
        // Each label mentions each of its keys (digits as the range "0 .. 9").
        for b in BINDINGS.iter().filter(|b| b.action != Action::DepthDigit) {
            for k in b.keys {
                let name = match k {
                    Key::Char(' ') => "Space".to_string(),
                    Key::Char(c) => c.to_string(),
                    Key::Escape => "Esc".to_string(),
                    other => format!("{other:?}"),
                };
                assert!(
                    b.label.split(' ').any(|w| w == name),
                    "label {:?} does not name {name:?}",
                    b.label
                );
            }
        }
    }
}
