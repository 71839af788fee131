//! The UI's part of a frame: the difference panes' pictures, what is painted over the panes,
//! the panel and its edits; or the last UI frame again where nothing it shows changed.

use winit::event_loop::ActiveEventLoop;

use super::App;
use super::probe::{PaneMarks, probe_text};
use super::screen::gfx;
use crate::keys::Action;
use crate::paint::{paint_arrows, paint_probe, paint_strip, pane_area};
use crate::panel::{self, PanelActions, PanelInfo};
use crate::panes::{PaneRect, label_id};
use crate::student::PaneLabels;
use crate::ui::UiKey;
use crate::view::View;

/// What the UI paints over the panes.
struct OverPanes {
    /// The difference panes' pictures (and the student's), texel for texel.
    pictures: Vec<(PaneRect, egui::TextureId)>,
    /// A split's strip: each pane's columns and label, as the headless figure names it.
    strip: Vec<(PaneRect, String)>,
    /// A student's panes are named by their own labels.
    labels: Option<PaneLabels>,
    marks: Vec<PaneMarks>,
}

impl OverPanes {
    /// What it shows, for the UI's reuse check.
    fn text(&self) -> Vec<String> {
        let shown = vec![format!("{:?}", self.marks), format!("{:?}", self.strip)];
        let labels = self.labels.as_ref().map(PaneLabels::text);
        [shown, labels.unwrap_or_default()].concat()
    }

    fn paint(&self, ctx: &egui::Context) {
        let ppp = ctx.pixels_per_point();
        let painter = ctx.layer_painter(egui::LayerId::background());
        for (rect, id) in &self.pictures {
            let mesh = gouraud::vk::exact_image_mesh(*id, pane_area(*rect, ppp));
            painter.add(egui::Shape::mesh(mesh));
        }
        paint_strip(ctx, &self.strip, self.labels.is_none(), ppp);
        if let Some(labels) = &self.labels {
            labels.paint(ctx, ppp);
        }
        for pane in &self.marks {
            if let Some(marks) = &pane.marks {
                paint_probe(ctx, pane.rect, marks, ppp);
                paint_arrows(ctx, pane.rect, &pane.arrows, ppp);
            }
        }
    }
}

impl App {
    /// Runs the UI: the difference panes' pictures, then the panel, whose edits are applied;
    /// or, where nothing it shows changed, keeps its last frame. False when an edit changed
    /// the scene or the panes (the frame is drawn again); true: draw `Ui::last_frame`.
    pub(super) fn run_ui(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<bool> {
        let camera = self.frame_camera();
        let Some(screen) = self.screen.as_mut() else {
            return Ok(false);
        };
        let (stage, texts) = (&mut self.stage, &self.texts);
        let pictures = stage.pictures(&mut screen.gfx, camera)?;
        let marks = self
            .probed
            .as_ref()
            .map_or_else(Vec::new, |p| p.marks(&stage.panes));
        let student = stage.student.as_ref();
        // A split's strip, where the headless figure names each pane; a student's panes are
        // named by their own labels.
        let split = stage.panes.is_split();
        let label = |mode| label_id(mode).map_or_else(String::new, |id| texts.get(id, &[]));
        let strip = stage.panes.panes.iter().filter(|_| split);
        let over = OverPanes {
            pictures,
            strip: strip.map(|p| (p.rect, label(p.mode))).collect(),
            labels: student
                .filter(|_| split)
                .map(|s| PaneLabels::new(&stage.panes, s, texts)),
            marks,
        };
        let info = PanelInfo {
            variants: stage.panes.variants(),
            triangles: stage.panes.frame_triangles(),
            frame_ms: self.timing.panel_ms,
            meshes: &stage.meshes,
            probe: self.probed.as_ref().map(|p| probe_text(&p.probe, texts)),
            texts,
            overlays: stage.overlays,
            overlay_notes: screen.gfx.overlay_notes(),
            student: student.map(|s| s.status_lines(texts)),
        };
        let key = UiKey {
            scene: stage.view.scene.clone(),
            panel_shown: self.panel_shown,
            text: [info.text(), over.text()].concat(),
            images: over.pictures.clone(),
        };
        if screen.ui.reusable(&key).is_some() {
            return Ok(true);
        }
        let before = stage.view.clone();
        let shown = self.panel_shown;
        let view = &mut stage.view;
        let mut actions = PanelActions::default();
        let textures = screen.ui.run(&screen.window, key, |root| {
            over.paint(root.ctx());
            if shown {
                actions = panel::show(root, view, &info);
            }
        });
        self.redraw |= screen.ui.wants_repaint;
        screen.gfx.update_ui_textures(textures)?;
        self.take_panel(event_loop, before, actions)
    }

    /// The panel's edits of the working scene (`before`: the view before them) and its
    /// buttons. False when the cameras (eye-space lights) or the panes themselves are new.
    fn take_panel(
        &mut self,
        event_loop: &ActiveEventLoop,
        before: View,
        actions: PanelActions,
    ) -> anyhow::Result<bool> {
        let edited = self.stage.take_edit(before, gfx(&mut self.screen))?;
        if edited {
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
            self.stage.set_overlays(overlays, gfx(&mut self.screen))?;
        }
        Ok(!(edited || actions.reset_view || actions.toggle_split))
    }
}
