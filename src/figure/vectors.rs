//! The lecture's figure of Phong's model at a probed point (`render --overlay vectors
//! --pixel X,Y`): N, V, and for each light L and R (and H with Blinn's model) as arrows from
//! the point, each kind in a colour of its own with its name, Φ beside L and α beside R (or
//! H), drawn over the rendered image on the CPU.
//!
//! The arrows are the probe's own unit vectors (`probe::SurfaceProbe`), in eye space, drawn
//! from the point with a length that spans `ARROW_FRACTION` of the image's smaller side
//! where a vector lies across the view, and projected by the scene's own projection, so
//! their foreshortening shows where they point. V always points along the ray to the eye and
//! projects onto the point itself: it, and any vector within `END_ON` pixels of pointing
//! along the ray, is drawn end-on as the diagram convention has it: a ring with a dot (⊙,
//! towards the eye) or a cross (⊗, away from it). The figure is a diagram over the picture:
//! never hidden by the surface, and only the pixels of its arrows and labels change.

use glam::{DMat4, DVec2, DVec3, DVec4};
use image::RgbImage;

use super::text;
use crate::probe::SurfaceProbe;

/// Where on the probed triangle the vectors are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// The surface point at the pixel centre, with the interpolated normal (what per-fragment
    /// shading evaluates).
    Fragment,
    /// One of the triangle's vertices, 0 to 2 in its order (what Gouraud shading evaluates;
    /// 2 is the one flat shading takes).
    Vertex(usize),
}

impl At {
    /// "fragment", or a vertex "0", "1", "2".
    pub fn parse(text: &str) -> Option<At> {
        match text.trim() {
            "fragment" => Some(At::Fragment),
            k @ ("0" | "1" | "2") => k.parse().ok().map(At::Vertex),
            _ => None,
        }
    }
}

/// The colours of the arrows, one per kind of vector (sRGB bytes as the PNG stores them).
pub mod style {
    /// N: cyan, as the normals overlay.
    pub const N: [u8; 3] = [0, 255, 255];
    /// V: white.
    pub const V: [u8; 3] = [255, 255, 255];
    /// L: yellow.
    pub const L: [u8; 3] = [255, 255, 0];
    /// R: orange.
    pub const R: [u8; 3] = [255, 128, 0];
    /// H: green.
    pub const H: [u8; 3] = [0, 255, 0];
}

/// An arrow spans this fraction of the image's smaller side where it lies across the view.
pub const ARROW_FRACTION: f64 = 0.22;
/// An arrow whose projection is shorter than this many pixels is drawn end-on.
pub const END_ON: f64 = 4.0;

/// One vector of the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Vector {
    /// "N", "V", "L", "R", "H", with the light's index where there are several lights.
    pub name: String,
    /// The label drawn: the name, and Φ or α.
    pub label: String,
    /// The arrow's and its label's colour (8-bit RGB).
    pub color: [u8; 3],
    /// Unit, eye space.
    pub direction: DVec3,
}

/// The point (eye space) and its vectors; None where the scene is unlit (no normal).
pub fn vectors(surface: &SurfaceProbe, at: At, blinn: bool) -> Option<(DVec3, Vec<Vector>)> {
    let (point, normal, view, lights) = match at {
        At::Fragment => (
            surface.fragment_position,
            surface.fragment_normal?,
            surface.fragment_view,
            &surface.fragment_lights,
        ),
        At::Vertex(k) => {
            let v = &surface.vertices[k];
            (v.position, v.normal?, v.view, &v.lights)
        }
    };
    let one = |name: &str, label: String, color, direction| Vector {
        name: name.to_string(),
        label,
        color,
        direction,
    };
    let mut out = vec![
        one("N", "N".into(), style::N, normal),
        one("V", "V".into(), style::V, view),
    ];
    let several = lights.len() > 1;
    for l in lights {
        let t = &l.terms;
        let suffix = if several {
            l.light.to_string()
        } else {
            String::new()
        };
        let name = |n: &str| format!("{n}{suffix}");
        out.push(one(
            &name("L"),
            format!("{} Φ={:.1}°", name("L"), l.phi_deg()),
            style::L,
            t.l,
        ));
        let alpha = format!(" α={:.1}°", l.alpha_deg());
        // With Blinn's model the probe's `r` is H, and α is H's; R is drawn too, the
        // lecture's vector.
        let (r, r_label) = if blinn {
            (2.0 * normal * t.n_dot_l - t.l, name("R"))
        } else {
            (t.r, format!("{}{alpha}", name("R")))
        };
        out.push(one(&name("R"), r_label, style::R, r.normalize_or_zero()));
        if blinn {
            let h_label = format!("{}{alpha}", name("H"));
            out.push(one(&name("H"), h_label, style::H, t.r));
        }
    }
    Some((point, out))
}

