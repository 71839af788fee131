//! The panel (egui): shows and edits what the lecture varies (shading mode, normals and crease
//! angle, terms, Ia, each light's colour, position and space, each object's material and a
//! sphere's tessellation) and shows what is drawn (the variant of each pane, the triangles,
//! the frame time). It edits the working scene in place; the caller tells from the result
//! whether the plan must be made again.

use egui::{DragValue, RichText, Slider, SliderClamping, Ui};
use glam::DVec3;
use gouraud::scene::{
    Geometry, LightKind, LightSpace, MAX_LIGHTING_VALUE, NormalSource, ShadingMode,
};

use gouraud::lang::Texts;
use gouraud::render::{Overlay, OverlaySet};

use crate::meshes::MeshCache;
use crate::panes::PaneMode;
use crate::view::View;

/// The exponents the slider spans, logarithmically, so that the lecture's (1 to 200) get most
/// of its length; a larger one (the scene format allows up to 1e15) or 0 can be typed in.
pub const SLIDER_SHININESS: std::ops::RangeInclusive<f64> = 1.0..=1000.0;

/// The panel's width in points: it sits right of the view, never over it (the view is the
/// window less the panel's `panes::pixels`).
pub const PANEL_WIDTH: f32 = 320.0;

/// What the panel shows besides the scene.
pub struct PanelInfo<'a> {
    pub variants: Vec<(PaneMode, Vec<String>)>,
    pub triangles: usize,
    pub frame_ms: Option<f64>,
    pub meshes: &'a MeshCache,
    /// The last probe, as text (None: nothing probed yet).
    pub probe: Option<ProbeText>,
    pub overlays: OverlaySet,
    /// What the overlays draw, or why not.
    pub overlay_notes: Vec<String>,
    /// `--shader`: what the student's pane says (its picture, or why there is none).
    pub student: Option<Vec<String>>,
    /// The panel's language (`--lang`).
    pub texts: &'a Texts,
}

impl PanelInfo<'_> {
    /// What the panel writes of it, line by line (a UI frame is drawn again while these and
    /// the scene stay the same).
    pub fn text(&self) -> Vec<String> {
        let mut lines: Vec<String> = self
            .variants
            .iter()
            .map(|(mode, variants)| format!("{}: {}", mode.name(), variants.join(" − ")))
            .collect();
        let t = self.texts;
        lines.push(t.get("view-triangles", &[("count", self.triangles.to_string())]));
        lines.push(match self.frame_ms {
            Some(ms) => t.get("view-frame-ms", &[("ms", format!("{ms:.1}"))]),
            None => t.get("view-frame-unmeasured", &[]),
        });
        lines.push(format!("{:?}", self.overlays));
        lines.extend(self.overlay_notes.iter().cloned());
        if let Some(p) = &self.probe {
            lines.push(p.summary.clone());
            lines.push(p.detail.clone());
        }
        lines.extend(self.student.iter().flatten().cloned());
        lines
    }
}

/// A probe as the panel shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeText {
    /// Flat, smooth, fragment and the PNG's rgb8 (or the background), a few lines.
    pub summary: String,
    /// `gouraud probe`'s whole text.
    pub detail: String,
}

/// Buttons pressed (the same as their keys).
#[derive(Default)]
pub struct PanelActions {
    pub save: bool,
    pub reset_view: bool,
    pub toggle_split: bool,
    /// The overlays after a checkbox changed them.
    pub overlays: Option<OverlaySet>,
}

pub fn show(root: &mut Ui, view: &mut View, info: &PanelInfo) -> PanelActions {
    let mut actions = PanelActions::default();
    let t = info.texts;
    egui::Panel::right("gouraud-panel")
        .resizable(false)
        .exact_size(PANEL_WIDTH)
        .show(root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading(view.scene.display_name());
                ui.horizontal(|ui| {
                    actions.save |= ui.button(tr(t, "view-save")).clicked();
                    actions.toggle_split |= ui.button(tr(t, "view-split")).clicked();
                    actions.reset_view |= ui.button(tr(t, "view-reset")).clicked();
                });
                // What is wrong with the student's shader first: it is why they look.
                if let Some(lines) = &info.student {
                    folded_text(ui, tr(t, "view-student"), &lines.join("\n"), true);
                }
                // The probe first, its summary (the three shadings' colours and the PNG's
                // value) in view at any height; the per-vertex detail folds open.
                if let Some(probe) = &info.probe {
                    ui.label(RichText::new(&probe.summary).monospace().size(11.0));
                    folded_text(ui, tr(t, "view-probe-detail"), &probe.detail, false);
                }
                drawn(ui, info);
                actions.overlays = overlays(ui, info);
                shading(ui, view, info.variants.len() > 1, t);
                lights(ui, view, t);
                objects(ui, view, info.meshes, t);
            });
        });
    actions
}

