//! The panel (egui): shows and edits what the lecture varies (shading mode, normals and crease
//! angle, terms, Ia, each light's colour, position and space, each object's material and a
//! sphere's tessellation) and shows what is drawn (the variant of each pane, the triangles,
//! the frame time). It edits the working scene in place; the caller tells from the result
//! whether the plan must be made again.

use egui::{DragValue, RichText, Slider, SliderClamping, Ui};
use glam::DVec3;
use gouraud::scene::{
    Geometry, LightKind, LightSpace, MAX_LIGHTING_VALUE, Material, NormalSource, ShadingMode,
};

use crate::meshes::MeshCache;
use crate::panes::PaneMode;
use crate::view::View;

/// The largest exponent the slider reaches (the scene format allows up to 1e15; type one in).
pub const MAX_SLIDER_SHININESS: f64 = 10_000.0;

/// What the panel shows besides the scene.
pub struct PanelInfo<'a> {
    pub variants: Vec<(PaneMode, Vec<String>)>,
    pub triangles: usize,
    pub frame_ms: Option<f64>,
    pub meshes: &'a MeshCache,
    /// The last probe, as text (None: nothing probed yet).
    pub probe: Option<String>,
}

/// Buttons pressed (the same as their keys).
#[derive(Default)]
pub struct PanelActions {
    pub save: bool,
    pub reset_view: bool,
    pub toggle_split: bool,
}

pub fn show(root: &mut Ui, view: &mut View, info: &PanelInfo) -> PanelActions {
    let mut actions = PanelActions::default();
    egui::Panel::right("gouraud-panel")
        .resizable(false)
        .default_size(290.0)
        .show(root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading(view.scene.display_name());
                ui.horizontal(|ui| {
                    actions.save |= ui.button("save scene (s)").clicked();
                    actions.toggle_split |= ui.button("split (v)").clicked();
                    actions.reset_view |= ui.button("reset view (r)").clicked();
                });
                drawn(ui, info);
                shading(ui, view, info.variants.len() > 1);
                lights(ui, view);
                objects(ui, view, info.meshes);
                if let Some(probe) = &info.probe {
                    ui.collapsing("probe (click in the view)", |ui| {
                        ui.label(RichText::new(probe).monospace());
                    });
                }
            });
        });
    actions
}

fn drawn(ui: &mut Ui, info: &PanelInfo) {
    egui::CollapsingHeader::new("drawn")
        .default_open(true)
        .show(ui, |ui| {
            for (mode, variants) in &info.variants {
                ui.label(format!("{}: {}", mode.name(), variants.join(" − ")));
            }
            ui.label(format!("{} triangles per frame", info.triangles));
            match info.frame_ms {
                Some(ms) => ui.label(format!("{ms:.1} ms per frame")),
                None => ui.label("frame time: not measured yet"),
            };
        });
}

fn shading(ui: &mut Ui, view: &mut View, split: bool) {
    egui::CollapsingHeader::new("shading")
        .default_open(true)
        .show(ui, |ui| {
            let s = &mut view.scene.shading;
            ui.horizontal(|ui| {
                ui.label("mode");
                for (mode, name) in [
                    (ShadingMode::Flat, "flat"),
                    (ShadingMode::Smooth, "smooth"),
                    (ShadingMode::Fragment, "fragment"),
                ] {
                    ui.radio_value(&mut s.mode, mode, name);
                }
            });
            if split {
                ui.label(RichText::new("(the split's panes keep their own modes)").weak());
            }
            ui.horizontal(|ui| {
                ui.label("normals");
                for (source, name) in [
                    (NormalSource::Face, "face"),
                    (NormalSource::Vertex, "vertex"),
                    (NormalSource::File, "file"),
                ] {
                    ui.radio_value(&mut s.normals, source, name);
                }
            });
            ui.add(
                Slider::new(&mut s.crease_angle_deg, 0.0..=180.0)
                    .text("crease angle °")
                    .clamping(SliderClamping::Edits)
                    .fixed_decimals(1),
            );
            ui.horizontal(|ui| {
                ui.label("terms");
                ui.checkbox(&mut s.terms.ambient, "ambient");
                ui.checkbox(&mut s.terms.diffuse, "diffuse");
                ui.checkbox(&mut s.terms.specular, "specular");
            });
            rgb(ui, "Ia", &mut view.scene.ambient);
        });
}

