//! The key map: one table, used both to act on a key and to print the help.

use glam::DVec3;
use gouraud::lang::Texts;
use gouraud::render::Overlay;
use winit::keyboard::{Key, NamedKey};

use Action::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    ToggleMode,
    CycleNormals,
    /// 0 ambient, 1 diffuse, 2 specular.
    ToggleTerm(usize),
    CyclePreset,
    ToggleLightSpace,
    NextLight,
    /// (right, up, back) steps in the view's frame.
    MoveLight(DVec3),
    ResetView,
    Screenshot,
    /// Write the edited scene to a scene file.
    SaveScene,
    /// Show or hide the panel.
    TogglePanel,
    /// Between one view and the split view.
    ToggleSplit,
    /// An overlay on or off.
    ToggleOverlay(Overlay),
    Help,
    Quit,
}

/// What `gouraud-view` does with the mouse, for the help text: (input, message id).
pub const MOUSE: &[(&str, &str)] = &[
    ("left drag", "view-mouse-orbit"),
    ("right / middle / shift+left drag", "view-mouse-pan"),
    ("wheel", "view-mouse-zoom"),
    ("left click (no drag)", "view-mouse-click"),
];

/// (keys as printed, the description's message id in src/lang/*.ftl, action).
pub const KEYS: &[(&str, &str, Action)] = &[
    ("f", "view-key-mode", ToggleMode),
    ("n", "view-key-normals", CycleNormals),
    ("1", "view-key-ambient", ToggleTerm(0)),
    ("2", "view-key-diffuse", ToggleTerm(1)),
    ("3", "view-key-specular", ToggleTerm(2)),
    ("m", "view-key-material", CyclePreset),
    ("c", "view-key-space", ToggleLightSpace),
    ("tab", "view-key-next-light", NextLight),
    ("arrows", "view-key-move-light", MoveLight(DVec3::ZERO)),
    (
        "page up/down",
        "view-key-light-depth",
        MoveLight(DVec3::ZERO),
    ),
    ("r", "view-key-reset", ResetView),
    ("p", "view-key-screenshot", Screenshot),
    ("s", "view-key-save", SaveScene),
    ("u", "view-key-panel", TogglePanel),
    ("4", "view-key-wireframe", ToggleOverlay(Overlay::Wireframe)),
    (
        "5",
        "view-key-overlay-normals",
        ToggleOverlay(Overlay::Normals),
    ),
    ("6", "view-key-vertices", ToggleOverlay(Overlay::Vertices)),
    ("7", "view-key-provoking", ToggleOverlay(Overlay::Provoking)),
    ("8", "view-key-lights", ToggleOverlay(Overlay::Lights)),
    ("v", "view-key-split", ToggleSplit),
    ("h or ?", "view-key-help", Help),
    ("q or esc", "view-key-quit", Quit),
];

pub fn action_for(key: &Key) -> Option<Action> {
    match key {
        Key::Named(named) => match named {
            NamedKey::ArrowLeft => Some(Action::MoveLight(DVec3::NEG_X)),
            NamedKey::ArrowRight => Some(Action::MoveLight(DVec3::X)),
            NamedKey::ArrowUp => Some(Action::MoveLight(DVec3::Y)),
            NamedKey::ArrowDown => Some(Action::MoveLight(DVec3::NEG_Y)),
            NamedKey::PageUp => Some(Action::MoveLight(DVec3::Z)),
            NamedKey::PageDown => Some(Action::MoveLight(DVec3::NEG_Z)),
            NamedKey::Tab => Some(Action::NextLight),
            NamedKey::Escape => Some(Action::Quit),
            _ => None,
        },
        Key::Character(c) => {
            let c = c.to_lowercase();
            KEYS.iter()
                .find(|(keys, _, _)| keys.split(" or ").any(|k| k == c))
                .map(|(_, _, action)| *action)
        }
        _ => None,
    }
}

/// The action of a key as `--keys` writes it (one character).
pub fn script_action(key: char) -> Option<Action> {
    action_for(&Key::Character(key.to_string().as_str().into()))
}

/// The key map in the language of `texts` (`--lang`; the keys themselves as typed).
pub fn help(texts: &Texts) -> String {
    let mut out = texts.get("view-keys-title", &[]) + "\n";
    let keys = KEYS.iter().map(|&(keys, id, _)| (keys, id));
    for (input, id) in MOUSE.iter().copied().chain(keys) {
        out.push_str(&format!("  {input:<34} {}\n", texts.get(id, &[])));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_letter_in_the_table_maps_to_its_action() {
        for (keys, _, action) in KEYS {
            let first = keys.split(" or ").next().unwrap();
            if first.chars().count() == 1 {
                assert_eq!(action_for(&Key::Character(first.into())), Some(*action));
                let upper = first.to_uppercase();
                assert_eq!(
                    action_for(&Key::Character(upper.as_str().into())),
                    Some(*action)
                );
            }
        }
        assert_eq!(action_for(&Key::Character("?".into())), Some(Action::Help));
        assert_eq!(action_for(&Key::Character("x".into())), None);
    }

    #[test]
    fn the_help_is_in_every_language_with_the_lectures_terms_in_catalan() {
        use gouraud::lang::Lang;
        for lang in Lang::ALL {
            let texts = Texts::new(lang);
            for (_, id) in MOUSE {
                assert!(texts.has(id), "{lang}: {id}");
            }
            for (_, id, _) in KEYS {
                assert!(texts.has(id), "{lang}: {id}");
            }
        }
        let ca = help(&Texts::new(Lang::Ca));
        for term in [
            "llum ambient",
            "reflexió difosa",
            "especular",
            "focus",
            "pla",
            "de Gouraud",
            "per cara",
            "per vèrtex",
        ] {
            assert!(ca.contains(term), "{term}:\n{ca}");
        }
    }
}
