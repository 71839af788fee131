//! The renderer's own pipeline in f64: the same triangles (the prepared meshes, f32 positions
//! and normals as uploaded), the same per-vertex (or per-fragment) lighting, clipping at the
//! near and far planes, vertex positions snapped to the device's sub-pixel grid, pixel
//! centres at half integers, Vulkan's top-left fill rule, perspective-correct interpolation,
//! flat = the last vertex's colour, back faces culled by their winding in the image, and the
//! reverse-Z depth test (GREATER against 0, which orders fragments as OpenGL's LESS against
//! 1 does). Against this, the renderer's difference is its float32 arithmetic (and its
//! rasteriser's rounding); against the exact ray cast, this one's difference is the
//! discretisation alone.

use glam::{DMat3, DVec3, DVec4};

use super::Reference;
use super::model::{Lighting, safe_normalize};
use crate::lighting::ColorUse;
use crate::render::PreparedScene;
use crate::render::vertex_colors::lit_material;
use crate::scene::Material;

/// How the reference rasterises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RasterOptions {
    /// Vertex positions are rounded to 1/2^bits of a pixel, as the device's rasteriser does
    /// (VkPhysicalDeviceLimits::subPixelPrecisionBits; 8 on lavapipe). None: not rounded.
    pub subpixel_bits: Option<u32>,
}

impl Default for RasterOptions {
    fn default() -> Self {
        RasterOptions {
            subpixel_bits: Some(8),
        }
    }
}

/// What a vertex carries to the rasteriser: clip position and attributes.
#[derive(Clone, Copy, Debug)]
struct ClipVertex {
    clip: DVec4,
    /// Per vertex: front colour, back colour. Per fragment: eye position, unit normal.
    a: DVec3,
    b: DVec3,
    /// Per fragment with vertex colours: the vertex colour (else zero).
    c: DVec3,
}

impl ClipVertex {
    fn lerp(&self, other: &ClipVertex, t: f64) -> ClipVertex {
        ClipVertex {
            clip: self.clip + (other.clip - self.clip) * t,
            a: self.a + (other.a - self.a) * t,
            b: self.b + (other.b - self.b) * t,
            c: self.c + (other.c - self.c) * t,
        }
    }
}

/// Per-vertex lighting of one draw (one material group), evaluated on demand.
struct VertexShader<'a> {
    prepared: &'a PreparedScene,
    lighting: &'a Lighting,
    model_view: glam::DMat4,
    normal_matrix: DMat3,
    material: Material,
    /// What the object's vertex colours stand for.
    colors: ColorUse,
}

impl VertexShader<'_> {
    /// The material at a vertex of colour `color` (or a fragment of interpolated colour),
    /// and its constant colour: Ia*ka (where the ambient term is evaluated) plus ke.
    fn material_at(&self, color: Option<DVec3>) -> (Material, DVec3) {
        lit_material(self.prepared, &self.material, self.colors, color)
    }

    fn run(
        &self,
        position: [f32; 3],
        normal: Option<[f32; 3]>,
        color: Option<[f32; 3]>,
    ) -> ClipVertex {
        let v = &self.prepared.plan.variant;
        let p4 = self.model_view * DVec4::from((DVec3::from(position.map(f64::from)), 1.0));
        let p = p4.truncate();
        let clip = self.prepared.projection * p4;
        let n = normal
            .map(|n| safe_normalize(self.normal_matrix * DVec3::from(n.map(f64::from)), DVec3::Z))
            .unwrap_or(DVec3::Z);
        let c = color.map_or(DVec3::ZERO, |c| DVec3::from(c.map(f64::from)));
        if v.per_fragment {
            return ClipVertex {
                clip,
                a: p,
                b: n,
                c,
            };
        }
        let (material, constant) = self.material_at(color.map(|_| c));
        let mut front = constant;
        let mut back = constant;
        if v.lit() {
            let view = safe_normalize(-p, n);
            let f = self.lighting.shade(p, n, view, &material).color;
            front += f;
            back += if self.prepared.options.two_sided {
                self.lighting.shade(p, -n, view, &material).color
            } else {
                f
            };
        }
        ClipVertex {
            clip,
            a: front,
            b: back,
            c: DVec3::ZERO,
        }
    }
}

