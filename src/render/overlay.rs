//! Which overlays to draw over a scene (`OverlaySet`), by the names `gouraud render
//! --overlay` and the viewer use, and what each looks like (colours and sizes, here so that
//! the docs, the tests and the drawing agree). `overlay_gpu` draws them.

use std::fmt;

/// One overlay: what it shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Overlay {
    /// Every triangle edge, as a line.
    Wireframe,
    /// Vertex normals as short segments; with face normals, one per face from its centre.
    Normals,
    /// Each vertex as a dot in its own lit colour: where Gouraud shading samples the model.
    Vertices,
    /// In flat mode, a mark inside each triangle at the vertex whose colour it takes.
    Provoking,
    /// Each light's position as a marker in its colour.
    Lights,
}

impl Overlay {
    /// Every overlay, in the order they are drawn (later ones on top).
    pub const ALL: [Overlay; 5] = [
        Overlay::Wireframe,
        Overlay::Normals,
        Overlay::Vertices,
        Overlay::Provoking,
        Overlay::Lights,
    ];

    /// Its name in `--overlay` lists.
    pub fn name(self) -> &'static str {
        match self {
            Overlay::Wireframe => "wireframe",
            Overlay::Normals => "normals",
            Overlay::Vertices => "vertices",
            Overlay::Provoking => "provoking",
            Overlay::Lights => "lights",
        }
    }

    /// The overlay `name` names (as `name` spells it).
    pub fn from_name(name: &str) -> Option<Overlay> {
        Overlay::ALL.into_iter().find(|o| o.name() == name)
    }

    /// Its bit in an `OverlaySet`: its place in `ALL`, which is the order it is declared in.
    fn bit(self) -> u8 {
        1 << self as u8
    }
}

impl fmt::Display for Overlay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of overlays (empty: none, and nothing of them is built).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct OverlaySet {
    bits: u8,
}

/// An overlay list that names something else.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OverlayListError {
    /// A name that is no overlay.
    #[error("unknown overlay '{0}' (allowed: {allowed})", allowed = allowed_names())]
    Unknown(String),
    /// A list with no name in it.
    #[error("no overlay named (allowed: a comma-separated list of {allowed})", allowed = allowed_names())]
    Empty,
}

/// "wireframe, normals, vertices, provoking, lights".
pub fn allowed_names() -> String {
    Overlay::ALL.map(Overlay::name).join(", ")
}

impl OverlaySet {
    /// No overlay.
    pub const NONE: OverlaySet = OverlaySet { bits: 0 };

    /// A comma-separated list of overlay names ("wireframe,normals"); spaces around names
    /// are ignored, a name given twice counts once.
    pub fn parse(list: &str) -> Result<OverlaySet, OverlayListError> {
        let mut set = OverlaySet::NONE;
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let overlay =
                Overlay::from_name(name).ok_or_else(|| OverlayListError::Unknown(name.into()))?;
            set.insert(overlay);
        }
        if set.is_empty() {
            return Err(OverlayListError::Empty);
        }
        Ok(set)
    }

    /// The set of `overlays`.
    pub fn of(overlays: &[Overlay]) -> OverlaySet {
        OverlaySet {
            bits: overlays.iter().fold(0, |bits, o| bits | o.bit()),
        }
    }

    /// Whether `overlay` is in the set.
    pub fn contains(self, overlay: Overlay) -> bool {
        self.bits & overlay.bit() != 0
    }

    /// Adds `overlay`.
    pub fn insert(&mut self, overlay: Overlay) {
        self.bits |= overlay.bit();
    }

    /// Takes `overlay` out.
    pub fn remove(&mut self, overlay: Overlay) {
        self.bits &= !overlay.bit();
    }

    /// Switches `overlay` on or off (a viewer's key).
    pub fn toggle(&mut self, overlay: Overlay) {
        self.bits ^= overlay.bit();
    }

    /// No overlay in it.
    pub fn is_empty(self) -> bool {
        self.bits == 0
    }

    /// The overlays in the set, in drawing order.
    pub fn iter(self) -> impl Iterator<Item = Overlay> {
        Overlay::ALL.into_iter().filter(move |&o| self.contains(o))
    }
}

