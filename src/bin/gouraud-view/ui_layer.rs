//! A UI frame cut in two for drawing: what it draws over the panel's columns (the panel,
//! and the edges of what reaches into them), drawn into the frame's layer only when the UI
//! frame changes (`render::Layer`) and copied over those columns; and what it draws left of
//! them (the strip's labels, the probe's marks, the difference panes' pictures), drawn in
//! every frame's last render pass over the panes. The cut changes no pixel: the layer draws
//! every primitive that can touch the panel's columns, in order, as the last pass would;
//! the last pass draws every primitive that can touch the rest, with its scissor stopped at
//! the panel's edge (checked to be exactly the renderer's scissor there), so nothing it draws
//! lands on the copy. What the panel's columns held before is the frame's background in the
//! layer and undefined in a composed frame's image (nothing is copied there): the panel's
//! opaque fill covers it either way.

use ash::vk::Rect2D;
use egui::epaint::{ClippedPrimitive, Primitive};

/// The pixels a primitive can touch, as egui-ash-renderer draws it at `pixels_per_point`
/// in a `screen` of that many pixels: its scissor (computed as the renderer does) within
/// its vertices' bounds widened by a pixel. None: none.
fn touched(p: &ClippedPrimitive, pixels_per_point: f32, screen: [f32; 2]) -> Option<[i64; 4]> {
    let Primitive::Mesh(mesh) = &p.primitive else {
        return None;
    };
    let scissor = scissor(p.clip_rect, pixels_per_point, screen);
    let bounds = mesh.calc_bounds();
    if mesh.indices.is_empty() || !bounds.is_finite() {
        return None;
    }
    let area = [
        scissor[0].max((bounds.min.x * pixels_per_point).floor() as i64 - 1),
        scissor[1].max((bounds.min.y * pixels_per_point).floor() as i64 - 1),
        scissor[2].min((bounds.max.x * pixels_per_point).ceil() as i64 + 1),
        scissor[3].min((bounds.max.y * pixels_per_point).ceil() as i64 + 1),
    ];
    (area[0] < area[2] && area[1] < area[3]).then_some(area)
}

/// The scissor egui-ash-renderer sets for clip rectangle `c` at `pixels_per_point` on a
/// `screen` of that many pixels, as [x0, y0, x1, y1].
fn scissor(c: egui::Rect, pixels_per_point: f32, screen: [f32; 2]) -> [i64; 4] {
    let clip_x = c.min.x * pixels_per_point;
    let clip_y = c.min.y * pixels_per_point;
    let clip_w = c.max.x * pixels_per_point - clip_x;
    let clip_h = c.max.y * pixels_per_point - clip_y;
    let x = i64::from((clip_x as i32).max(0));
    let y = i64::from((clip_y as i32).max(0));
    [
        x,
        y,
        x + i64::from(clip_w.min(screen[0]) as u32),
        y + i64::from(clip_h.min(screen[1]) as u32),
    ]
}

/// `primitives` as (the layer's, the rest's), each in their order, for a layer over `rect`,
/// the columns from `rect`'s left edge to the right edge of a `screen` of that many pixels;
/// None where that cut cannot be made without changing a pixel (then the last pass draws
/// them all).
pub fn split(
    primitives: &[ClippedPrimitive],
    pixels_per_point: f32,
    screen: [u32; 2],
    rect: Rect2D,
) -> Option<(Vec<ClippedPrimitive>, Vec<ClippedPrimitive>)> {
    let edge = i64::from(rect.offset.x);
    let right_columns = rect.offset.y == 0
        && rect.extent.height == screen[1]
        && i64::from(rect.extent.width) + edge == i64::from(screen[0]);
    if !right_columns || edge <= 0 || pixels_per_point <= 0.0 {
        return None;
    }
    let screen = [screen[0] as f32, screen[1] as f32];
    let (mut layer, mut rest) = (Vec::new(), Vec::new());
    for p in primitives {
        let Primitive::Mesh(mesh) = &p.primitive else {
            return None;
        };
        let Some(area) = touched(p, pixels_per_point, screen) else {
            // Draws nothing.
            continue;
        };
        let (left, over) = (area[0] < edge, area[2] > edge);
        if over {
            // The exact images are the last pass's renderer's only.
            if matches!(mesh.texture_id, egui::TextureId::User(_)) {
                return None;
            }
            layer.push(p.clone());
        }
        if left && over {
            let mut stopped = p.clone();
            stopped.clip_rect.max.x = edge as f32 / pixels_per_point;
            let (was, now) = (
                scissor(p.clip_rect, pixels_per_point, screen),
                scissor(stopped.clip_rect, pixels_per_point, screen),
            );
            if [now[0], now[1], now[3]] != [was[0], was[1], was[3]] || now[2] != edge {
                return None;
            }
            rest.push(stopped);
        } else if left {
            rest.push(p.clone());
        }
    }
    (!layer.is_empty()).then_some((layer, rest))
}