/// `text` in monospace (a probe's, the shader compiler's `FILE:LINE:COL: ...`), scrolled
/// sideways, under a header that folds it (`open` at first).
fn folded_text(ui: &mut Ui, header: String, text: &str, open: bool) {
    egui::CollapsingHeader::new(header)
        .default_open(open)
        .show(ui, |ui| {
            egui::ScrollArea::horizontal().show(ui, |ui| {
                ui.label(RichText::new(text).monospace().size(10.0));
            });
        });
}

/// A row of radio buttons after `label`, one per (value, message id).
fn radios<T: PartialEq, const N: usize>(
    ui: &mut Ui,
    label: String,
    value: &mut T,
    choices: [(T, &str); N],
    t: &Texts,
) {
    ui.horizontal(|ui| {
        ui.label(label);
        for (choice, id) in choices {
            ui.radio_value(value, choice, tr(t, id));
        }
    });
}

/// A section of the panel under `header`, open at first, that folds.
fn section(ui: &mut Ui, header: String, add: impl FnOnce(&mut Ui)) {
    egui::CollapsingHeader::new(header)
        .default_open(true)
        .show(ui, add);
}

/// Message `id` of `texts`, without arguments.
fn tr(texts: &Texts, id: &str) -> String {
    texts.get(id, &[])
}

fn drawn(ui: &mut Ui, info: &PanelInfo) {
    section(ui, tr(info.texts, "view-drawn"), |ui| {
        for line in info.text().into_iter().take(info.variants.len() + 2) {
            ui.label(line);
        }
    });
}

/// A checkbox per overlay (keys 4 to 8), and what they draw; the new set where one changed.
fn overlays(ui: &mut Ui, info: &PanelInfo) -> Option<OverlaySet> {
    let mut set = info.overlays;
    section(ui, tr(info.texts, "view-overlays"), |ui| {
        ui.horizontal_wrapped(|ui| {
            for overlay in Overlay::ALL {
                let mut on = set.contains(overlay);
                if ui.checkbox(&mut on, overlay.name()).changed() {
                    set.toggle(overlay);
                }
            }
        });
        for note in &info.overlay_notes {
            ui.label(RichText::new(note).weak());
        }
    });
    (set != info.overlays).then_some(set)
}

fn shading(ui: &mut Ui, view: &mut View, split: bool, t: &Texts) {
    section(ui, tr(t, "view-shading"), |ui| {
        let s = &mut view.scene.shading;
        let modes = [
            (ShadingMode::Flat, "view-flat"),
            (ShadingMode::Smooth, "view-smooth"),
            (ShadingMode::Fragment, "view-fragment"),
        ];
        radios(ui, tr(t, "view-mode"), &mut s.mode, modes, t);
        if split {
            ui.label(RichText::new(tr(t, "view-split-note")).weak());
        }
        let sources = [
            (NormalSource::Face, "view-normals-face"),
            (NormalSource::Vertex, "view-normals-vertex"),
            (NormalSource::File, "view-normals-file"),
        ];
        radios(ui, tr(t, "view-normals"), &mut s.normals, sources, t);
        ui.add(
            Slider::new(&mut s.crease_angle_deg, 0.0..=180.0)
                .text(tr(t, "view-crease"))
                .clamping(SliderClamping::Edits)
                .fixed_decimals(1),
        );
        ui.horizontal(|ui| {
            ui.label(tr(t, "view-terms"));
            ui.checkbox(&mut s.terms.ambient, tr(t, "view-ambient"));
            ui.checkbox(&mut s.terms.diffuse, tr(t, "view-diffuse"));
            ui.checkbox(&mut s.terms.specular, tr(t, "view-specular"));
        });
        rgb(ui, "Ia", &mut view.scene.ambient);
    });
}

