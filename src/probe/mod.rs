//! Why a pixel has its colour (`gouraud probe`): the triangle the pixel centre shows, found
//! by the f64 rasteriser of `reference::raster` (the renderer's own rules), and the
//! lecture's model worked at its three vertices by `reference::model` (one copy of the
//! model: the one the references use), in eye space, light by light: L, R, N·L, R·V and the
//! diffuse and specular terms; then the perspective-correct barycentric weights, the smooth
//! colour (the weighted vertex colours), the flat colour (the last vertex's) and the
//! per-fragment colour (the model at the interpolated point and renormalised normal). The
//! byte the PNG holds comes from a real render (`rgb8`).

mod json;
mod text;

use std::sync::Arc;

use glam::{DMat3, DVec3, DVec4};

use crate::Error;
use crate::lang::Texts;
use crate::mesh::VertexLayout;
use crate::reference::model::{LightTerms, Lighting, safe_normalize};
use crate::reference::{Fragment, RasterOptions, visible_fragments};
use crate::render::vertex_colors::lit_material;
use crate::render::{PreparedObject, PreparedScene, RgbImage, render_prepared, unsupported};
use crate::scene::{Material, NormalSource};
use crate::vk::Gpu;

/// A pixel given to the probe that it cannot explain.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PixelError {
    /// Not two whole numbers separated by a comma.
    #[error(
        "'{0}' is not a pixel: expected X,Y (two whole numbers, PNG coordinates, row 0 at the top)"
    )]
    Malformed(String),
    /// Outside the picture.
    #[error(
        "pixel {x},{y} is outside the {width}x{height} image (x in 0..={}, y in 0..={})",
        width - 1,
        height - 1
    )]
    Outside {
        /// The column asked for.
        x: u32,
        /// The row asked for.
        y: u32,
        /// The picture's width.
        width: u32,
        /// The picture's height.
        height: u32,
    },
}

/// "X,Y" (spaces around either number allowed) as a pixel.
pub fn parse_pixel(text: &str) -> Result<(u32, u32), PixelError> {
    let malformed = || PixelError::Malformed(text.to_string());
    let (x, y) = text.split_once(',').ok_or_else(malformed)?;
    let number = |s: &str| s.trim().parse::<u32>().map_err(|_| malformed());
    Ok((number(x)?, number(y)?))
}

/// Refuses a pixel outside a `width` x `height` image.
pub fn check_pixel((x, y): (u32, u32), width: u32, height: u32) -> Result<(), PixelError> {
    if x < width && y < height {
        Ok(())
    } else {
        Err(PixelError::Outside {
            x,
            y,
            width,
            height,
        })
    }
}

/// What one light did at one vertex (or at the fragment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightAtVertex {
    /// The light's index in the scene's `[[light]]` list.
    pub light: usize,
    /// L, R, N·L, R·V and the light's diffuse and specular colours there.
    pub terms: LightTerms,
}

impl LightAtVertex {
    /// Φ, the angle between N and L in degrees: acos of `terms.n_dot_l` (above 90 where the
    /// light is behind the surface).
    pub fn phi_deg(&self) -> f64 {
        acos_deg(self.terms.n_dot_l)
    }

    /// α in degrees: acos of `terms.r_dot_v`, the angle between R and V (with Blinn's model,
    /// between N and H).
    pub fn alpha_deg(&self) -> f64 {
        acos_deg(self.terms.r_dot_v)
    }
}

/// acos in degrees, the cosine clamped to [-1, 1] first (a unit vectors' dot product may
/// round a little past it).
fn acos_deg(cos: f64) -> f64 {
    cos.clamp(-1.0, 1.0).acos().to_degrees()
}

/// One vertex of the triangle hit, lit as the vertex shader lights it.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexProbe {
    /// The vertex's index in its object's mesh.
    pub index: u32,
    /// Eye space (view · model · the position as uploaded).
    pub position: DVec3,
    /// The unit eye-space normal the model used (the opposite of the surface's on a back
    /// face of a two-sided scene); None when the scene is unlit (no normals at all).
    pub normal: Option<DVec3>,
    /// V: the unit vector from the vertex towards the eye.
    pub view: DVec3,
    /// The vertex colour, where the mesh's colours stand for kd and/or ka (then `material`
    /// and `constant` are this vertex's: docs/scene-format.md, "Vertex colours").
    pub vertex_color: Option<DVec3>,
    /// The material the vertex is lit with: the surface's, with the vertex colour as kd or
    /// ka where it stands for them.
    pub material: Material,
    /// Its constant part: Ia·ka + ke.
    pub constant: DVec3,
    /// Ia·ka + ke + Σ (diffuse + specular): unclamped.
    pub color: DVec3,
    /// One per light in the light loop (lights that add nothing are left out of the scene's
    /// pipeline, and so of this list).
    pub lights: Vec<LightAtVertex>,
}

