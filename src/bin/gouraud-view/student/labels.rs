//! What the UI paints over the panes of `--shader`.

use egui::{Color32, FontId, vec2};
use gouraud::lang::Texts;

use super::StudentPane;
use crate::panes::{DIFF_SCALE, PaneMode, PaneRect, Panes};

/// What the UI paints over the panes of `--shader`: each pane's label, and where the student
/// has no picture, grey over their pane (with the reason) and over the difference (which
/// would otherwise be black, as for no difference).
pub struct PaneLabels {
    labels: Vec<(PaneRect, String)>,
    /// The student's pane, when it has no picture, and why.
    no_picture: Option<(PaneRect, Vec<String>)>,
    no_difference: Option<PaneRect>,
}

/// The grey a student's pane without a picture shows (no scene's background is exactly it
/// by chance alone; the message says why anyway).
pub const NO_PICTURE_GREY: u8 = 96;

impl PaneLabels {
    pub fn new(panes: &Panes, student: &StudentPane, texts: &Texts) -> PaneLabels {
        let mut labels = Vec::new();
        let mut no_picture = None;
        let mut no_difference = None;
        for pane in &panes.panes {
            let label = match pane.mode {
                PaneMode::Shading(_) => {
                    texts.get("view-pane-lecture", &[("mode", pane.mode.name().into())])
                }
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
                    texts.get("view-pane-difference", &[("scale", DIFF_SCALE.to_string())])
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
        let why = self.no_picture.iter().flat_map(|(_, why)| why);
        let labels = self.labels.iter().map(|(_, label)| label);
        labels.chain(why).cloned().collect()
    }

    pub fn paint(&self, ctx: &egui::Context, pixels_per_point: f32) {
        let painter = ctx.layer_painter(egui::LayerId::background());
        let area = |rect| crate::paint::pane_area(rect, pixels_per_point);
        let grey = Color32::from_gray(NO_PICTURE_GREY);
        if let Some(rect) = self.no_difference {
            painter.rect_filled(area(rect), 0.0, grey);
        }
        if let Some((rect, why)) = &self.no_picture {
            let area = area(*rect);
            painter.rect_filled(area, 0.0, grey);
            let text = why.join("\n");
            let wrap = (area.width() - 12.0).max(10.0);
            let galley = painter.layout(text, FontId::monospace(11.0), Color32::WHITE, wrap);
            painter.galley(area.min + vec2(6.0, 6.0), galley, Color32::WHITE);
        }
        for (rect, label) in &self.labels {
            // In the strip above the pane.
            let at = egui::pos2(area(*rect).min.x, 0.0) + vec2(6.0, 3.0);
            let font = FontId::proportional(12.0);
            let galley = painter.layout_no_wrap(label.clone(), font, Color32::WHITE);
            let back = egui::Rect::from_min_size(at, galley.size()).expand(2.0);
            painter.rect_filled(back, 2.0, Color32::from_black_alpha(160));
            painter.galley(at, galley, Color32::WHITE);
        }
    }
}