fn lights(ui: &mut Ui, view: &mut View, t: &Texts) {
    let count = view.scene.lights.len().to_string();
    section(ui, t.get("view-lights", &[("count", count)]), |ui| {
        for i in 0..view.scene.lights.len() {
            let light = &mut view.scene.lights[i];
            let kind = match light.kind {
                LightKind::Point => "view-kind-point",
                LightKind::Directional => "view-kind-directional",
                LightKind::Spot { .. } => "view-kind-spot",
            };
            let kind = tr(t, kind);
            let name = t.get("view-light", &[("i", i.to_string()), ("kind", kind)]);
            ui.label(RichText::new(name).strong());
            rgb(ui, &tr(t, "view-colour"), &mut light.color);
            if light.kind != LightKind::Directional {
                xyz(ui, &tr(t, "view-position"), &mut light.position);
            }
            let mut space = light.space;
            let spaces = [
                (LightSpace::World, "view-world"),
                (LightSpace::Camera, "view-camera"),
            ];
            radios(ui, tr(t, "view-space"), &mut space, spaces, t);
            if space != view.scene.lights[i].space {
                view.set_light_space(i, space);
            }
        }
    });
}

fn objects(ui: &mut Ui, view: &mut View, meshes: &MeshCache, t: &Texts) {
    section(ui, tr(t, "view-materials"), |ui| {
        for (i, object) in view.scene.objects.iter_mut().enumerate() {
            let what = match &object.geometry {
                Geometry::Mesh(path) => path
                    .file_name()
                    .map_or("mesh".to_string(), |n| n.to_string_lossy().into_owned()),
                Geometry::Sphere { .. } => "sphere".into(),
                Geometry::Cube => "cube".into(),
                Geometry::Plane => "plane".into(),
            };
            let base = meshes.base_materials(&object.geometry);
            let name = t.get("view-object", &[("i", i.to_string()), ("what", what)]);
            ui.label(RichText::new(name).strong());
            if let Some(base) = base
                && base.len() > 1
            {
                let count = t.get("view-mesh-materials", &[("count", base.len().to_string())]);
                ui.label(RichText::new(count).weak());
            }
            // A key the override leaves alone shows the mesh's (first) material.
            // (OpenGL's default material where a shape has none.)
            let shown = object
                .material
                .apply(base.and_then(|b| b.first().copied()).unwrap_or_default());
            let m = &mut object.material;
            let colours = [
                ("ka", &mut m.ka, shown.ka),
                ("kd", &mut m.kd, shown.kd),
                ("ks", &mut m.ks, shown.ks),
            ];
            for (name, key, mut value) in colours {
                if rgb(ui, name, &mut value) {
                    *key = Some(value);
                }
            }
            let mut n = shown.shininess;
            if ui
                .add(
                    Slider::new(&mut n, SLIDER_SHININESS)
                        .logarithmic(true)
                        .clamping(SliderClamping::Never)
                        .custom_formatter(readable)
                        .text("n"),
                )
                .changed()
            {
                // Typed in: anything the scene format takes.
                m.shininess = Some(n.clamp(0.0, MAX_LIGHTING_VALUE));
            }
            if let Geometry::Sphere { stacks, slices } = &mut object.geometry {
                ui.add(
                    Slider::new(stacks, 2..=1024)
                        .logarithmic(true)
                        .clamping(SliderClamping::Edits)
                        .text(tr(t, "view-stacks")),
                );
                ui.add(
                    Slider::new(slices, 3..=2048)
                        .logarithmic(true)
                        .clamping(SliderClamping::Edits)
                        .text(tr(t, "view-slices")),
                );
            }
        }
    });
}

/// A number in a field as egui writes it, but where that would show a tiny (or huge) value
/// as 0 (or hide its size), as gouraud's text does: 1.7e-27 (`gouraud::lang::number`).
fn readable(x: f64, decimals: std::ops::RangeInclusive<usize>) -> String {
    let headless = gouraud::lang::number(x);
    if headless.contains('e') {
        headless
    } else {
        egui::emath::format_with_decimals_in_range(x, decimals)
    }
}

/// Three colour components, each 0 ..= 1e15 (the scene format's range); true when changed.
fn rgb(ui: &mut Ui, label: &str, v: &mut DVec3) -> bool {
    three(ui, label, v, "rgb", 0.005, 0.0..=MAX_LIGHTING_VALUE)
}