/// The surface a pixel shows and how its colour comes about.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceProbe {
    /// The object's index in the scene's `[[object]]` list.
    pub object: usize,
    /// The triangle's index in the object's mesh (as prepared: grouped by material).
    pub triangle: usize,
    /// The triangle's front (counter-clockwise on screen) faces the eye.
    pub front_facing: bool,
    /// Reverse-Z depth (1 at the near plane, 0 at the far plane).
    pub depth: f64,
    /// The material its group is lit with (before any vertex colours).
    pub material: Material,
    /// The constant part of every colour of the material: Ia·ka + ke (zero where the
    /// ambient term is not evaluated and nothing emits).
    pub constant: DVec3,
    /// In the triangle's own order: the last is the vertex whose colour flat shading takes.
    pub vertices: [VertexProbe; 3],
    /// The perspective-correct weights of the three vertices at the pixel centre.
    pub barycentric: [f64; 3],
    /// `Σ barycentric[i] · vertices[i].color`: Gouraud's colour.
    pub smooth: DVec3,
    /// `vertices[2].color`: flat shading's colour.
    pub flat: DVec3,
    /// The model at `fragment_position` with `fragment_normal`: per-fragment shading's.
    pub fragment: DVec3,
    /// `Σ barycentric[i] · position`: the eye-space point of the surface at the pixel centre.
    pub fragment_position: DVec3,
    /// The interpolated unit normals, renormalised (None when unlit).
    pub fragment_normal: Option<DVec3>,
    /// V at the fragment: the unit vector from `fragment_position` towards the eye.
    pub fragment_view: DVec3,
    /// What each light did at the fragment, as per-fragment shading works it (empty when
    /// unlit).
    pub fragment_lights: Vec<LightAtVertex>,
}

/// How the scene is drawn, and so which of the three colours its PNG holds: its
/// `shading.mode`, but for "fragment" without a lit term, which is drawn smooth.
pub use crate::scene::ShadingMode as DrawnMode;

/// How `prepared` is drawn (its shader variant).
fn drawn_mode(prepared: &PreparedScene) -> DrawnMode {
    let v = prepared.plan.variant;
    if v.per_fragment {
        DrawnMode::Fragment
    } else if v.flat {
        DrawnMode::Flat
    } else {
        DrawnMode::Smooth
    }
}

/// One probed pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelProbe {
    /// (x, y), PNG coordinates, row 0 at the top.
    pub pixel: (u32, u32),
    /// Which colour of the surface the PNG holds.
    pub mode: DrawnMode,
    /// Where the normals come from: per face, per vertex, the file's.
    pub normals: NormalSource,
    /// None: no surface covers the pixel centre; the background colour shows.
    pub surface: Option<SurfaceProbe>,
    /// The scene's background (what the PNG holds where no surface is).
    pub background: DVec3,
    /// The 8-bit value of the rendered PNG at the pixel.
    pub rgb8: [u8; 3],
}

impl PixelProbe {
    /// The colour the scene's mode gives the pixel, unclamped (the background where no
    /// surface is hit): what `rgb8` holds, clamped and rounded, up to float32 rounding.
    pub fn drawn(&self) -> DVec3 {
        match &self.surface {
            None => self.background,
            Some(s) => match self.mode {
                DrawnMode::Flat => s.flat,
                DrawnMode::Smooth => s.smooth,
                DrawnMode::Fragment => s.fragment,
            },
        }
    }

    /// One JSON object (the keys of `docs/teaching.md`).
    pub fn to_json(&self) -> serde_json::Value {
        json::pixel(self)
    }

    /// Lines for a reader, in the lecture's terms, in English.
    pub fn to_text(&self) -> String {
        text::pixel(self, &Texts::default())
    }