fn lights(ui: &mut Ui, view: &mut View) {
    egui::CollapsingHeader::new(format!("lights ({})", view.scene.lights.len()))
        .default_open(true)
        .show(ui, |ui| {
            for i in 0..view.scene.lights.len() {
                let light = &mut view.scene.lights[i];
                let kind = match light.kind {
                    LightKind::Point => "point",
                    LightKind::Directional => "directional",
                    LightKind::Spot { .. } => "spot",
                };
                ui.label(RichText::new(format!("light {} ({kind})", i + 1)).strong());
                rgb(ui, "colour", &mut light.color);
                if light.kind != LightKind::Directional {
                    xyz(ui, "position", &mut light.position);
                }
                let mut space = light.space;
                ui.horizontal(|ui| {
                    ui.label("space");
                    ui.radio_value(&mut space, LightSpace::World, "world");
                    ui.radio_value(&mut space, LightSpace::Camera, "camera");
                });
                if space != view.scene.lights[i].space {
                    view.set_light_space(i, space);
                }
            }
        });
}

fn objects(ui: &mut Ui, view: &mut View, meshes: &MeshCache) {
    egui::CollapsingHeader::new("materials")
        .default_open(true)
        .show(ui, |ui| {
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
                ui.label(RichText::new(format!("object {} ({what})", i + 1)).strong());
                if let Some(base) = base
                    && base.len() > 1
                {
                    ui.label(
                        RichText::new(format!(
                            "sets all {} of the mesh's materials (the scene format's override)",
                            base.len()
                        ))
                        .weak(),
                    );
                }
                // A key the override leaves alone shows the mesh's (first) material.
                let shown = object.material.apply(
                    base.and_then(|b| b.first().copied())
                        .unwrap_or(OPENGL_DEFAULT),
                );
                let m = &mut object.material;
                let mut ka = shown.ka;
                if rgb(ui, "ka", &mut ka) {
                    m.ka = Some(ka);
                }
                let mut kd = shown.kd;
                if rgb(ui, "kd", &mut kd) {
                    m.kd = Some(kd);
                }
                let mut ks = shown.ks;
                if rgb(ui, "ks", &mut ks) {
                    m.ks = Some(ks);
                }
                let mut n = shown.shininess;
                if ui
                    .add(
                        Slider::new(&mut n, 0.0..=MAX_SLIDER_SHININESS)
                            .logarithmic(true)
                            .clamping(SliderClamping::Edits)
                            .text("n"),
                    )
                    .changed()
                {
                    m.shininess = Some(n);
                }
                if let Geometry::Sphere { stacks, slices } = &mut object.geometry {
                    ui.add(
                        Slider::new(stacks, 2..=1024)
                            .logarithmic(true)
                            .clamping(SliderClamping::Edits)
                            .text("stacks"),
                    );
                    ui.add(
                        Slider::new(slices, 3..=2048)
                            .logarithmic(true)
                            .clamping(SliderClamping::Edits)
                            .text("slices"),
                    );
                }
            }
        });
}

/// OpenGL's default material, what a shape has without an override (docs/scene-format.md).
const OPENGL_DEFAULT: Material = Material {
    ka: DVec3::new(0.2, 0.2, 0.2),
    kd: DVec3::new(0.8, 0.8, 0.8),
    ks: DVec3::ZERO,
    shininess: 0.0,
    ke: DVec3::ZERO,
};

/// Three colour components, each 0 ..= 1e15 (the scene format's range); true when changed.
fn rgb(ui: &mut Ui, label: &str, v: &mut DVec3) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(format!("{label:<8}"));
        for (c, name) in [(&mut v.x, "r "), (&mut v.y, "g "), (&mut v.z, "b ")] {
            changed |= ui
                .add(
                    DragValue::new(c)
                        .speed(0.005)
                        .range(0.0..=MAX_LIGHTING_VALUE)
                        .clamp_existing_to_range(false)
                        .max_decimals(4)
                        .prefix(name),
                )
                .changed();
        }
    });
    changed
}

/// A position, any finite values.
fn xyz(ui: &mut Ui, label: &str, v: &mut DVec3) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(format!("{label:<8}"));
        for (c, name) in [(&mut v.x, "x "), (&mut v.y, "y "), (&mut v.z, "z ")] {
            changed |= ui
                .add(
                    DragValue::new(c)
                        .speed(0.02)
                        .range(-1e6..=1e6)
                        .clamp_existing_to_range(false)
                        .max_decimals(4)
                        .prefix(name),
                )
                .changed();
        }
    });
    changed
}
