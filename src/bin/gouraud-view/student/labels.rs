//! What the UI paints over the panes of `--shader`.

use gouraud::lang::Texts;

use super::StudentPane;

/// What the UI paints over the panes of `--shader`: each pane's label, and where the student
/// has no picture, grey over their pane (with the reason) and over the difference (which
/// would otherwise be black, as for no difference).
pub struct PaneLabels {
    labels: Vec<(crate::panes::PaneRect, String)>,
    /// The student's pane, when it has no picture, and why.
    no_picture: Option<(crate::panes::PaneRect, Vec<String>)>,
    no_difference: Option<crate::panes::PaneRect>,
}

/// The grey a student's pane without a picture shows (no scene's background is exactly it
/// by chance alone; the message says why anyway).
pub const NO_PICTURE_GREY: u8 = 96;

impl PaneLabels {
    pub fn new(panes: &crate::panes::Panes, student: &StudentPane, texts: &Texts) -> PaneLabels {
        use crate::panes::PaneMode;
        let mut labels = Vec::new();
        let mut no_picture = None;
        let mut no_difference = None;
        for pane in &panes.panes {
            let label = match pane.mode {
                PaneMode::Shading(m) => texts.get(
                    "view-pane-lecture",
                    &[("mode", gouraud::scene::mode_name(m).to_string())],
                ),
                PaneMode::Student => {
                    if !student.has_picture() {
                        no_picture = Some((pane.rect, student.status_lines(texts)));
                    }
                    texts.get("view-pane-yours", &[("file", student.name())])
                }
                PaneMode::StudentDiff => {
                    if !student.has_picture() {
                        no_difference = Some(pane.rect);
                    }
                    texts.get(
                        "view-pane-difference",
                        &[("scale", crate::panes::DIFF_SCALE.to_string())],
                    )
                }
                PaneMode::Diff => "diff".to_string(),
            };
            labels.push((pane.rect, label));
        }
        PaneLabels {
            labels,
            no_picture,
            no_difference,
        }
    }

    /// What it shows, for the UI's reuse check.
    pub fn text(&self) -> Vec<String> {
        let mut lines: Vec<String> = self.labels.iter().map(|(_, l)| l.clone()).collect();
        if let Some((_, why)) = &self.no_picture {
            lines.extend(why.iter().cloned());
        }
        lines
    }

    pub fn paint(&self, ctx: &egui::Context, pixels_per_point: f32) {
        let painter = ctx.layer_painter(egui::LayerId::background());
        let area = |rect| crate::paint::pane_area(rect, pixels_per_point);
        let grey = egui::Color32::from_gray(NO_PICTURE_GREY);
        if let Some(rect) = self.no_difference {
            painter.rect_filled(area(rect), 0.0, grey);
        }
        if let Some((rect, why)) = &self.no_picture {
            let area = area(*rect);
            painter.rect_filled(area, 0.0, grey);
            let text = why.join("\n");
            let galley = painter.layout(
                text,
                egui::FontId::monospace(11.0),
                egui::Color32::WHITE,
                (area.width() - 12.0).max(10.0),
            );
            painter.galley(
                area.min + egui::vec2(6.0, 6.0),
                galley,
                egui::Color32::WHITE,
            );
        }
        for (rect, label) in &self.labels {
            // In the strip above the pane.
            let at = egui::pos2(area(*rect).min.x, 0.0) + egui::vec2(6.0, 3.0);
            let galley = painter.layout_no_wrap(
                label.clone(),
                egui::FontId::proportional(12.0),
                egui::Color32::WHITE,
            );
            let back = egui::Rect::from_min_size(at, galley.size()).expand(2.0);
            painter.rect_filled(back, 2.0, egui::Color32::from_black_alpha(160));
            painter.galley(at, galley, egui::Color32::WHITE);
        }
    }
}