/// Renders `prepared` in f64 (see the module's description).
pub fn render_f64(prepared: &PreparedScene, options: RasterOptions) -> Reference {
    let (w, h) = (prepared.width, prepared.height);
    let mut out = Reference::new(w, h, prepared.background);
    let mut depth = vec![0.0f64; w as usize * h as usize];
    let variant = prepared.plan.variant;
    let lighting = Lighting::of(prepared);
    let raster = Raster::new(prepared, options, None);
    for object in &prepared.objects {
        let mesh = &object.mesh;
        let mut cache: Vec<Option<ClipVertex>> = vec![None; mesh.positions.len()];
        for group in &mesh.groups {
            cache.iter_mut().for_each(|c| *c = None);
            let material = group.material;
            let shader = VertexShader {
                prepared,
                lighting: &lighting,
                model_view: object.model_view,
                normal_matrix: object.normal_matrix.unwrap_or(DMat3::IDENTITY),
                material,
                colors: object.colors,
            };
            let colored = object.colors.any() && mesh.colors.is_some();
            let range =
                group.first_index as usize..(group.first_index + group.index_count) as usize;
            for tri in mesh.indices[range].chunks_exact(3) {
                let (mut a, mut b, c) = (tri[0], tri[1], tri[2]);
                if object.mirrored {
                    std::mem::swap(&mut a, &mut b);
                }
                let mut corner = |i: u32| {
                    let i = i as usize;
                    *cache[i].get_or_insert_with(|| {
                        shader.run(
                            mesh.positions[i],
                            mesh.normals.as_ref().map(|n| n[i]),
                            mesh.colors.as_ref().map(|c| c[i]),
                        )
                    })
                };
                let vertices = [corner(a), corner(b), corner(c)];
                // Flat: the last vertex's colour over the whole triangle, whatever clipping
                // does to it.
                let provoking = vertices[2];
                for piece in clip_near_far(&vertices) {
                    raster.triangle(&piece, |x, y, front, z, attr| {
                        let i = (y * w + x) as usize;
                        // Reverse-Z: GREATER passes, against a clear of 0.
                        if z.is_nan() || z <= depth[i] {
                            return;
                        }
                        depth[i] = z;
                        let color = if variant.per_fragment {
                            let p = attr.a;
                            let mut n = safe_normalize(attr.b, DVec3::Z);
                            let view = safe_normalize(-p, n);
                            if !front && prepared.options.two_sided {
                                n = -n;
                            }
                            let (material, constant) =
                                shader.material_at(colored.then_some(attr.c));
                            constant + lighting.shade(p, n, view, &material).color
                        } else {
                            let chosen = if variant.flat { provoking } else { attr };
                            if front { chosen.a } else { chosen.b }
                        };
                        out.set(x as usize, y as usize, color, 0.0);
                    });
                }
            }
        }
    }
    out
}

/// The surface a pixel centre shows, as `render_f64` rasterises the scene: the fragment that
/// wins the depth test there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fragment {
    /// Index into `PreparedScene::objects`.
    pub object: usize,
    /// Triangle `t` of the object's mesh: `mesh.indices[3t..3t + 3]`, whose last vertex is
    /// the one flat shading takes.
    pub triangle: usize,
    /// The triangle's front (counter-clockwise on screen) faces the eye.
    pub front_facing: bool,
    /// Depth (reverse-Z: 1 at the near plane, 0 at the far plane).
    pub depth: f64,
    /// The perspective-correct weights of the triangle's three vertices (in the mesh's
    /// order) at the pixel centre: the weights smooth shading gives their colours.
    pub barycentric: [f64; 3],
}