    /// Lines for a reader in the language of `texts` (`--lang`).
    pub fn to_text_in(&self, texts: &Texts) -> String {
        text::pixel(self, texts)
    }
}

/// Explains `pixels` of `prepared` drawn as `image` (its PNG: `rgb8` is read from it).
/// Every pixel must lie inside the scene's image, which `image` must be the size of.
pub fn probe_pixels(
    prepared: &PreparedScene,
    image: &RgbImage,
    pixels: &[(u32, u32)],
) -> Result<Vec<PixelProbe>, PixelError> {
    for &p in pixels {
        check_pixel(p, prepared.width, prepared.height)?;
        check_pixel(p, image.width(), image.height())?;
    }
    let fragments = visible_fragments(prepared, RasterOptions::default(), pixels);
    let lighting = Lighting::of(prepared);
    Ok(pixels
        .iter()
        .zip(fragments)
        .map(|(&(x, y), fragment)| PixelProbe {
            pixel: (x, y),
            mode: drawn_mode(prepared),
            normals: prepared.normals,
            surface: fragment.map(|f| surface(prepared, &lighting, &f)),
            background: prepared.background,
            rgb8: image.get_pixel(x, y).0,
        })
        .collect())
}

/// Renders `prepared` on `gpu` (as `gouraud render` does) and explains `pixels` of it.
pub fn render_and_probe(
    gpu: &Arc<Gpu>,
    prepared: &PreparedScene,
    pixels: &[(u32, u32)],
) -> Result<Vec<PixelProbe>, Error> {
    for &p in pixels {
        check_pixel(p, prepared.width, prepared.height)
            .map_err(|e| unsupported(&prepared.name, e.to_string()))?;
    }
    let image = render_prepared(gpu, prepared)?;
    Ok(probe_pixels(prepared, &image, pixels).expect("pixels checked against the image size"))
}

/// The model worked at the fragment's triangle, as `reference::raster` works it.
fn surface(prepared: &PreparedScene, lighting: &Lighting, f: &Fragment) -> SurfaceProbe {
    let object = &prepared.objects[f.object];
    let mesh = &object.mesh;
    let first = 3 * f.triangle as u32;
    let material = mesh
        .groups
        .iter()
        .find(|g| (g.first_index..g.first_index + g.index_count).contains(&first))
        .map(|g| g.material)
        .unwrap_or_default();
    let hit = Hit {
        prepared,
        lighting,
        object,
        triangle: f.triangle,
        material,
        // The vertex colours, where they stand for kd or ka.
        colors: mesh.colors.as_ref().filter(|_| object.colors.any()),
        // A back face of a two-sided scene is lit with the opposite normal (lit.vert,
        // lit.frag).
        flip: !f.front_facing && prepared.options.two_sided,
        lit: prepared.plan.variant.lit(),
    };
    let (_, constant) = hit.material_at(None);
    let vertices = [hit.vertex(0), hit.vertex(1), hit.vertex(2)];
    let w = f.barycentric;
    let mix = |g: &dyn Fn(&VertexProbe) -> DVec3| {
        g(&vertices[0]) * w[0] + g(&vertices[1]) * w[1] + g(&vertices[2]) * w[2]
    };
    let smooth = mix(&|v| v.color);
    let fragment_position = mix(&|v| v.position);
    let (fragment, fragment_normal, fragment_view, fragment_lights) = if hit.lit {
        // eye.vert sends the unit normals of the surface (never flipped); lit.frag
        // renormalises their interpolation and flips it on a two-sided back face.
        let unflipped = |v: &VertexProbe| {
            let n = v.normal.unwrap_or(DVec3::Z);
            if hit.flip { -n } else { n }
        };
        let n = safe_normalize(mix(&unflipped), DVec3::Z);
        let view = safe_normalize(-fragment_position, n);
        let used = if hit.flip { -n } else { n };
        let color = hit
            .colors
            .map(|_| mix(&|v| v.vertex_color.unwrap_or_default()));
        let (material, constant) = hit.material_at(color);
        let c = constant
            + lighting
                .shade(fragment_position, used, view, &material)
                .color;
        let lights = hit.lights(fragment_position, used, view, &material);
        (c, Some(used), view, lights)
    } else {
        let view = safe_normalize(-fragment_position, DVec3::Z);
        (smooth, None, view, Vec::new())
    };
    SurfaceProbe {
        object: object.index,
        triangle: f.triangle,
        front_facing: f.front_facing,
        depth: f.depth,
        material,
        constant,
        flat: vertices[2].color,
        vertices,
        barycentric: w,
        smooth,
        fragment,
        fragment_position,
        fragment_normal,
        fragment_view,
        fragment_lights,
    }
}

