//! The key map: one table, used both to act on a key and to print the help.

use glam::DVec3;
use gouraud::render::Overlay;
use winit::keyboard::{Key, NamedKey};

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

/// What `gouraud-view` does with the mouse, for the help text.
pub const MOUSE: &[(&str, &str)] = &[
    ("left drag", "orbit about the target (turn the object)"),
    ("right / middle / shift+left drag", "pan"),
    ("wheel", "zoom (distance, or view height in orthographic)"),
];

/// (keys as printed, description, action).
pub const KEYS: &[(&str, &str, Action)] = &[
    (
        "f",
        "shading: smooth (Gouraud) -> flat -> per-fragment",
        Action::ToggleMode,
    ),
    ("n", "normals: face -> vertex -> file", Action::CycleNormals),
    ("1", "ambient term on/off", Action::ToggleTerm(0)),
    ("2", "diffuse (Lambert) term on/off", Action::ToggleTerm(1)),
    ("3", "specular (Phong) term on/off", Action::ToggleTerm(2)),
    (
        "m",
        "material: scene's -> matte -> red plastic -> yellow metal -> grey metal",
        Action::CyclePreset,
    ),
    (
        "c",
        "light in camera / world space (stays where it is until the camera moves)",
        Action::ToggleLightSpace,
    ),
    ("tab", "select the next light", Action::NextLight),
    (
        "arrows",
        "move the light left/right/up/down in the view",
        Action::MoveLight(DVec3::ZERO),
    ),
    (
        "page up/down",
        "move the light towards / away from the viewer",
        Action::MoveLight(DVec3::ZERO),
    ),
    (
        "r",
        "reset the view to the scene's camera",
        Action::ResetView,
    ),
    (
        "p",
        "save a screenshot (gouraud-view-NNN.png, current folder)",
        Action::Screenshot,
    ),
    (
        "s",
        "save the edited scene (gouraud-view-NNN.toml, current folder)",
        Action::SaveScene,
    ),
    ("u", "show / hide the panel", Action::TogglePanel),
    (
        "4",
        "overlay: wireframe (triangle edges) on/off",
        Action::ToggleOverlay(Overlay::Wireframe),
    ),
    (
        "5",
        "overlay: normals (vertex normals; face normals from the centres) on/off",
        Action::ToggleOverlay(Overlay::Normals),
    ),
    (
        "6",
        "overlay: vertices (each vertex in its lit colour) on/off",
        Action::ToggleOverlay(Overlay::Vertices),
    ),
    (
        "7",
        "overlay: provoking (flat: the vertex whose colour a triangle takes) on/off",
        Action::ToggleOverlay(Overlay::Provoking),
    ),
    (
        "8",
        "overlay: lights (each light's position, in its colour) on/off",
        Action::ToggleOverlay(Overlay::Lights),
    ),
    (
        "v",
        "split view (--split, or flat,smooth,fragment) / one view",
        Action::ToggleSplit,
    ),
    ("h or ?", "print this key map", Action::Help),
    ("q or esc", "quit", Action::Quit),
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
            match c.as_str() {
                "?" => Some(Action::Help),
                "q" => Some(Action::Quit),
                _ => KEYS
                    .iter()
                    .find(|(keys, _, _)| keys.split(" or ").next() == Some(c.as_str()))
                    .map(|(_, _, action)| *action),
            }
        }
        _ => None,
    }
}

/// The action of a key as `--keys` writes it (one character).
pub fn script_action(key: char) -> Option<Action> {
    action_for(&Key::Character(key.to_string().as_str().into()))
}

pub fn help() -> String {
    let mut out = String::from("gouraud-view: mouse and keys\n");
    for (input, what) in MOUSE {
        out.push_str(&format!("  {input:<34} {what}\n"));
    }
    for (keys, what, _) in KEYS {
        out.push_str(&format!("  {keys:<34} {what}\n"));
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
}