/// Where an eye-space point lands in the image (pixel units, row 0 at the top, pixel
/// (x, y)'s centre at (x + 0.5, y + 0.5)); None behind the eye.
pub fn project(projection: &DMat4, width: u32, height: u32, p: DVec3) -> Option<DVec2> {
    let clip = *projection * DVec4::from((p, 1.0));
    if clip.w <= 1e-12 * clip.truncate().abs().max_element().max(1.0) {
        return None;
    }
    let ndc = clip.truncate().truncate() / clip.w;
    Some(DVec2::new(
        (ndc.x + 1.0) / 2.0 * width as f64,
        (ndc.y + 1.0) / 2.0 * height as f64,
    ))
}

/// The length of the arrows in eye units at `point`: `ARROW_FRACTION` of the image's smaller
/// side in pixels, at the point's depth.
pub fn arrow_length(projection: &DMat4, width: u32, height: u32, point: DVec3) -> f64 {
    // Perspective: w = -z (the third column's w is -1); orthographic: w = 1.
    let w = if projection.z_axis.w != 0.0 {
        point.z.abs()
    } else {
        1.0
    };
    let pixel = 2.0 * w / (projection.y_axis.y.abs() * height as f64);
    ARROW_FRACTION * width.min(height) as f64 * pixel
}

/// The labels' glyph scale: 1 (8 pixels) below 256 pixels on the smaller side, then one
/// more for each 256.
pub fn label_scale(width: u32, height: u32) -> u32 {
    (width.min(height) / 256).max(1)
}

/// Draws the vectors at `point` over `image` (the render of the scene `projection` is of).
pub fn draw(image: &mut RgbImage, projection: &DMat4, point: DVec3, vectors: &[Vector]) {
    let (width, height) = image.dimensions();
    let Some(origin) = project(projection, width, height, point) else {
        return;
    };
    let length = arrow_length(projection, width, height, point);
    let scale = label_scale(width, height);
    let towards_eye = if projection.z_axis.w != 0.0 {
        (-point).normalize_or_zero()
    } else {
        DVec3::Z
    };
    // Each arrow's 2-D shape, then every outline before any fill so that no arrow's outline
    // covers another's colour.
    let shapes: Vec<(Shape, &Vector)> = vectors
        .iter()
        .map(|v| {
            let tip = project(projection, width, height, point + v.direction * length);
            let shape = match tip {
                Some(tip) if (tip - origin).length() >= END_ON => Shape::Arrow(origin, tip),
                _ => Shape::EndOn(origin, v.direction.dot(towards_eye) >= 0.0),
            };
            (shape, v)
        })
        .collect();
    for (shape, _) in &shapes {
        shape.fill(image, 1.0, text::OUTLINE);
    }
    for (shape, v) in &shapes {
        shape.fill(image, 0.0, v.color);
    }
    // Labels last: beyond each tip, or beside an end-on mark; moved inside the image, and
    // down (then up) past a label already placed, so that none covers another.
    let mut placed: Vec<(f64, f64, f64, f64)> = Vec::new();
    for (shape, v) in &shapes {
        let (w, h) = text::size(&v.label, scale);
        let (w, h) = (w as f64, h as f64);
        let (x, y) = match *shape {
            Shape::Arrow(a, b) => {
                let d = (b - a).normalize();
                let at = b + d * 4.0;
                (
                    if d.x >= 0.0 { at.x } else { at.x - w },
                    if d.y >= 0.0 { at.y } else { at.y - h },
                )
            }
            Shape::EndOn(a, _) => (a.x + RING + 3.0, a.y - RING - h),
        };
        let x = x.min(width as f64 - w).max(0.0);
        let y = y.min(height as f64 - h).max(0.0);
        let overlaps = |y: f64| {
            placed
                .iter()
                .any(|&(px, py, pw, ph)| x < px + pw && px < x + w && y < py + ph && py < y + h)
        };
        let y = (0..placed.len() + 1)
            .flat_map(|k| [y + k as f64 * h, y - k as f64 * h])
            .find(|&y| y >= 0.0 && y + h <= height as f64 && !overlaps(y))
            .unwrap_or(y);
        placed.push((x, y, w, h));
        text::draw(
            image,
            x.round() as i64,
            y.round() as i64,
            &v.label,
            v.color,
            scale,
        );
    }
}

