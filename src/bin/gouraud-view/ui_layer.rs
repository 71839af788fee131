//! A UI frame cut in two for drawing: the primitives of the panel beside the view, drawn into
//! the frame's layer only when the UI frame changes (`render::Layer`), and the rest (the
//! strip's labels, the probe's marks, the difference panes' pictures), drawn in every frame's
//! last render pass over the scene. The cut changes no pixel: a primitive goes to the layer
//! only if every pixel it can touch lies in the panel's rectangle, and only if nothing drawn
//! before it that stays can touch that rectangle (else there is no layer). The layer is copied
//! in before the last pass, so what stays and is drawn after it lands over the same pixels.

use ash::vk::Rect2D;
use egui::epaint::{ClippedPrimitive, Primitive};

/// The pixels a primitive can touch, as egui-ash-renderer draws it at `pixels_per_point`
/// in a `screen` of that many pixels: its scissor (computed as the renderer does) within
/// its vertices' bounds widened by a pixel. None: none.
fn touched(p: &ClippedPrimitive, pixels_per_point: f32, screen: [f32; 2]) -> Option<[i64; 4]> {
    let Primitive::Mesh(mesh) = &p.primitive else {
        return None;
    };
    let c = p.clip_rect;
    let clip_x = c.min.x * pixels_per_point;
    let clip_y = c.min.y * pixels_per_point;
    let clip_w = c.max.x * pixels_per_point - clip_x;
    let clip_h = c.max.y * pixels_per_point - clip_y;
    let sx = i64::from((clip_x as i32).max(0));
    let sy = i64::from((clip_y as i32).max(0));
    let scissor = [
        sx,
        sy,
        sx + i64::from(clip_w.min(screen[0]) as u32),
        sy + i64::from(clip_h.min(screen[1]) as u32),
    ];
    let mut bounds = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
    for v in &mesh.vertices {
        bounds[0] = bounds[0].min(v.pos.x);
        bounds[1] = bounds[1].min(v.pos.y);
        bounds[2] = bounds[2].max(v.pos.x);
        bounds[3] = bounds[3].max(v.pos.y);
    }
    if mesh.indices.is_empty() || !bounds.iter().all(|b| b.is_finite()) {
        return None;
    }
    let area = [
        scissor[0].max((bounds[0] * pixels_per_point).floor() as i64 - 1),
        scissor[1].max((bounds[1] * pixels_per_point).floor() as i64 - 1),
        scissor[2].min((bounds[2] * pixels_per_point).ceil() as i64 + 1),
        scissor[3].min((bounds[3] * pixels_per_point).ceil() as i64 + 1),
    ];
    (area[0] < area[2] && area[1] < area[3]).then_some(area)
}

/// `primitives` as (the layer's, the rest), both in their order, for a layer over `rect` of a
/// `screen`; None where no primitive can go to the layer without changing a pixel.
pub fn split(
    primitives: &[ClippedPrimitive],
    pixels_per_point: f32,
    screen: [u32; 2],
    rect: Rect2D,
) -> Option<(Vec<ClippedPrimitive>, Vec<ClippedPrimitive>)> {
    let r = [
        i64::from(rect.offset.x),
        i64::from(rect.offset.y),
        i64::from(rect.offset.x) + i64::from(rect.extent.width),
        i64::from(rect.offset.y) + i64::from(rect.extent.height),
    ];
    let screen = [screen[0] as f32, screen[1] as f32];
    let (mut layer, mut rest) = (Vec::new(), Vec::new());
    // A primitive that stays and can touch the rectangle: none of the layer's may follow.
    let mut over_rect = false;
    for p in primitives {
        let area = touched(p, pixels_per_point, screen);
        let exact_image = match &p.primitive {
            Primitive::Mesh(m) => matches!(m.texture_id, egui::TextureId::User(_)),
            Primitive::Callback(_) => true,
        };
        let inside =
            area.is_some_and(|a| a[0] >= r[0] && a[1] >= r[1] && a[2] <= r[2] && a[3] <= r[3]);
        if inside && !exact_image {
            if over_rect {
                return None;
            }
            layer.push(p.clone());
        } else {
            over_rect |= match area {
                Some(a) => a[0] < r[2] && r[0] < a[2] && a[1] < r[3] && r[1] < a[3],
                // A callback's pixels are unknown; an empty mesh draws none.
                None => matches!(p.primitive, Primitive::Callback(_)),
            };
            rest.push(p.clone());
        }
    }
    (!layer.is_empty()).then_some((layer, rest))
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

    #[test]
    fn the_panels_primitives_go_to_the_layer_in_order() {
        let panel_clip = Rect::from_min_max(pos2(60.0, 0.0), pos2(100.0, 10.0));
        let prims = vec![
            quad(0.0, 50.0, everywhere(), FONT), // a label left of the panel (pixels 0..51)
            quad(60.0, 100.0, panel_clip, FONT), // the panel's fill
            quad(70.0, 80.0, panel_clip, FONT),  // a widget on it
            quad(10.0, 20.0, everywhere(), FONT), // a mark after it
        ];
        let (layer, rest) = split(&prims, 1.0, SCREEN, panel()).expect("a layer");
        assert_eq!(layer.len(), 2);
        assert_eq!(layer[0].clip_rect, prims[1].clip_rect);
        assert_eq!(rest.len(), 2);
        // Order kept within each part.
        let x = |p: &ClippedPrimitive| match &p.primitive {
            Primitive::Mesh(m) => m.vertices[0].pos.x,
            Primitive::Callback(_) => f32::NAN,
        };
        assert_eq!(
            [x(&layer[0]), x(&layer[1]), x(&rest[0]), x(&rest[1])],
            [60.0, 70.0, 0.0, 10.0]
        );
    }

    #[test]
    fn something_drawn_before_over_the_panel_means_no_layer() {
        let panel_clip = Rect::from_min_max(pos2(60.0, 0.0), pos2(100.0, 10.0));
        // Its vertices end at 59.5: widened by a pixel, it may touch column 60.
        let prims = vec![
            quad(0.0, 59.5, everywhere(), FONT),
            quad(60.0, 100.0, panel_clip, FONT),
        ];
        assert!(split(&prims, 1.0, SCREEN, panel()).is_none());
        // Its scissor keeps it left of the panel.
        let left = Rect::from_min_max(Pos2::ZERO, pos2(58.0, 10.0));
        let prims = vec![
            quad(0.0, 80.0, left, FONT),
            quad(60.0, 100.0, panel_clip, FONT),
        ];
        assert!(split(&prims, 1.0, SCREEN, panel()).is_some());
    }

    #[test]
    fn what_can_reach_outside_the_panel_or_shows_an_exact_image_stays() {
        let wide = Rect::from_min_max(pos2(50.0, 0.0), pos2(100.0, 10.0));
        let panel_clip = Rect::from_min_max(pos2(60.0, 0.0), pos2(100.0, 10.0));
        let prims = vec![
            quad(55.0, 100.0, wide, FONT),
            quad(60.0, 100.0, panel_clip, TextureId::User(0)),
        ];
        assert!(split(&prims, 1.0, SCREEN, panel()).is_none());
        // At 2 pixels a point the panel's 20 points are 40 pixels.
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