/// For each of `pixels` (x, y; row 0 at the top; each inside the image), the fragment that
/// `render_f64` keeps there (None: the background), by the same rules: clipping, sub-pixel
/// snapping, the top-left rule, back-face culling and the depth test, in the same order.
/// Only triangles that reach the pixels' bounding box are rasterised.
pub fn visible_fragments(
    prepared: &PreparedScene,
    options: RasterOptions,
    pixels: &[(u32, u32)],
) -> Vec<Option<Fragment>> {
    let (w, h) = (prepared.width, prepared.height);
    let inside: Vec<(u32, u32)> = pixels
        .iter()
        .copied()
        .filter(|&(x, y)| x < w && y < h)
        .collect();
    let Some(window) = inside.iter().fold(None, |b: Option<[u32; 4]>, &(x, y)| {
        Some(match b {
            None => [x, y, x, y],
            Some([x0, y0, x1, y1]) => [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
        })
    }) else {
        return vec![None; pixels.len()];
    };
    let ww = (window[2] - window[0] + 1) as usize;
    let slot = |x: u32, y: u32| (y - window[1]) as usize * ww + (x - window[0]) as usize;
    let cells = ww * (window[3] - window[1] + 1) as usize;
    let mut depth = vec![0.0f64; cells];
    let mut found: Vec<Option<Fragment>> = vec![None; cells];
    let raster = Raster::new(prepared, options, Some(window));
    for (index, object) in prepared.objects.iter().enumerate() {
        let mesh = &object.mesh;
        let clip = |i: u32, unit: DVec3| {
            let p = DVec3::from(mesh.positions[i as usize].map(f64::from));
            ClipVertex {
                clip: prepared.projection * (object.model_view * DVec4::from((p, 1.0))),
                a: unit,
                b: DVec3::ZERO,
                c: DVec3::ZERO,
            }
        };
        for group in &mesh.groups {
            let first = group.first_index as usize / 3;
            let range =
                group.first_index as usize..(group.first_index + group.index_count) as usize;
            for (k, tri) in mesh.indices[range].chunks_exact(3).enumerate() {
                // Attribute a carries the weights: interpolated, they are the barycentric
                // coordinates of the pixel centre, perspective-correct.
                let mut vertices = [
                    clip(tri[0], DVec3::X),
                    clip(tri[1], DVec3::Y),
                    clip(tri[2], DVec3::Z),
                ];
                if object.mirrored {
                    vertices.swap(0, 1);
                }
                for piece in clip_near_far(&vertices) {
                    raster.triangle(&piece, |x, y, front, z, attr| {
                        let i = slot(x, y);
                        if z.is_nan() || z <= depth[i] {
                            return;
                        }
                        depth[i] = z;
                        found[i] = Some(Fragment {
                            object: index,
                            triangle: first + k,
                            front_facing: front,
                            depth: z,
                            barycentric: attr.a.to_array(),
                        });
                    });
                }
            }
        }
    }
    pixels
        .iter()
        .map(|&(x, y)| {
            if x < w && y < h {
                found[slot(x, y)]
            } else {
                None
            }
        })
        .collect()
}

/// Sutherland-Hodgman against Vulkan's 0 <= z <= w (reverse-Z: far and near), fanned back
/// into triangles that keep the original winding.
fn clip_near_far(tri: &[ClipVertex; 3]) -> Vec<[ClipVertex; 3]> {
    let inside_all = tri.iter().all(|v| v.clip.z >= 0.0 && v.clip.z <= v.clip.w);
    if inside_all {
        return vec![*tri];
    }
    let mut poly: Vec<ClipVertex> = tri.to_vec();
    let planes: [fn(&DVec4) -> f64; 2] = [|c| c.z, |c| c.w - c.z];
    for plane in planes {
        let mut next = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (cur, nxt) = (poly[i], poly[(i + 1) % poly.len()]);
            let (dc, dn) = (plane(&cur.clip), plane(&nxt.clip));
            if dc >= 0.0 {
                next.push(cur);
            }
            if (dc >= 0.0) != (dn >= 0.0) {
                next.push(cur.lerp(&nxt, dc / (dc - dn)));
            }
        }
        poly = next;
        if poly.len() < 3 {
            return Vec::new();
        }
    }
    (1..poly.len() - 1)
        .map(|i| [poly[0], poly[i], poly[i + 1]])
        .collect()
}

struct Raster {
    width: u32,
    height: u32,
    /// Sub-pixel steps per pixel, or None for exact positions.
    snap: Option<f64>,
    cull_back: bool,
    /// Only pixels in [x0, x1] x [y0, y1] (None: all of them).
    window: Option<[u32; 4]>,
}