/// An end-on mark's ring radius in pixels.
const RING: f64 = 6.0;
/// Half the width of an arrow's shaft, in pixels.
const SHAFT: f64 = 1.0;
/// The arrowhead's length and half-width, in pixels.
const HEAD: (f64, f64) = (9.0, 4.5);

/// An arrow in pixels, or a vector seen end-on (true: towards the eye).
#[derive(Clone, Copy, Debug)]
enum Shape {
    Arrow(DVec2, DVec2),
    EndOn(DVec2, bool),
}

impl Shape {
    /// Sets every pixel whose centre lies within `grow` pixels of the shape.
    fn fill(&self, image: &mut RgbImage, grow: f64, color: [u8; 3]) {
        let (lo, hi, inside): (DVec2, DVec2, Box<dyn Fn(DVec2) -> bool>) = match *self {
            Shape::Arrow(a, b) => {
                let d = (b - a).normalize();
                let n = d.perp();
                let head = HEAD.0.min((b - a).length() * 0.6);
                let base = b - d * head;
                let (c1, c2) = (base + n * HEAD.1, base - n * HEAD.1);
                let reach = HEAD.1 + grow + 1.0;
                (
                    a.min(b) - DVec2::splat(reach),
                    a.max(b) + DVec2::splat(reach),
                    Box::new(move |p| {
                        distance_to_segment(p, a, base) <= SHAFT + grow
                            || in_triangle(p, b, c1, c2, grow)
                    }),
                )
            }
            Shape::EndOn(a, towards) => (
                a - DVec2::splat(RING + grow + 1.0),
                a + DVec2::splat(RING + grow + 1.0),
                Box::new(move |p| {
                    let r = (p - a).length();
                    let ring = (r - RING).abs() <= 0.75 + grow;
                    let centre = if towards {
                        r <= 1.5 + grow
                    } else {
                        // A cross inside the ring.
                        let q = (p - a).abs();
                        r <= RING && (q.x - q.y).abs() <= 0.75 + grow
                    };
                    ring || centre
                }),
            ),
        };
        let (w, h) = image.dimensions();
        let x0 = lo.x.floor().max(0.0) as i64;
        let y0 = lo.y.floor().max(0.0) as i64;
        let x1 = (hi.x.ceil() as i64).min(w as i64 - 1);
        let y1 = (hi.y.ceil() as i64).min(h as i64 - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                if inside(DVec2::new(x as f64 + 0.5, y as f64 + 0.5)) {
                    text::put(image, x, y, color);
                }
            }
        }
    }
}

fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).length()
}

/// Whether `p` lies inside the triangle, or within `grow` pixels of it.
fn in_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2, grow: f64) -> bool {
    let side = |u: DVec2, v: DVec2| (v - u).perp_dot(p - u);
    let (s1, s2, s3) = (side(a, b), side(b, c), side(c, a));
    let inside = (s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) || (s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0);
    inside
        || (grow > 0.0
            && (distance_to_segment(p, a, b) <= grow
                || distance_to_segment(p, b, c) <= grow
                || distance_to_segment(p, c, a) <= grow))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_parse() {
        assert_eq!(At::parse("fragment"), Some(At::Fragment));
        assert_eq!(At::parse(" 2 "), Some(At::Vertex(2)));
        assert_eq!(At::parse("3"), None);
    }

    #[test]
    fn an_arrow_fills_its_shaft_and_head_and_nothing_far_from_them() {
        let mut image = RgbImage::new(60, 40);
        let (a, b) = (DVec2::new(10.5, 20.5), DVec2::new(50.5, 20.5));
        Shape::Arrow(a, b).fill(&mut image, 0.0, [255, 0, 0]);
        for (x, y, p) in image.enumerate_pixels() {
            let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            if p.0 != [0, 0, 0] {
                assert!(distance_to_segment(c, a, b) <= HEAD.1 + 0.01, "{x},{y}");
            }
        }
        // The shaft's pixels along the line, the head wider near the tip.
        assert_eq!(image.get_pixel(20, 20).0, [255, 0, 0]);
        assert_eq!(image.get_pixel(20, 23).0, [0, 0, 0]);
        assert_eq!(image.get_pixel(45, 22).0, [255, 0, 0]);
    }
}