impl fmt::Display for OverlaySet {
    /// "wireframe,normals", as `parse` reads it ("none" for the empty set).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        let names: Vec<&str> = self.iter().map(Overlay::name).collect();
        f.write_str(&names.join(","))
    }
}

/// How the overlays look: fixed colours (linear, as the PNG stores them: 1.0 is 255) and
/// sizes in pixels. The tests read these to know what an overlay's pixels hold.
pub mod style {
    /// Wireframe lines: white.
    pub const WIREFRAME: [f32; 3] = [1.0, 1.0, 1.0];
    /// Normal segments: cyan.
    pub const NORMALS: [f32; 3] = [0.0, 1.0, 1.0];
    /// Provoking-vertex marks: magenta.
    pub const PROVOKING: [f32; 3] = [1.0, 0.0, 1.0];
    /// The ring around a vertex dot and a provoking mark: black.
    pub const DOT_OUTLINE: [f32; 3] = [0.0, 0.0, 0.0];
    /// The ring around a light marker (filled with the light's colour): white.
    pub const LIGHT_OUTLINE: [f32; 3] = [1.0, 1.0, 1.0];
    /// Diameters of the dots, in pixels (1 on a device without largePoints), and of their
    /// fill inside the ring.
    pub const VERTEX_DOT: f32 = 9.0;
    /// The vertex dot's fill.
    pub const VERTEX_FILL: f32 = 6.0;
    /// A provoking mark's diameter.
    pub const PROVOKING_DOT: f32 = 7.0;
    /// A provoking mark's fill.
    pub const PROVOKING_FILL: f32 = 4.0;
    /// A light marker's diameter.
    pub const LIGHT_DOT: f32 = 13.0;
    /// A light marker's fill.
    pub const LIGHT_FILL: f32 = 9.0;
    /// A provoking mark lies this fraction of the way from the triangle's last vertex to its
    /// centre: inside the triangle whose colour it explains, next to the vertex that gives it.
    pub const PROVOKING_TOWARDS_CENTRE: f32 = 0.3;
    /// A normal segment is this fraction of the object's size long (its largest half-extent,
    /// times its largest scale), or one median edge of its mesh where that is shorter.
    pub const NORMAL_LENGTH: f64 = 0.15;
    /// Lines and dots are moved this many pixels' worth towards the eye (dots: plus their
    /// radius), so that they pass the depth test on the surface they lie on.
    pub const LINE_BIAS: f32 = 1.5;
    /// As `LINE_BIAS`, for dots (plus their radius).
    pub const DOT_BIAS: f32 = 1.5;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_and_print_back() {
        let set = OverlaySet::parse(" normals, wireframe ,normals").unwrap();
        assert!(set.contains(Overlay::Normals) && set.contains(Overlay::Wireframe));
        assert!(!set.contains(Overlay::Lights));
        assert_eq!(set.to_string(), "wireframe,normals");
        assert_eq!(OverlaySet::parse(&set.to_string()), Ok(set));
        let all = OverlaySet::parse(&allowed_names().replace(' ', "")).unwrap();
        assert_eq!(all.iter().count(), 5);
        // `bit` takes the declaration order to be the order of `ALL`.
        assert!(
            Overlay::ALL
                .iter()
                .enumerate()
                .all(|(i, &o)| o as usize == i)
        );
    }

    #[test]
    fn unknown_and_empty_lists_name_the_allowed_ones() {
        let e = OverlaySet::parse("wireframe,edges").unwrap_err();
        assert_eq!(e, OverlayListError::Unknown("edges".into()));
        let message = e.to_string();
        assert!(message.contains("'edges'"), "{message}");
        assert!(
            message.contains("wireframe, normals, vertices, provoking, lights"),
            "{message}"
        );
        assert_eq!(OverlaySet::parse(" , "), Err(OverlayListError::Empty));
    }

    #[test]
    fn toggling_twice_gives_the_set_back() {
        let mut set = OverlaySet::of(&[Overlay::Vertices]);
        set.toggle(Overlay::Lights);
        assert!(set.contains(Overlay::Lights));
        set.toggle(Overlay::Lights);
        assert_eq!(set, OverlaySet::of(&[Overlay::Vertices]));
        set.remove(Overlay::Vertices);
        assert!(set.is_empty());
        assert_eq!(set.to_string(), "none");
    }
}