/// Whether two cuts' layers draw the same (the same meshes, clip rectangles and textures, in
/// the same order; callbacks never compare equal).
pub fn same(a: &[ClippedPrimitive], b: &[ClippedPrimitive]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.clip_rect == y.clip_rect
                && matches!((&x.primitive, &y.primitive),
                    (Primitive::Mesh(m), Primitive::Mesh(n)) if m == n)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ash::vk::{Extent2D, Offset2D};
    use egui::{Color32, Mesh, Pos2, Rect, TextureId, pos2};

    fn quad(x0: f32, x1: f32, clip: Rect, texture: TextureId) -> ClippedPrimitive {
        let mut mesh = Mesh::with_texture(texture);
        let uv = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
        mesh.add_rect_with_uv(
            Rect::from_min_max(pos2(x0, 0.0), pos2(x1, 10.0)),
            uv,
            Color32::WHITE,
        );
        ClippedPrimitive {
            clip_rect: clip,
            primitive: Primitive::Mesh(mesh),
        }
    }

    /// A 100 x 10 screen with the layer over columns 60..100.
    fn panel() -> Rect2D {
        Rect2D {
            offset: Offset2D { x: 60, y: 0 },
            extent: Extent2D {
                width: 40,
                height: 10,
            },
        }
    }

    const SCREEN: [u32; 2] = [100, 10];
    const FONT: TextureId = TextureId::Managed(0);

    fn everywhere() -> Rect {
        Rect::from_min_max(Pos2::ZERO, pos2(100.0, 10.0))
    }

    fn x0(p: &ClippedPrimitive) -> f32 {
        match &p.primitive {
            Primitive::Mesh(m) => m.vertices[0].pos.x,
            Primitive::Callback(_) => f32::NAN,
        }
    }

    #[test]
    fn the_panels_primitives_go_to_the_layer_and_the_rest_to_the_last_pass_in_order() {
        let panel_clip = Rect::from_min_max(pos2(60.0, 0.0), pos2(100.0, 10.0));
        let prims = vec![
            quad(0.0, 50.0, everywhere(), FONT), // a label left of the panel (pixels 0..51)
            quad(60.0, 100.0, panel_clip, FONT), // the panel's fill
            quad(70.0, 80.0, panel_clip, FONT),  // a widget on it
            quad(10.0, 20.0, everywhere(), FONT), // a mark after it
        ];
        let (layer, rest) = split(&prims, 1.0, SCREEN, panel()).expect("a layer");
        assert_eq!(
            layer.iter().chain(&rest).map(x0).collect::<Vec<_>>(),
            [60.0, 70.0, 0.0, 10.0]
        );
        assert_eq!(rest[0].clip_rect, everywhere());
    }

    #[test]
    fn what_reaches_over_the_edge_is_drawn_in_both_the_last_pass_stopped_at_the_edge() {
        let panel_clip = Rect::from_min_max(pos2(60.0, 0.0), pos2(100.0, 10.0));
        // Its vertices end at 59.5: widened by a pixel, it may touch column 60.
        let prims = vec![
            quad(0.0, 59.5, everywhere(), FONT),
            quad(60.0, 100.0, panel_clip, FONT),
        ];
        let (layer, rest) = split(&prims, 1.0, SCREEN, panel()).expect("a layer");
        assert_eq!(layer.iter().map(x0).collect::<Vec<_>>(), [0.0, 60.0]);
        assert_eq!(layer[0].clip_rect, everywhere());
        assert_eq!(rest.len(), 1);
        assert_eq!(rest[0].clip_rect.max.x, 60.0);
        // Its scissor keeps it left of the panel: the last pass's only.
        let left = Rect::from_min_max(Pos2::ZERO, pos2(58.0, 10.0));
        let prims = vec![
            quad(0.0, 80.0, left, FONT),
            quad(60.0, 100.0, panel_clip, FONT),
        ];
        let (layer, rest) = split(&prims, 1.0, SCREEN, panel()).expect("a layer");
        assert_eq!((layer.len(), rest.len()), (1, 1));
        assert_eq!(rest[0].clip_rect, left);
    }

    #[test]
    fn an_exact_image_over_the_panel_or_a_layer_not_at_the_right_means_no_cut() {
        let panel_clip = Rect::from_min_max(pos2(60.0, 0.0), pos2(100.0, 10.0));
        let prims = vec![quad(60.0, 100.0, panel_clip, TextureId::User(0))];
        assert!(split(&prims, 1.0, SCREEN, panel()).is_none());
        let prims = vec![quad(60.0, 100.0, panel_clip, FONT)];
        let mut narrow = panel();
        narrow.extent.width = 30;
        assert!(split(&prims, 1.0, SCREEN, narrow).is_none());
    }

    #[test]
    fn at_two_pixels_a_point_the_panels_twenty_points_are_its_forty_pixels() {
        let half = Rect::from_min_max(pos2(30.0, 0.0), pos2(50.0, 5.0));
        let mut small = quad(30.0, 50.0, half, FONT);
        if let Primitive::Mesh(m) = &mut small.primitive {
            for v in &mut m.vertices {
                v.pos.y = v.pos.y.min(5.0);
            }
        }
        let (layer, rest) = split(&[small], 2.0, SCREEN, panel()).expect("a layer");
        assert_eq!((layer.len(), rest.len()), (1, 0));
    }
}