impl Raster {
    fn new(prepared: &PreparedScene, options: RasterOptions, window: Option<[u32; 4]>) -> Raster {
        Raster {
            width: prepared.width,
            height: prepared.height,
            snap: options.subpixel_bits.map(|b| (1u64 << b) as f64),
            cull_back: prepared.cull_back,
            window,
        }
    }

    /// The triangle's corners in framebuffer coordinates (x, y in pixels, y down) with their
    /// depth; None where a corner is behind the eye or not finite.
    fn to_screen(&self, tri: &[ClipVertex; 3]) -> Option<[[f64; 3]; 3]> {
        let (w, h) = (self.width as f64, self.height as f64);
        let mut screen = [[0.0f64; 3]; 3];
        for (s, v) in screen.iter_mut().zip(tri) {
            let c = v.clip;
            if c.w.is_nan() || c.w <= 0.0 {
                return None;
            }
            let mut x = (c.x / c.w + 1.0) * 0.5 * w;
            let mut y = (c.y / c.w + 1.0) * 0.5 * h;
            if let Some(steps) = self.snap {
                x = (x * steps).round() / steps;
                y = (y * steps).round() / steps;
            }
            *s = [x, y, c.z / c.w];
        }
        screen
            .iter()
            .flatten()
            .all(|v| v.is_finite())
            .then_some(screen)
    }