/// A position, any finite values.
fn xyz(ui: &mut Ui, label: &str, v: &mut DVec3) -> bool {
    three(ui, label, v, "xyz", 0.02, -1e6..=1e6)
}

/// Three number fields after `label`, each after its letter of `names`, dragged at `speed`
/// within `range` (a value typed beyond it is kept); true when one changed.
fn three(
    ui: &mut Ui,
    label: &str,
    v: &mut DVec3,
    names: &str,
    speed: f64,
    range: std::ops::RangeInclusive<f64>,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(format!("{label:<8}"));
        for (c, name) in [&mut v.x, &mut v.y, &mut v.z]
            .into_iter()
            .zip(names.chars())
        {
            changed |= ui
                .add(
                    DragValue::new(c)
                        .speed(speed)
                        .range(range.clone())
                        .clamp_existing_to_range(false)
                        .max_decimals(4)
                        .custom_formatter(readable)
                        .prefix(format!("{name} ")),
                )
                .changed();
        }
    });
    changed
}

#[cfg(test)]
mod tests {
    //! The panel's widgets clicked and typed into as a user would (egui_kittest drives egui
    //! through its accessibility tree), and what the edits do to the plan.
    use super::*;
    use crate::panes::Panes;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;
    use gouraud::scene::Scene;