/// The triangle a pixel shows, with what lighting its corners needs.
struct Hit<'a> {
    prepared: &'a PreparedScene,
    lighting: &'a Lighting,
    object: &'a PreparedObject,
    triangle: usize,
    /// The material of the triangle's group.
    material: Material,
    colors: Option<&'a Vec<[f32; 3]>>,
    flip: bool,
    lit: bool,
}

impl Hit<'_> {
    /// The material at a vertex of colour `color`, and its constant part (Ia·ka + ke where
    /// the ambient term is evaluated).
    fn material_at(&self, color: Option<DVec3>) -> (Material, DVec3) {
        lit_material(self.prepared, &self.material, self.object.colors, color)
    }

    /// What each light of the loop does at `position`.
    fn lights(
        &self,
        position: DVec3,
        normal: DVec3,
        view: DVec3,
        material: &Material,
    ) -> Vec<LightAtVertex> {
        self.lighting
            .lights
            .iter()
            .zip(&self.prepared.plan.lights)
            .map(|(light, &scene_index)| LightAtVertex {
                light: scene_index,
                terms: self
                    .lighting
                    .light_terms(light, position, normal, view, material),
            })
            .collect()
    }

    /// Corner `k` of the triangle, lit as the vertex shader lights it.
    fn vertex(&self, k: usize) -> VertexProbe {
        let (object, mesh) = (self.object, &self.object.mesh);
        let index = mesh.indices[self.triangle * 3 + k];
        let i = index as usize;
        let p = DVec3::from(mesh.positions[i].map(f64::from));
        let position = (object.model_view * DVec4::from((p, 1.0))).truncate();
        // In the provoking layout, only the last corner's vertex carries the triangle's
        // normal, which every corner had (mesh::provoking).
        let normal_of = match object.layout {
            VertexLayout::PerCorner => i,
            VertexLayout::Provoking => mesh.indices[self.triangle * 3 + 2] as usize,
        };
        let normal_matrix = object.normal_matrix.unwrap_or(DMat3::IDENTITY);
        let n = match (&mesh.normals, self.lit) {
            (Some(normals), true) => Some(safe_normalize(
                normal_matrix * DVec3::from(normals[normal_of].map(f64::from)),
                DVec3::Z,
            )),
            _ => None,
        };
        let surface_n = n.unwrap_or(DVec3::Z);
        let view = safe_normalize(-position, surface_n);
        let used_n = if self.flip { -surface_n } else { surface_n };
        let vertex_color = self.colors.map(|c| DVec3::from(c[i].map(f64::from)));
        let (material, constant) = self.material_at(vertex_color);
        // Empty when unlit: the plan then has no light in its loop.
        let lights = self.lights(position, used_n, view, &material);
        let color = constant + self.lighting.shade(position, used_n, view, &material).color;
        VertexProbe {
            index,
            position,
            normal: n.map(|_| used_n),
            view,
            vertex_color,
            material,
            constant,
            color,
            lights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_parse_and_are_checked_against_the_image() {
        assert_eq!(parse_pixel("3,4"), Ok((3, 4)));
        assert_eq!(parse_pixel(" 10 , 0 "), Ok((10, 0)));
        for bad in ["3", "3,", ",4", "a,b", "-1,2", "1,2,3", "1.5,2", ""] {
            let e = parse_pixel(bad).unwrap_err();
            assert_eq!(e, PixelError::Malformed(bad.to_string()));
            assert!(e.to_string().contains("X,Y"), "{e}");
        }
        assert_eq!(check_pixel((31, 0), 32, 16), Ok(()));
        let e = check_pixel((32, 0), 32, 16).unwrap_err();
        assert_eq!(
            e.to_string(),
            "pixel 32,0 is outside the 32x16 image (x in 0..=31, y in 0..=15)"
        );
        assert!(check_pixel((0, 16), 32, 16).is_err());
    }
}
