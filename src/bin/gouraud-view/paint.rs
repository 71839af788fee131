//! What the UI paints over the panes, in window pixels converted to egui's points: a split's
//! labels strip, the probed triangle and point, and the lecture's vectors there.

use egui::{Align, Align2, vec2};

use crate::app::ArrowMark;
use crate::panes::PaneRect;

/// The points `rect` (window pixels) covers at `pixels_per_point`.
pub fn pane_area(rect: PaneRect, pixels_per_point: f32) -> egui::Rect {
    egui::Rect::from_min_size(
        egui::pos2(rect.x as f32, rect.y as f32) / pixels_per_point,
        vec2(rect.width as f32, rect.height as f32) / pixels_per_point,
    )
}

/// An 8-bit colour as egui's.
fn rgb([r, g, b]: [u8; 3]) -> egui::Color32 {
    egui::Color32::from_rgb(r, g, b)
}

/// A painter clipped to `pane`, over the scene, on a layer of its own named `id`.
fn pane_painter(ctx: &egui::Context, pane: PaneRect, id: &str, ppp: f32) -> egui::Painter {
    let layer = egui::LayerId::new(egui::Order::Foreground, egui::Id::new(id));
    ctx.layer_painter(layer)
        .with_clip_rect(pane_area(pane, ppp))
}

/// A split's labels strip: above each pane (`strip`: its rect and label), the headless
/// figure's colours, the label centred (cut to the pane's width); `with_text` false: the
/// strip alone (a student's panes carry their own labels).
pub fn paint_strip(
    ctx: &egui::Context,
    strip: &[(PaneRect, String)],
    with_text: bool,
    pixels_per_point: f32,
) {
    use gouraud::figure::split::{LABEL, STRIP};
    let painter = ctx.layer_painter(egui::LayerId::background());
    for (pane, label) in strip {
        let strip = PaneRect {
            y: 0,
            height: pane.y,
            ..*pane
        };
        let area = pane_area(strip, pixels_per_point);
        painter.rect_filled(area, 0.0, rgb(STRIP));
        if with_text && !label.is_empty() {
            painter.with_clip_rect(area).text(
                area.center(),
                Align2::CENTER_CENTER,
                label,
                egui::FontId::proportional(13.0),
                rgb(LABEL),
            );
        }
    }
}

/// The lecture's vectors at the probed point (`Probed::marks`' arrows), as the headless
/// `--overlay vectors` draws them: each in its colour with a black outline, an arrowhead at
/// the tip, its label (name, Φ or α) beyond it; a vector seen end-on as a ring with a dot
/// (towards the eye) or a cross (away). Clipped to the pane.
pub fn paint_arrows(
    ctx: &egui::Context,
    pane: PaneRect,
    arrows: &[ArrowMark],
    pixels_per_point: f32,
) {
    let painter = pane_painter(ctx, pane, "vectors", pixels_per_point);
    let at = |m: [f32; 2]| egui::pos2(m[0], m[1]) / pixels_per_point;
    let black = egui::Color32::BLACK;
    for outline in [true, false] {
        for a in arrows {
            let colour = if outline { black } else { rgb(a.color) };
            let width = if outline { 4.0 } else { 2.0 };
            let from = at(a.from);
            match a.to {
                Some(to) => {
                    let to = at(to);
                    let d = (to - from).normalized();
                    let side = vec2(-d.y, d.x);
                    let base = to - d * 9.0;
                    painter.line_segment([from, base], egui::Stroke::new(width, colour));
                    let head = vec![to, base + side * 4.5, base - side * 4.5];
                    let stroke = egui::Stroke::new(if outline { 1.5 } else { 0.0 }, black);
                    painter.add(egui::Shape::convex_polygon(head, colour, stroke));
                }
                None => {
                    painter.circle_stroke(from, 6.0, egui::Stroke::new(width, colour));
                    if a.towards_eye {
                        painter.circle_filled(from, if outline { 2.5 } else { 1.5 }, colour);
                    } else {
                        let s = egui::Stroke::new(width * 0.75, colour);
                        for d in [vec2(4.0, 4.0), vec2(4.0, -4.0)] {
                            painter.line_segment([from - d, from + d], s);
                        }
                    }
                }
            }
        }
    }
    for a in arrows {
        let (pos, align) = match a.to {
            Some(to) => {
                let (from, to) = (at(a.from), at(to));
                let d = (to - from).normalized();
                // The label beyond the tip, on the side it points to.
                let side = |v: f32| if v >= 0.0 { Align::Min } else { Align::Max };
                (to + d * 4.0, Align2([side(d.x), side(d.y)]))
            }
            None => (at(a.from) + vec2(9.0, -9.0), Align2::LEFT_BOTTOM),
        };
        let font = egui::FontId::monospace(11.0);
        painter.text(pos + vec2(1.0, 1.0), align, &a.label, font.clone(), black);
        painter.text(pos, align, &a.label, font, rgb(a.color));
    }
}

/// Marks the probed triangle (its edges, its vertices, the last one, flat shading's, filled)
/// and the probed point, over the scene, within its pane: `marks` in window pixels, as
/// `Probed::marks`.
pub fn paint_probe(
    ctx: &egui::Context,
    pane: PaneRect,
    marks: &[[f32; 2]; 4],
    pixels_per_point: f32,
) {
    let painter = pane_painter(ctx, pane, "probe", pixels_per_point);
    let at = |m: &[f32; 2]| egui::pos2(m[0] / pixels_per_point, m[1] / pixels_per_point);
    let yellow = egui::Color32::from_rgb(255, 220, 0);
    let stroke = egui::Stroke::new(2.0, yellow);
    let [a, b, c, pixel] = marks;
    painter.line_segment([at(a), at(b)], stroke);
    painter.line_segment([at(b), at(c)], stroke);
    painter.line_segment([at(c), at(a)], stroke);
    painter.circle_stroke(at(a), 4.0, stroke);
    painter.circle_stroke(at(b), 4.0, stroke);
    painter.circle_filled(at(c), 4.0, yellow);
    let p = at(pixel);
    let cross = egui::Stroke::new(1.0, egui::Color32::WHITE);
    painter.line_segment([p - vec2(6.0, 0.0), p + vec2(6.0, 0.0)], cross);
    painter.line_segment([p - vec2(0.0, 6.0), p + vec2(0.0, 6.0)], cross);
}
