//! The UI's part of a frame: the difference panes' pictures, the panel and its edits, the
//! probe's marks; or the last UI frame again where nothing it shows changed.

use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::keys::Action;
use crate::panel::{self, PanelActions, PanelInfo};
use crate::ui::UiKey;

impl App {
    /// Runs the UI: the difference panes' pictures, then the panel, whose edits are applied;
    /// or, where nothing it shows changed, keeps its last frame. False when an edit changed
    /// the scene or the panes (the frame is drawn again); true: draw `Ui::last_frame`.
    pub(super) fn run_ui(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<bool> {
        let student_scene = self.student.is_some().then(|| {
            let mut scene = self.view.scene.clone();
            scene.camera = self.frame_camera();
            scene
        });
        let student_rect = self
            .panes
            .panes
            .iter()
            .find(|p| p.mode == crate::panes::PaneMode::Student)
            .map(|p| p.rect);
        let picture = match (self.student.as_mut(), student_scene, student_rect) {
            (Some(student), Some(scene), Some(r)) => student.picture(&scene, r.width, r.height),
            _ => None,
        };
        let gfx = self.gfx.as_mut().expect("started");
        let differences = gfx.difference_images(&self.panes, picture)?;
        let labels = self
            .student
            .as_ref()
            .filter(|_| self.panes.is_split())
            .map(|s| crate::student::PaneLabels::new(&self.panes, s, &self.texts));
        let gfx_notes = gfx.overlay_notes();
        let marks = self.probe_marks();
        // A split's strip: each pane's columns and label, as the headless figure names it.
        let strip: Vec<(crate::panes::PaneRect, String)> = if self.panes.is_split() {
            self.panes
                .panes
                .iter()
                .map(|p| {
                    let label = crate::panes::label_id(p.mode)
                        .map_or_else(String::new, |id| self.texts.get(id, &[]));
                    (p.rect, label)
                })
                .collect()
        } else {
            Vec::new()
        };
        let (Some(ui), Some(window)) = (self.ui.as_mut(), self.window.as_ref()) else {
            return Ok(false);
        };
        let info = PanelInfo {
            variants: self.panes.variants(),
            triangles: self.panes.frame_triangles(),
            frame_ms: self.panel_ms,
            meshes: &self.meshes,
            probe: self
                .probed
                .as_ref()
                .map(|p| super::probe::probe_text(&p.probe, &self.texts)),
            texts: &self.texts,
            overlays: self.overlays,
            overlay_notes: gfx_notes,
            student: self.student.as_ref().map(|s| s.status_lines(&self.texts)),
        };
        let key = UiKey {
            scene: self.view.scene.clone(),
            panel_shown: self.panel_shown,
            text: [
                info.text(),
                vec![format!("{marks:?}"), format!("{strip:?}")],
                labels.as_ref().map(|l| l.text()).unwrap_or_default(),
            ]
            .concat(),
            images: differences
                .iter()
                .map(|(r, id)| (r.x, r.width, r.height, *id))
                .collect(),
        };
        if ui.reusable(&key).is_some() {
            return Ok(true);
        }
        let before = self.view.clone();
        let shown = self.panel_shown;
        let view = &mut self.view;
        let mut actions = PanelActions::default();
        let textures = ui.run(window, key, |root| {
            let ppp = root.ctx().pixels_per_point();
            let painter = root.ctx().layer_painter(egui::LayerId::background());
            for (rect, id) in &differences {
                let area = egui::Rect::from_min_size(
                    egui::pos2(rect.x as f32 / ppp, rect.y as f32 / ppp),
                    egui::vec2(rect.width as f32 / ppp, rect.height as f32 / ppp),
                );
                painter.add(egui::Shape::mesh(gouraud::vk::exact_image_mesh(*id, area)));
            }
            // A student's panes are named by their own labels.
            crate::panel::paint_strip(root.ctx(), &strip, labels.is_none(), ppp);
            if let Some(labels) = &labels {
                labels.paint(root.ctx(), ppp);
            }
            for pane in &marks {
                if let Some(marks) = &pane.marks {
                    crate::panel::paint_probe(root.ctx(), pane.rect, marks, ppp);
                    crate::panel::paint_arrows(root.ctx(), pane.rect, &pane.arrows, ppp);
                }
            }
            if shown {
                actions = panel::show(root, view, &info);
            }
        });
        if ui.wants_repaint {
            self.redraw = true;
        }
        let gfx = self.gfx.as_mut().expect("started");
        gfx.update_ui_textures(textures)?;
        let edited = self.view.scene != before.scene;
        if edited {
            if self.view.differs_in_light_places_only(&before.scene) {
                self.panes.sync_lights(&self.view.scene);
            } else if !self
                .panes
                .take_constants(&before.scene, &self.view.scene, &self.meshes)
            {
                self.rebuild(before)?;
            }
            self.redraw = true;
            self.update_title();
        }
        if actions.save {
            self.key(event_loop, Action::SaveScene)?;
        }
        if actions.reset_view {
            self.key(event_loop, Action::ResetView)?;
        }
        if actions.toggle_split {
            self.key(event_loop, Action::ToggleSplit)?;
        }
        if let Some(overlays) = actions.overlays {
            self.overlays = overlays;
            self.apply_overlays()?;
        }
        // After an edit, the cameras (eye-space lights) or the panes themselves are new.
        Ok(!(edited || actions.reset_view || actions.toggle_split))
    }
}