    /// The built-in scene's sphere (ka = kd = (0.5, 0.5, 0), ks = (0.7, 0.7, 0), n = 40),
    /// one light (0, 2, 0) in camera space, smooth, all terms.
    fn harness(meshes: &MeshCache) -> Harness<'_, View> {
        // Leaked: a test's harness lives as long as the test.
        let english: &'static Texts = Box::leak(Box::new(Texts::default()));
        harness_with(meshes, english, Scene::builtin_default())
    }

    /// The panel of `scene` in the language of `texts`.
    fn harness_with<'a>(
        meshes: &'a MeshCache,
        texts: &'a Texts,
        scene: Scene,
    ) -> Harness<'a, View> {
        Harness::builder()
            .with_size((420.0, 1000.0))
            .build_ui_state(
                move |ui, view: &mut View| {
                    let info = PanelInfo {
                        variants: vec![],
                        triangles: 0,
                        frame_ms: None,
                        meshes,
                        probe: None,
                        overlays: OverlaySet::default(),
                        overlay_notes: vec![],
                        student: None,
                        texts,
                    };
                    show(ui, view, &info);
                },
                View::new(scene),
            )
    }

    fn plan_variant(scene: &Scene) -> String {
        let mut meshes = MeshCache::default();
        let mode = crate::panes::PaneMode::Shading(scene.shading.mode);
        let panes = Panes::prepare(scene, &[mode], &mut meshes, 0).unwrap();
        panes.panes[0].scenes[0].plan.variant_name()
    }

    /// Clicks the number field showing `value` (the last such: a slider's own field comes
    /// after the slider, which shows it too), types `text` over it and presses enter.
    fn retype(harness: &mut Harness<'_, View>, value: &str, text: &str) {
        harness
            .get_all_by_value(value)
            .last()
            .expect("a field showing that value")
            .click();
        harness.run();
        harness.get_by(|n| n.is_focused()).type_text(text);
        harness.key_press(egui::Key::Enter);
        harness.run();
    }

    #[test]
    fn unticking_specular_drops_the_term_from_the_plan() {
        let mut meshes = MeshCache::default();
        meshes.raws(&Scene::builtin_default()).unwrap();
        let mut harness = harness(&meshes);
        harness.run();
        assert_eq!(plan_variant(&harness.state().scene), "lit_ads_1_smooth");
        harness.get_by_label("specular").click();
        harness.run();
        let scene = &harness.state().scene;
        assert!(!scene.shading.terms.specular);
        // As `gouraud render --explain` would say: the specular term is left out of the
        // shader.
        assert_eq!(plan_variant(scene), "lit_ad-_1_smooth");
    }

    #[test]
    fn mode_normals_and_light_space_follow_their_buttons() {
        let mut meshes = MeshCache::default();
        meshes.raws(&Scene::builtin_default()).unwrap();
        let mut harness = harness(&meshes);
        harness.run();
        harness.get_by_label("flat").click();
        harness.get_by_label("face").click();
        harness.run();
        harness.get_by_label("world").click();
        harness.run();
        let view = harness.state();
        assert_eq!(view.scene.shading.mode, ShadingMode::Flat);
        assert_eq!(view.scene.shading.normals, NormalSource::Face);
        // The light keeps its place: (0, 2, 0) from the eye at (0, 0, 3) looking at the
        // origin with up +y is (0, 2, 3) in the world.
        let light = &view.scene.lights[0];
        assert_eq!(light.space, LightSpace::World);
        assert!((light.position - DVec3::new(0.0, 2.0, 3.0)).length() < 1e-12);
        assert_eq!(plan_variant(&view.scene), "lit_ads_1_flat");
    }

    #[test]
    fn typed_exponent_stacks_and_ka_edit_the_scene() {
        let mut meshes = MeshCache::default();
        meshes.raws(&Scene::builtin_default()).unwrap();
        let mut harness = harness(&meshes);
        harness.run();
        retype(&mut harness, "40", "80");
        retype(&mut harness, "32", "48");
        let object = &harness.state().scene.objects[0];
        assert_eq!(object.material.shininess, Some(80.0));
        assert_eq!(
            object.geometry,
            Geometry::Sphere {
                stacks: 48,
                slices: 64
            }
        );
        // Keys not edited stay as the scene gave them (the builtin sphere's override).
        assert_eq!(object.material.kd, Some(DVec3::new(0.5, 0.5, 0.0)));
    }

    #[test]
    fn tiny_values_show_in_scientific_notation() {
        let mut meshes = MeshCache::default();
        meshes.raws(&Scene::builtin_default()).unwrap();
        let mut scene = Scene::builtin_default();
        scene.ambient = DVec3::new(1.7e-27, 0.25, 0.0);
        let texts = Texts::default();
        let mut harness = harness_with(&meshes, &texts, scene);
        harness.run();
        // Ia's red, not "0.000"; its green as egui writes it.
        assert!(harness.query_by_value("r 1.7e-27").is_some());
        assert!(harness.query_by_value("g 0.250").is_some());
    }

    #[test]
    fn in_catalan_the_panel_speaks_the_lectures_terms() {
        let mut meshes = MeshCache::default();
        meshes.raws(&Scene::builtin_default()).unwrap();
        let texts = Texts::new(gouraud::lang::Lang::Ca);
        let mut harness = harness_with(&meshes, &texts, Scene::builtin_default());
        harness.run();
        for label in [
            "llum ambient",
            "reflexió difosa",
            "especular",
            "pla",
            "de Gouraud",
            "per cara",
            "per vèrtex",
            "focus 0 (puntual)",
            "objecte 0 (sphere)",
        ] {
            assert!(harness.query_by_label(label).is_some(), "{label}");
        }
        // And they act as the English ones do.
        harness.get_by_label("reflexió difosa").click();
        harness.run();
        assert!(!harness.state().scene.shading.terms.diffuse);
    }

    #[test]
    fn the_exponent_slider_spans_1_to_1000_logarithmically_and_takes_more_typed() {
        let mut meshes = MeshCache::default();
        meshes.raws(&Scene::builtin_default()).unwrap();
        let mut harness = harness(&meshes);
        harness.run();
        // A click halfway along: on a logarithmic 1..1000 slider, sqrt(1000) = 31.6 (a
        // linear one would give 500), so the lecture's exponents (1 to 200) take about
        // three quarters of its length (log 200 / log 1000 = 0.77).
        harness
            .get_by_role_and_label(egui::accesskit::Role::Slider, "n")
            .click();
        harness.run();
        let n = harness.state().scene.objects[0].material.shininess.unwrap();
        assert!((25.0..40.0).contains(&n), "n = {n}");
        // Past the slider's end, typed in: kept.
        let shown = harness
            .get_all_by_role(egui::accesskit::Role::SpinButton)
            .map(|node| node.value().unwrap_or_default())
            .find(|v| v.parse::<f64>().is_ok_and(|x| (x - n).abs() < 0.5))
            .expect("the slider's number field");
        retype(&mut harness, &shown, "5000");
        let n = harness.state().scene.objects[0].material.shininess.unwrap();
        assert_eq!(n, 5000.0);
    }
}