    /// The first and last pixel columns and rows whose centres the box of `p` may cover,
    /// inside the image and the window (empty where x0 > x1 or y0 > y1).
    fn pixel_bounds(&self, p: &[[f64; 3]; 3]) -> [i64; 4] {
        let (w, h) = (self.width as f64, self.height as f64);
        // The smallest and largest x (k = 0) or y (k = 1) of the corners.
        let min = |k: usize| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min);
        let max = |k: usize| p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max);
        // Pixel x covers centre x + 0.5.
        let mut x0 = (min(0) - 0.5).ceil().max(0.0) as i64;
        let mut x1 = ((max(0) - 0.5).floor()).min(w - 1.0) as i64;
        let mut y0 = (min(1) - 0.5).ceil().max(0.0) as i64;
        let mut y1 = ((max(1) - 0.5).floor()).min(h - 1.0) as i64;
        if let Some([wx0, wy0, wx1, wy1]) = self.window {
            x0 = x0.max(wx0 as i64);
            y0 = y0.max(wy0 as i64);
            x1 = x1.min(wx1 as i64);
            y1 = y1.min(wy1 as i64);
        }
        [x0, y0, x1, y1]
    }

    /// Calls `fragment(x, y, front_facing, depth, attributes)` for every covered pixel centre.
    fn triangle(
        &self,
        tri: &[ClipVertex; 3],
        mut fragment: impl FnMut(u32, u32, bool, f64, ClipVertex),
    ) {
        let Some(screen) = self.to_screen(tri) else {
            return;
        };
        // Twice the signed area in framebuffer coordinates (y down). Negative: counter-
        // clockwise as seen in the image, Vulkan's front face with COUNTER_CLOCKWISE.
        let area = |p: &[[f64; 3]; 3]| {
            (0..3)
                .map(|i| {
                    let (a, b) = (p[i], p[(i + 1) % 3]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum::<f64>()
        };
        let s = area(&screen);
        if s == 0.0 {
            return;
        }
        let front = s < 0.0;
        if self.cull_back && !front {
            return;
        }
        // Orient so that s > 0: then inside means every edge function > 0, and (walking the
        // edges clockwise in the image) a top edge has dy = 0, dx > 0 and a left edge dy < 0.
        let order = if s > 0.0 { [0, 1, 2] } else { [0, 2, 1] };
        let p = order.map(|i| screen[i]);
        let v = order.map(|i| tri[i]);
        let s = s.abs();
        let top_left = |i: usize| {
            let (a, b) = (p[i], p[(i + 1) % 3]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            (dy == 0.0 && dx > 0.0) || dy < 0.0
        };
        let tl = [top_left(0), top_left(1), top_left(2)];
        let [x0, y0, x1, y1] = self.pixel_bounds(&p);
        let inv_w = v.map(|q| 1.0 / q.clip.w);
        for py in y0..=y1 {
            let cy = py as f64 + 0.5;
            for px in x0..=x1 {
                let cx = px as f64 + 0.5;
                let mut e = [0.0; 3];
                let mut inside = true;
                for i in 0..3 {
                    let (a, b) = (p[i], p[(i + 1) % 3]);
                    e[i] = (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]);
                    if !(e[i] > 0.0 || (e[i] == 0.0 && tl[i])) {
                        inside = false;
                        break;
                    }
                }
                if !inside {
                    continue;
                }
                // Edge i is opposite vertex i + 2.
                let l = [e[1] / s, e[2] / s, e[0] / s];
                let z = l[0] * p[0][2] + l[1] * p[1][2] + l[2] * p[2][2];
                if !(0.0..=1.0).contains(&z) {
                    continue;
                }
                let q = [l[0] * inv_w[0], l[1] * inv_w[1], l[2] * inv_w[2]];
                let sum = q[0] + q[1] + q[2];
                let mix = |f: fn(&ClipVertex) -> DVec3| {
                    (f(&v[0]) * q[0] + f(&v[1]) * q[1] + f(&v[2]) * q[2]) / sum
                };
                let attr = ClipVertex {
                    clip: DVec4::ZERO,
                    a: mix(|c| c.a),
                    b: mix(|c| c.b),
                    c: mix(|c| c.c),
                };
                fragment(px as u32, py as u32, front, z, attr);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(x: f64, y: f64) -> ClipVertex {
        ClipVertex {
            clip: DVec4::new(x, y, 0.5, 1.0),
            a: DVec3::new(x, y, 0.0),
            b: DVec3::ZERO,
            c: DVec3::ZERO,
        }
    }

    fn covered(tri: [ClipVertex; 3], size: u32) -> Vec<(u32, u32)> {
        let raster = Raster {
            width: size,
            height: size,
            snap: None,
            cull_back: false,
            window: None,
        };
        let mut out = Vec::new();
        raster.triangle(&tri, |x, y, _, _, _| out.push((x, y)));
        out
    }

    #[test]
    fn two_triangles_of_a_square_cover_each_pixel_once() {
        // The square [-1, 1]^2 fills a 4x4 image; its diagonal runs through pixel centres,
        // which the top-left rule gives to exactly one of the two triangles.
        let (a, b, c, d) = (
            vertex(-1.0, -1.0),
            vertex(1.0, -1.0),
            vertex(1.0, 1.0),
            vertex(-1.0, 1.0),
        );
        let mut all = covered([a, b, c], 4);
        all.extend(covered([a, c, d], 4));
        all.sort_unstable();
        let expect: Vec<(u32, u32)> = (0..4).flat_map(|x| (0..4).map(move |y| (x, y))).collect();
        assert_eq!(all, expect);
    }

    #[test]
    fn culling_follows_the_winding_in_the_image() {
        // Counter-clockwise in the image (y down): (0,0) top-left, (0,1) bottom-left,
        // (1,1) bottom-right in NDC of a y-down framebuffer.
        let tri = [vertex(-1.0, -1.0), vertex(-1.0, 1.0), vertex(1.0, 1.0)];
        let raster = Raster {
            width: 8,
            height: 8,
            snap: None,
            cull_back: true,
            window: None,
        };
        let mut fronts = Vec::new();
        raster.triangle(&tri, |_, _, front, _, _| fronts.push(front));
        assert!(!fronts.is_empty() && fronts.iter().all(|f| *f));
        let mut back = 0;
        raster.triangle(&[tri[0], tri[2], tri[1]], |_, _, _, _, _| back += 1);
        assert_eq!(back, 0);
    }

    #[test]
    fn clipping_at_the_near_plane_keeps_the_visible_part() {
        // One vertex beyond the near plane (z > w): a quad is left, as two triangles.
        let mut tri = [vertex(-1.0, -1.0), vertex(1.0, -1.0), vertex(0.0, 1.0)];
        tri[2].clip.z = 2.0;
        let pieces = clip_near_far(&tri);
        assert_eq!(pieces.len(), 2);
        for piece in &pieces {
            for v in piece {
                assert!(v.clip.z <= v.clip.w + 1e-12);
            }
        }
    }
}
