//! The lecture's claims, checked on the rendered pixels of the example scenes themselves
//! (`examples/*.toml`, read through `Scene::from_file`, rendered on lavapipe with validation on,
//! at a small size of the same aspect ratio).
//!
//! The expected colours come from the f64 reference below, written from the lecture and
//! `docs/scene-format.md`, never from the renderer's code: the camera is gluLookAt +
//! gluPerspective worked out here; a pixel's colour is found by casting a ray through its
//! centre into the example's geometry (re-built here from the shape definitions, or read from
//! the example's OBJ file), lighting the corners of the polygon it hits with `common::phong`,
//! and interpolating (smooth) or taking one corner's colour (flat). Where a shape's quad could
//! be cut along either diagonal, both are allowed.

mod common;

use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use common::*;
use glam::{DMat4, DVec2, DVec3};
use gouraud::render::RgbImage;
use gouraud::scene::{
    Geometry, LightSpace, Material, NormalSource, Projection, Scene, ShadingMode,
};

// ---------------------------------------------------------------------------------------------
// The example files

fn example_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn example(name: &str) -> Scene {
    Scene::from_file(&example_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Renders the example file itself at `width` x `height` (the gallery size is larger; the
/// aspect ratio must stay the file's).
fn render_example(name: &str, width: u32, height: u32) -> (Scene, RgbImage) {
    let mut scene = example(name);
    assert_eq!(
        u64::from(scene.output.width) * u64::from(height),
        u64::from(scene.output.height) * u64::from(width),
        "{name}: test size {width}x{height} must keep the aspect ratio"
    );
    scene.output.width = width;
    scene.output.height = height;
    let image = render_scene(&scene, &validating());
    (scene, image)
}

fn background(scene: &Scene) -> [u8; 3] {
    unorm8(scene.output.background)
}

fn object_pixels(img: &RgbImage, bg: [u8; 3]) -> Vec<(u32, u32, [u8; 3])> {
    let mut out = Vec::new();
    for y in 0..img.height() {
        for x in 0..img.width() {
            let p = img.get_pixel(x, y).0;
            if p != bg {
                out.push((x, y, p));
            }
        }
    }
    out
}

fn brightest(img: &RgbImage) -> (u32, u32, [u8; 3]) {
    let mut best = (0, 0, [0, 0, 0]);
    let sum = |p: [u8; 3]| p.iter().map(|&c| u32::from(c)).sum::<u32>();
    for y in 0..img.height() {
        for x in 0..img.width() {
            let p = img.get_pixel(x, y).0;
            if sum(p) > sum(best.2) {
                best = (x, y, p);
            }
        }
    }
    best
}

fn channel_range(colours: &[[u8; 3]]) -> u8 {
    (0..3)
        .map(|c| {
            let max = colours.iter().map(|p| p[c]).max().unwrap();
            let min = colours.iter().map(|p| p[c]).min().unwrap();
            max - min
        })
        .max()
        .unwrap()
}

/// Asserts the pixel is within `tol` of at least one of the candidate colours.
#[track_caller]
fn assert_one_of(actual: [u8; 3], candidates: &[DVec3], tol: u8, what: &str) {
    let near = |c: &DVec3| {
        let e = unorm8(*c);
        (0..3).all(|k| actual[k].abs_diff(e[k]) <= tol)
    };
    assert!(
        candidates.iter().any(near),
        "{what}: got {actual:?}, expected one of {:?} (tolerance {tol})",
        candidates.iter().map(|c| unorm8(*c)).collect::<Vec<_>>()
    );
}

// ---------------------------------------------------------------------------------------------
// The camera: gluLookAt + gluPerspective, worked out in f64 (docs/scene-format.md, "Camera")

struct View {
    eye: DVec3,
    /// gluLookAt's side, up and forward vectors.
    s: DVec3,
    u: DVec3,
    f: DVec3,
    width: f64,
    height: f64,
    tan_half_fovy: f64,
}

impl View {
    fn of(scene: &Scene) -> View {
        let c = &scene.camera;
        let f = (c.target - c.eye).normalize();
        let s = f.cross(c.up).normalize();
        let u = s.cross(f);
        let Projection::Perspective { fovy_deg } = c.projection else {
            panic!("the lecture examples use perspective cameras");
        };
        View {
            eye: c.eye,
            s,
            u,
            f,
            width: f64::from(scene.output.width),
            height: f64::from(scene.output.height),
            tan_half_fovy: (fovy_deg / 2.0).to_radians().tan(),
        }
    }

    fn aspect(&self) -> f64 {
        self.width / self.height
    }

    /// Window coordinates of a world point: x to the right, y DOWN (PNG row 0 is the top),
    /// pixel (i, j) covering [i, i+1) x [j, j+1).
    fn window(&self, p: DVec3) -> DVec2 {
        let d = p - self.eye;
        let depth = self.f.dot(d);
        assert!(depth > 0.0, "{p} is behind the camera");
        let ndc_x = self.s.dot(d) / (depth * self.tan_half_fovy * self.aspect());
        let ndc_y = self.u.dot(d) / (depth * self.tan_half_fovy);
        DVec2::new(
            (ndc_x + 1.0) / 2.0 * self.width,
            (1.0 - ndc_y) / 2.0 * self.height,
        )
    }

    /// The pixel a world point falls in.
    fn pixel(&self, p: DVec3) -> (u32, u32) {
        let w = self.window(p);
        assert!(
            w.x >= 0.0 && w.y >= 0.0 && w.x < self.width && w.y < self.height,
            "{p} is outside the view"
        );
        (w.x as u32, w.y as u32)
    }

    /// The unit direction of the ray through the centre of pixel (x, y).
    fn ray(&self, x: u32, y: u32) -> DVec3 {
        let ndc_x = 2.0 * (f64::from(x) + 0.5) / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * (f64::from(y) + 0.5) / self.height;
        (self.f
            + self.s * (ndc_x * self.tan_half_fovy * self.aspect())
            + self.u * (ndc_y * self.tan_half_fovy))
            .normalize()
    }

    /// The size of one pixel, in world units, at distance `distance` from the eye.
    fn pixel_size_at(&self, distance: f64) -> f64 {
        2.0 * distance * self.tan_half_fovy / self.height
    }
}

// ---------------------------------------------------------------------------------------------
// The lighting: the lecture's formula (common::phong) with the scene's lights and terms

struct Lighting {
    eye: DVec3,
    ia: DVec3,
    /// Positions relative to the eye: a translated world frame, in which `phong`'s V = -P/|P|
    /// is the direction to the eye (dot products do not care about the rotation to eye space).
    lights: Vec<RefLight>,
}

impl Lighting {
    fn of(scene: &Scene) -> Lighting {
        let lights = scene
            .lights
            .iter()
            .map(|l| {
                assert_eq!(l.space, LightSpace::World, "the examples use world lights");
                RefLight {
                    position: l.position - scene.camera.eye,
                    color: l.color,
                }
            })
            .collect();
        Lighting {
            eye: scene.camera.eye,
            ia: scene.ambient,
            lights,
        }
    }

    /// The colour at world point `p` with normal `n`.
    fn at(&self, m: RefMaterial, p: DVec3, n: DVec3) -> DVec3 {
        phong(p - self.eye, n, self.ia, m, &self.lights)
    }
}

/// Object `i`'s material as the scene states it, with the terms the scene leaves out zeroed
/// (a term not evaluated contributes exactly what a zero coefficient does).
fn material(scene: &Scene, i: usize) -> RefMaterial {
    let m = scene.objects[i].material.apply(Material::default());
    let t = scene.shading.terms;
    let on = |b: bool, v: DVec3| if b { v } else { DVec3::ZERO };
    RefMaterial {
        ka: on(t.ambient, m.ka),
        kd: on(t.diffuse, m.kd),
        ks: on(t.specular, m.ks),
        n: m.shininess,
    }
}

fn angle(a: DVec3, b: DVec3) -> f64 {
    a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos()
}

/// The point of the unit sphere at the origin where R = V: N halves the angle between the
/// directions to the light and to the eye (found by fixed-point iteration).
fn mirror_point(light: DVec3, eye: DVec3) -> DVec3 {
    let mut p = (light.normalize() + eye.normalize()).normalize();
    for _ in 0..100 {
        p = ((light - p).normalize() + (eye - p).normalize()).normalize();
    }
    p
}

// ---------------------------------------------------------------------------------------------
// Geometry: planar polygons in world space, ray casting, normals, interpolation

#[derive(Clone, Debug)]
struct Polygon {
    /// 3 or 4 coplanar corners, counter-clockwise seen from outside.
    corners: Vec<DVec3>,
    normal: DVec3,
}

impl Polygon {
    /// `outward`: any vector on the outer side; the corners are reordered to match it.
    fn new(mut corners: Vec<DVec3>, outward: DVec3) -> Polygon {
        let mut normal = newell(&corners);
        if normal.dot(outward) < 0.0 {
            corners.reverse();
            normal = -normal;
        }
        Polygon { corners, normal }
    }

    fn centroid(&self) -> DVec3 {
        self.corners.iter().sum::<DVec3>() / self.corners.len() as f64
    }

    /// Where the ray hits the polygon's plane from the front, and how far that point lies
    /// inside the polygon (negative: outside).
    fn hit(&self, origin: DVec3, dir: DVec3) -> Option<(f64, DVec3, f64)> {
        let den = self.normal.dot(dir);
        if den >= -1e-12 {
            return None;
        }
        let t = self.normal.dot(self.corners[0] - origin) / den;
        if t <= 0.0 {
            return None;
        }
        let p = origin + dir * t;
        let inside = (0..self.corners.len())
            .map(|k| {
                let a = self.corners[k];
                let b = self.corners[(k + 1) % self.corners.len()];
                (b - a).cross(p - a).dot(self.normal) / (b - a).length()
            })
            .fold(f64::INFINITY, f64::min);
        Some((t, p, inside))
    }
}

/// Newell's normal of a planar polygon (unit).
fn newell(c: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for k in 0..c.len() {
        let (a, b) = (c[k], c[(k + 1) % c.len()]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n.normalize()
}

/// Margins, in pixels, that a pixel centre must keep from the edges of the polygon it is checked
/// against. Where colours jump at edges (face normals, flat shading, an object's outline), a
/// centre near an edge could be covered by the neighbour after rounding: keep well inside.
const WELL_INSIDE: f64 = 0.6;
/// Smooth shading with shared vertex normals is continuous across edges, so a pixel near one
/// has (almost) the same colour on either side: any covered pixel may be checked.
const CONTINUOUS: f64 = 0.05;

/// The polygon a pixel's ray meets first, and where.
struct Hit {
    polygon: usize,
    point: DVec3,
}

/// The nearest polygon the ray meets, if the point is at least `margin_px` pixels inside it
/// (a pixel whose centre lies that near an edge could be covered by either neighbour).
fn cast(view: &View, polys: &[Polygon], x: u32, y: u32, margin_px: f64) -> Option<Hit> {
    cast_among(view, polys, 0..polys.len(), x, y, margin_px)
}

fn cast_among(
    view: &View,
    polys: &[Polygon],
    candidates: impl IntoIterator<Item = usize>,
    x: u32,
    y: u32,
    margin_px: f64,
) -> Option<Hit> {
    let dir = view.ray(x, y);
    let mut best: Option<(f64, usize, DVec3, f64)> = None;
    for i in candidates {
        if let Some((t, p, inside)) = polys[i].hit(view.eye, dir) {
            // A hit a hair outside a polygon may still be covered by it after rounding: keep
            // it, so that the pixel is rejected below rather than given to a farther polygon.
            let slack = view.pixel_size_at(t) * 0.05;
            if inside > -slack && best.is_none_or(|b| t < b.0) {
                best = Some((t, i, p, inside));
            }
        }
    }
    let (t, polygon, point, inside) = best?;
    // Seen at a grazing angle, a pixel covers more of the surface.
    let cos = polys[polygon].normal.dot(-dir).max(0.2);
    (inside >= margin_px * view.pixel_size_at(t) / cos).then_some(Hit { polygon, point })
}

/// Polygons grouped by the object they belong to, each group behind its bounding sphere, so
/// that a ray tries only the objects it passes near.
struct Objects<'a> {
    polys: &'a [Polygon],
    groups: Vec<(DVec3, f64, Vec<usize>)>,
}

impl<'a> Objects<'a> {
    /// `objects[i]`: the object polygon `i` belongs to.
    fn new(polys: &'a [Polygon], objects: &[usize]) -> Objects<'a> {
        let mut members: HashMap<usize, Vec<usize>> = HashMap::new();
        for (i, &o) in objects.iter().enumerate() {
            members.entry(o).or_default().push(i);
        }
        let groups = members
            .into_values()
            .map(|m| {
                let corners = || m.iter().flat_map(|&i| &polys[i].corners);
                let centre = corners().sum::<DVec3>() / corners().count() as f64;
                let radius = corners().map(|c| c.distance(centre)).fold(0.0, f64::max);
                (centre, radius * 1.01, m)
            })
            .collect();
        Objects { polys, groups }
    }

    fn cast(&self, view: &View, x: u32, y: u32, margin_px: f64) -> Option<Hit> {
        let dir = view.ray(x, y);
        let passes_near = |(c, r, _): &&(DVec3, f64, Vec<usize>)| {
            let oc = *c - view.eye;
            (oc - dir * oc.dot(dir)).length() <= *r
        };
        let near = self
            .groups
            .iter()
            .filter(passes_near)
            .flat_map(|g| g.2.iter().copied());
        cast_among(view, self.polys, near, x, y, margin_px)
    }
}

/// A flat horizontal mesh (the grid OBJs) with its polygons bucketed by where they lie in x
/// and z, so that a ray cast tries only the few polygons around the point it meets the plane.
struct FlatMesh {
    polys: Vec<Polygon>,
    height: f64,
    bucket: f64,
    buckets: HashMap<(i64, i64), Vec<usize>>,
}

impl FlatMesh {
    fn new(polys: Vec<Polygon>) -> FlatMesh {
        let height = polys[0].corners[0].y;
        assert!(polys.iter().flat_map(|p| &p.corners).all(|c| c.y == height));
        let bucket = 0.5;
        let key = |v: f64| (v / bucket).floor() as i64;
        let mut buckets: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (i, p) in polys.iter().enumerate() {
            let (lo, hi) = p
                .corners
                .iter()
                .fold((DVec3::MAX, DVec3::MIN), |(lo, hi), c| {
                    (lo.min(*c), hi.max(*c))
                });
            for bx in key(lo.x)..=key(hi.x) {
                for bz in key(lo.z)..=key(hi.z) {
                    buckets.entry((bx, bz)).or_default().push(i);
                }
            }
        }
        FlatMesh {
            polys,
            height,
            bucket,
            buckets,
        }
    }

    fn cast(&self, view: &View, x: u32, y: u32, margin_px: f64) -> Option<Hit> {
        let dir = view.ray(x, y);
        let t = (self.height - view.eye.y) / dir.y;
        if t.is_nan() || t <= 0.0 {
            return None;
        }
        let p = view.eye + dir * t;
        let key = |v: f64| (v / self.bucket).floor() as i64;
        let near = self.buckets.get(&(key(p.x), key(p.z)))?;
        cast_among(view, &self.polys, near.iter().copied(), x, y, margin_px)
    }
}

/// Generated vertex normals, per corner of each polygon, as docs/scene-format.md and
/// ARCHITECTURE.md define them: corners are welded by position; each takes the sum of the
/// normals of the polygons at its position whose normal is within `crease_deg` of its own
/// polygon's, weighted by the polygon's interior angle there (a planar quad cut in two
/// triangles has the same angle sum at each corner, so quads can stand for their triangles).
fn vertex_normals(polys: &[Polygon], crease_deg: f64) -> Vec<Vec<DVec3>> {
    let key = |p: DVec3| (p * 1e6).round().as_i64vec3().to_array();
    let mut at: HashMap<[i64; 3], Vec<(DVec3, f64)>> = HashMap::new();
    for poly in polys {
        for (k, &c) in poly.corners.iter().enumerate() {
            let n = poly.corners.len();
            let (prev, next) = (poly.corners[(k + n - 1) % n], poly.corners[(k + 1) % n]);
            at.entry(key(c))
                .or_default()
                .push((poly.normal, angle(next - c, prev - c)));
        }
    }
    let min_dot = crease_deg.to_radians().cos() - 1e-9;
    polys
        .iter()
        .map(|poly| {
            poly.corners
                .iter()
                .map(|&c| {
                    at[&key(c)]
                        .iter()
                        .filter(|(n, _)| crease_deg >= 180.0 || n.dot(poly.normal) >= min_dot)
                        .map(|(n, w)| *n * *w)
                        .sum::<DVec3>()
                        .normalize()
                })
                .collect()
        })
        .collect()
}

/// Barycentric coordinates of `p` (in the triangle's plane) in triangle abc.
fn barycentric(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> [f64; 3] {
    let n = (b - a).cross(c - a);
    let area = n.length_squared();
    let wa = (c - b).cross(p - b).dot(n) / area;
    let wb = (a - c).cross(p - c).dot(n) / area;
    [wa, wb, 1.0 - wa - wb]
}

/// The colours smooth (Gouraud) shading can give at point `p` of a polygon with these corner
/// colours: interpolated in the triangle that contains `p` (perspective-correct interpolation
/// is interpolation in the 3D triangle). A quad yields one candidate per diagonal.
fn smooth_candidates(poly: &Polygon, colours: &[DVec3], p: DVec3) -> Vec<DVec3> {
    let c = &poly.corners;
    let triangles: Vec<[usize; 3]> = if c.len() == 3 {
        vec![[0, 1, 2]]
    } else {
        vec![[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]]
    };
    let mut out = Vec::new();
    for t in triangles {
        let w = barycentric(c[t[0]], c[t[1]], c[t[2]], p);
        if w.iter().all(|&x| x >= -1e-6) {
            out.push(colours[t[0]] * w[0] + colours[t[1]] * w[1] + colours[t[2]] * w[2]);
        }
    }
    assert!(!out.is_empty(), "{p} is not inside the polygon");
    out
}

/// How an example's corner normals are chosen (docs/scene-format.md, `shading.normals`).
#[derive(Clone, Copy)]
enum Normals<'a> {
    /// Each corner takes its polygon's normal.
    Face,
    /// Generated, shared within the crease angle.
    Vertex(&'a [Vec<DVec3>]),
}

/// The lit colour of each corner of polygon `i`.
fn corner_colours(
    lighting: &Lighting,
    m: RefMaterial,
    polys: &[Polygon],
    normals: Normals,
    i: usize,
) -> Vec<DVec3> {
    let poly = &polys[i];
    poly.corners
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let n = match normals {
                Normals::Face => poly.normal,
                Normals::Vertex(v) => v[i][k],
            };
            lighting.at(m, c, n)
        })
        .collect()
}

/// The scene's model matrix M = T * Rz * Ry * Rx * S (docs/scene-format.md), in f64.
fn model_matrix(scene: &Scene, i: usize) -> DMat4 {
    let o = &scene.objects[i];
    let r = o.rotate_deg;
    DMat4::from_translation(o.translate)
        * DMat4::from_rotation_z(r.z.to_radians())
        * DMat4::from_rotation_y(r.y.to_radians())
        * DMat4::from_rotation_x(r.x.to_radians())
        * DMat4::from_scale(o.scale)
}

/// The `sphere` shape: radius 1, `stacks` bands from +y to -y, `slices` around y
/// (docs/scene-format.md), with the vertex layout its documentation in src/mesh/shapes.rs
/// gives: ring r at polar angle pi r / stacks, its vertex j at azimuth 2 pi j / slices from
/// +x towards -z. Cell (band b, slice j) is a triangle at the poles, a quad
/// elsewhere; cells are stored band by band. Object space = world space (unmoved spheres).
struct UvSphere {
    stacks: u32,
    slices: u32,
    cells: Vec<Polygon>,
}

impl UvSphere {
    fn of(scene: &Scene, i: usize) -> UvSphere {
        let Geometry::Sphere { stacks, slices } = scene.objects[i].geometry else {
            panic!("object {i} is not a sphere");
        };
        assert_eq!(model_matrix(scene, i), DMat4::IDENTITY, "unmoved sphere");
        let vertex = |r: u32, j: u32| {
            let phi = PI * f64::from(r) / f64::from(stacks);
            let theta = 2.0 * PI * f64::from(j % slices) / f64::from(slices);
            DVec3::new(phi.sin() * theta.cos(), phi.cos(), -phi.sin() * theta.sin())
        };
        let mut cells = Vec::new();
        for b in 0..stacks {
            for j in 0..slices {
                let mut corners = vec![vertex(b, j), vertex(b + 1, j)];
                if b + 1 < stacks {
                    corners.push(vertex(b + 1, j + 1));
                }
                if b > 0 {
                    corners.push(vertex(b, j + 1));
                }
                let outward = corners.iter().sum::<DVec3>();
                cells.push(Polygon::new(corners, outward));
            }
        }
        UvSphere {
            stacks,
            slices,
            cells,
        }
    }

    /// The cell under pixel (x, y), found through the exact sphere and its neighbours.
    fn cast(&self, view: &View, x: u32, y: u32, margin_px: f64) -> Option<Hit> {
        let dir = view.ray(x, y);
        let b = view.eye.dot(dir);
        let disc = b * b - (view.eye.length_squared() - 1.0);
        if disc < 0.0 {
            return None;
        }
        let q = view.eye + dir * (-b - disc.sqrt());
        let phi = q.y.clamp(-1.0, 1.0).acos();
        let theta = (-q.z).atan2(q.x).rem_euclid(2.0 * PI);
        let band = ((phi / PI * f64::from(self.stacks)) as i64).min(i64::from(self.stacks) - 1);
        let slice = (theta / (2.0 * PI) * f64::from(self.slices)) as i64;
        let (stacks, slices) = (i64::from(self.stacks), i64::from(self.slices));
        let mut near = Vec::new();
        for db in -1..=1 {
            for dj in -1..=1 {
                let bb = band + db;
                if (0..stacks).contains(&bb) {
                    near.push((bb * slices + (slice + dj).rem_euclid(slices)) as usize);
                }
            }
        }
        cast_among(view, &self.cells, near, x, y, margin_px)
    }
}

/// The `cube` shape (edge 2, centred), moved by object `i`'s model matrix: 6 quads.
fn cube_faces(scene: &Scene, i: usize) -> Vec<Polygon> {
    let m = model_matrix(scene, i);
    let centre = m.transform_point3(DVec3::ZERO);
    let mut faces = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let n = DVec3::AXES[axis] * sign;
            let (u, v) = (DVec3::AXES[(axis + 1) % 3], DVec3::AXES[(axis + 2) % 3]);
            let corners = [-u - v, u - v, u + v, -u + v]
                .map(|c| m.transform_point3(n + c))
                .to_vec();
            faces.push(Polygon::new(corners, m.transform_point3(n) - centre));
        }
    }
    faces
}

/// Object `i`'s OBJ file, triangle by triangle, moved by its model matrix.
fn obj_triangles(scene: &Scene, i: usize) -> Vec<Polygon> {
    let Geometry::Mesh(path) = &scene.objects[i].geometry else {
        panic!("object {i} is not a mesh");
    };
    let text = std::fs::read_to_string(path).unwrap();
    let m = model_matrix(scene, i);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let v: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
                positions.push(m.transform_point3(DVec3::new(v[0], v[1], v[2])));
            }
            Some("f") => {
                let idx: Vec<usize> = words
                    .map(|w| w.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                    .collect();
                assert_eq!(idx.len(), 3, "the example meshes are triangles");
                let corners: Vec<DVec3> = idx.iter().map(|&k| positions[k]).collect();
                // Counter-clockwise in the file: keep the order (outward = its own normal).
                let n = newell(&corners);
                triangles.push(Polygon::new(corners, n));
            }
            _ => {}
        }
    }
    triangles
}

// ---------------------------------------------------------------------------------------------
// Slide 10's summary table, row by row: ambient, diffuse (Lambert), specular (Phong)

#[test]
fn ambient_alone_gives_one_colour_over_the_whole_object_from_either_eye() {
    // Ia·ka = 0.5·(0.9, 0.5, 0.3) = (0.45, 0.25, 0.15) -> (114.75, 63.75, 38.25).
    let expected = [115, 64, 38];
    for name in ["ambient-eye-a.toml", "ambient-eye-b.toml"] {
        let (scene, img) = render_example(name, 96, 96);
        assert!(
            !scene.lights.is_empty(),
            "{name}: the light is there, and ignored"
        );
        let m = material(&scene, 0);
        assert_eq!(unorm8(scene.ambient * m.ka), expected, "{name}: Ia·ka");
        let view = View::of(&scene);
        let bg = background(&scene);
        let mut inside = 0;
        for y in 0..img.height() {
            for x in 0..img.width() {
                // Distance from the sphere's centre (the origin) to the pixel's ray.
                let d = view.ray(x, y);
                let miss = (view.eye - d * view.eye.dot(d)).length();
                if miss < 0.97 {
                    assert_eq!(img.get_pixel(x, y).0, expected, "{name}: pixel ({x}, {y})");
                    inside += 1;
                } else if miss > 1.0 {
                    assert_eq!(img.get_pixel(x, y).0, bg, "{name}: outside, ({x}, {y})");
                }
            }
        }
        assert!(
            inside > 3000,
            "{name}: the sphere fills the view ({inside} px)"
        );
    }
}

/// Renders an eye-a/eye-b pair and checks they differ only in the eye.
fn eye_pair(model: &str, size: u32) -> [(Scene, RgbImage); 2] {
    let pair = ["a", "b"].map(|e| render_example(&format!("{model}-eye-{e}.toml"), size, size));
    let (a, b) = (&pair[0].0, &pair[1].0);
    assert_eq!(a.lights, b.lights, "{model}: same light");
    assert_eq!(a.objects, b.objects, "{model}: same sphere");
    assert_eq!(a.shading, b.shading, "{model}: same terms");
    assert_ne!(a.camera.eye, b.camera.eye, "{model}: two eyes");
    pair
}

#[test]
fn lambert_a_surface_point_keeps_its_colour_whichever_eye_looks_at_it() {
    let pair = eye_pair("lambert", 128);
    let scene = &pair[0].0;
    let m = material(scene, 0);
    let light = scene.lights[0].position;
    let sphere = UvSphere::of(scene, 0);
    let shared = vertex_normals(&sphere.cells, 180.0);
    // Surface points seen well from both eyes.
    let mut points = Vec::new();
    for lat in (-60..=80).step_by(5) {
        for lon in (0..360).step_by(5) {
            let (la, lo) = (f64::from(lat).to_radians(), f64::from(lon).to_radians());
            let p = DVec3::new(la.cos() * lo.sin(), la.sin(), la.cos() * lo.cos());
            let seen = pair
                .iter()
                .all(|(s, _)| p.dot((s.camera.eye - p).normalize()) > 0.35);
            if seen {
                points.push(p); // lit or not: where N·L <= 0, both eyes must see black
            }
        }
    }
    assert!(points.len() > 40, "{} points", points.len());
    let mut compared = 0;
    for &p in &points {
        let mut seen_colours = Vec::new();
        for (scene, img) in &pair {
            let view = View::of(scene);
            let lighting = Lighting::of(scene);
            let (x, y) = view.pixel(p);
            let Some(hit) = sphere.cast(&view, x, y, CONTINUOUS) else {
                continue; // too near an edge of the mesh to say which triangle covers it
            };
            let colours = corner_colours(
                &lighting,
                m,
                &sphere.cells,
                Normals::Vertex(&shared),
                hit.polygon,
            );
            let expected = smooth_candidates(&sphere.cells[hit.polygon], &colours, hit.point);
            assert_one_of(img.get_pixel(x, y).0, &expected, 1, &format!("point {p}"));
            // The same model without the eye: Lambert at the exact surface point.
            let q = hit.point.normalize();
            let lambert = m.kd * q.dot((light - q).normalize()).max(0.0);
            assert_close(
                img.get_pixel(x, y).0,
                unorm8(lambert),
                2,
                &format!("Lambert at {q}"),
            );
            seen_colours.push(img.get_pixel(x, y).0);
        }
        if let [a, b] = seen_colours[..] {
            // The two pixels lie within a pixel of p, so they may differ by the change of
            // colour over a pixel, never by more.
            assert_close(a, b, 4, &format!("point {p} from both eyes"));
            compared += 1;
        }
    }
    assert!(compared > 30, "{compared} points compared");
    // Where N points at the light (the light is at 5·(0, 0.6, 0.8)), cos Φ = 1: both eyes see
    // If·kd = (0.9, 0.5, 0.3) -> (229.5, 127.5, 76.5), the brightest colour on the sphere.
    let top = DVec3::new(0.0, 0.6, 0.8);
    assert!((light.normalize() - top).length() < 1e-12);
    for (scene, img) in &pair {
        let (x, y) = View::of(scene).pixel(top);
        assert_close(img.get_pixel(x, y).0, [230, 128, 77], 1, "facing the light");
    }
}

#[test]
fn phong_the_highlight_moves_on_the_surface_when_the_eye_moves() {
    let pair = eye_pair("phong", 128);
    let light = pair[0].0.lights[0].position;
    let m = material(&pair[0].0, 0);
    let sphere = UvSphere::of(&pair[0].0, 0);
    let shared = vertex_normals(&sphere.cells, 180.0);
    let mirror = pair
        .each_ref()
        .map(|(s, _)| mirror_point(light, s.camera.eye));
    assert!(
        angle(mirror[0], mirror[1]) > 0.3,
        "the two mirror points are apart on the sphere"
    );
    for (k, (scene, img)) in pair.iter().enumerate() {
        let view = View::of(scene);
        let lighting = Lighting::of(scene);
        // Every pixel the reference can place matches it (specular only: the rest is black).
        let mut checked = 0;
        for y in 0..img.height() {
            for x in 0..img.width() {
                if let Some(hit) = sphere.cast(&view, x, y, CONTINUOUS) {
                    let colours = corner_colours(
                        &lighting,
                        m,
                        &sphere.cells,
                        Normals::Vertex(&shared),
                        hit.polygon,
                    );
                    let expected =
                        smooth_candidates(&sphere.cells[hit.polygon], &colours, hit.point);
                    assert_one_of(img.get_pixel(x, y).0, &expected, 1, &format!("({x}, {y})"));
                    checked += 1;
                }
            }
        }
        assert!(checked > 3000, "{checked} pixels checked");
        // The brightest pixel shows the sphere at its mirror point for THIS eye.
        let (x, y, peak) = brightest(img);
        let hit = sphere
            .cast(&view, x, y, 0.0)
            .expect("the peak is on the sphere");
        assert!(
            angle(hit.point, mirror[k]) < 0.08,
            "eye {k}: highlight at {}, mirror point {}",
            hit.point,
            mirror[k]
        );
        // White light, grey ks: a grey highlight, close to If·ks = 0.7 -> 178.5.
        assert!(peak[0] == peak[1] && peak[1] == peak[2], "{peak:?}");
        assert!((160..=179).contains(&peak[0]), "{peak:?}");
        // The other eye's highlight point is dark from here: the highlight has moved.
        let (ox, oy) = view.pixel(mirror[1 - k]);
        let there = img.get_pixel(ox, oy).0;
        assert!(
            there[0] < 10,
            "eye {k}: the other eye's highlight point reads {there:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The full model: the sum over several lights

#[test]
fn full_model_adds_each_light_and_casts_no_shadows() {
    let (scene, img) = render_example("full-model-three-lights.toml", 192, 128);
    assert_eq!(scene.lights.len(), 3);
    let view = View::of(&scene);
    let lighting = Lighting::of(&scene);
    let sphere = UvSphere::of(&scene, 0);
    let shared = vertex_normals(&sphere.cells, 180.0);
    let floor = FlatMesh::new(obj_triangles(&scene, 1));
    let (m_sphere, m_floor) = (material(&scene, 0), material(&scene, 1));
    let green = scene.lights[1].position;
    let (mut on_sphere, mut on_floor, mut in_shadow) = (0, 0, 0);
    for y in (0..img.height()).step_by(2) {
        for x in (0..img.width()).step_by(2) {
            let pixel = img.get_pixel(x, y).0;
            let s = sphere.cast(&view, x, y, CONTINUOUS);
            let f = floor.cast(&view, x, y, CONTINUOUS);
            let dist = |h: &Hit| (h.point - view.eye).length();
            let expected = match (&s, &f) {
                (Some(hs), fh) if fh.as_ref().is_none_or(|hf| dist(hs) < dist(hf)) => {
                    on_sphere += 1;
                    let c = corner_colours(
                        &lighting,
                        m_sphere,
                        &sphere.cells,
                        Normals::Vertex(&shared),
                        hs.polygon,
                    );
                    smooth_candidates(&sphere.cells[hs.polygon], &c, hs.point)
                }
                (_, Some(hf)) => {
                    // The sphere must not be in front (a near-edge sphere pixel is skipped).
                    let d = view.ray(x, y);
                    let miss = (view.eye - d * view.eye.dot(d)).length();
                    if miss < 1.02 && view.eye.dot(d) < 0.0 {
                        continue;
                    }
                    on_floor += 1;
                    // Does the sphere stand between this floor point and the green light?
                    let to_light = (green - hf.point).normalize();
                    let b = hf.point.dot(to_light);
                    if b < 0.0 && hf.point.length_squared() - b * b < 1.0 {
                        in_shadow += 1;
                    }
                    // The floor is planar: its vertex normals are its face normal, (0, 1, 0).
                    let c =
                        corner_colours(&lighting, m_floor, &floor.polys, Normals::Face, hf.polygon);
                    smooth_candidates(&floor.polys[hf.polygon], &c, hf.point)
                }
                _ => continue,
            };
            assert_one_of(pixel, &expected, 1, &format!("({x}, {y})"));
        }
    }
    assert!(on_sphere > 200 && on_floor > 1500, "{on_sphere} {on_floor}");
    assert!(
        in_shadow > 100,
        "{in_shadow} floor pixels in the sphere's shadow, lit"
    );
    // Each light's own highlight, in its own colour, where the mirror point is for it.
    for (i, dominant) in [(0, 0), (2, 2)] {
        let l = scene.lights[i].position;
        let h = mirror_point(l, view.eye);
        let (x, y) = view.pixel(h);
        let p = img.get_pixel(x, y).0;
        let others = (0..3).filter(|&c| c != dominant);
        assert!(
            others.clone().all(|c| p[dominant] > p[c] + 60),
            "light {i}'s highlight at ({x}, {y}) is {p:?}"
        );
        assert!(p[dominant] > 200, "light {i}'s highlight {p:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Exercise 48: polished red plastic (and the red metal it is contrasted with)

#[test]
fn exercise_48_red_plastic_has_a_white_highlight_and_red_metal_a_red_one() {
    for (name, white) in [
        ("exercise-48-red-plastic.toml", true),
        ("exercise-48-red-metal.toml", false),
    ] {
        let (scene, img) = render_example(name, 128, 128);
        let m = material(&scene, 0);
        assert!(m.ka.y == 0.0 && m.ka.z == 0.0 && m.kd.y == 0.0 && m.kd.z == 0.0);
        assert!(m.n >= 50.0, "polished: a high exponent");
        let view = View::of(&scene);
        let lighting = Lighting::of(&scene);
        let sphere = UvSphere::of(&scene, 0);
        let shared = vertex_normals(&sphere.cells, 180.0);
        let bg = background(&scene);
        let object = object_pixels(&img, bg);
        assert!(object.len() > 3000);
        for &(x, y, p) in &object {
            if white {
                // Only the white specular term adds green or blue, and equally.
                assert_eq!(p[1], p[2], "plastic at ({x}, {y}): {p:?}");
            } else {
                assert_eq!([p[1], p[2]], [0, 0], "metal at ({x}, {y}): {p:?}");
            }
            if let Some(hit) = sphere.cast(&view, x, y, CONTINUOUS) {
                let c = corner_colours(
                    &lighting,
                    m,
                    &sphere.cells,
                    Normals::Vertex(&shared),
                    hit.polygon,
                );
                let expected = smooth_candidates(&sphere.cells[hit.polygon], &c, hit.point);
                assert_one_of(p, &expected, 1, &format!("{name} ({x}, {y})"));
            }
        }
        let h = mirror_point(scene.lights[0].position, view.eye);
        let (x, y, peak) = brightest(&img);
        let hit = sphere.cast(&view, x, y, 0.0).unwrap();
        assert!(
            angle(hit.point, h) < 0.08,
            "{name}: highlight at the mirror point"
        );
        if white {
            // Red saturated by kd + ks, green = blue up to If·ks = 0.8 -> 204 (the vertex
            // nearest the mirror point is up to ~2 degrees off it; cos^80 of twice that
            // is ~0.8): a near-white highlight.
            assert_eq!(peak[0], 255, "{peak:?}");
            assert!(peak[1] > 150, "{peak:?}");
            // Outside the small highlight the sphere is pure red.
            let red_only = object.iter().filter(|(_, _, p)| p[1] == 0).count();
            assert!(
                red_only * 10 > object.len() * 9,
                "{red_only} of {}",
                object.len()
            );
        } else {
            assert_eq!(peak, [255, 0, 0]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Exercise 6: two grey cubes, a green light at (20, 1, 2)

/// The corners of an axis-aligned cube of edge 2 centred at `c`, and the normal of each face.
fn exercise_6_faces(c: DVec3) -> Vec<(DVec3, [DVec3; 4])> {
    let mut out = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let n = DVec3::AXES[axis] * sign;
            let (u, v) = (DVec3::AXES[(axis + 1) % 3], DVec3::AXES[(axis + 2) % 3]);
            out.push((n, [-u - v, u - v, u + v, -u + v].map(|d| c + n + d)));
        }
    }
    out
}

#[test]
fn exercise_6_only_the_plus_x_faces_are_lit_per_vertex_worked_in_f64() {
    // The exercise's answer, from the formula alone: N·L > 0 at a vertex only on +x faces.
    let light = DVec3::new(20.0, 1.0, 2.0);
    for centre in [DVec3::new(2.0, 1.0, 2.0), DVec3::new(5.0, 1.0, 2.0)] {
        for (n, corners) in exercise_6_faces(centre) {
            for v in corners {
                let ndl = n.dot((light - v).normalize());
                if n == DVec3::X {
                    assert!(ndl > 0.99, "{n} at {v}: {ndl}");
                } else {
                    assert!(ndl < 0.0, "{n} at {v}: {ndl}");
                }
            }
        }
    }
}

#[test]
fn exercise_6_the_face_x_3_is_in_the_shadow_of_cube_2() {
    // Every point of cube 1's face x = 3 sees the light through cube 2: the segment to the
    // light crosses x = 4..6 with y in [0, 2] and z in [1, 3].
    let light = DVec3::new(20.0, 1.0, 2.0);
    for i in 0..=10 {
        for k in 0..=10 {
            let p = DVec3::new(3.0, f64::from(i) / 5.0, 1.0 + f64::from(k) / 5.0);
            for x in [4.0, 5.0, 6.0] {
                let q = p + (light - p) * ((x - 3.0) / 17.0);
                assert!(
                    (0.0..=2.0).contains(&q.y) && (1.0..=3.0).contains(&q.z),
                    "{p} -> {q}"
                );
            }
        }
    }
}

#[test]
fn exercise_6_the_face_x_3_is_lit_through_cube_2_and_the_rest_is_ambient() {
    for (name, size) in [
        ("exercise-6-two-cubes.toml", (192, 128)),
        ("exercise-6-from-below.toml", (192, 128)),
    ] {
        let (scene, img) = render_example(name, size.0, size.1);
        assert_eq!(scene.shading.normals, NormalSource::Face);
        let view = View::of(&scene);
        let lighting = Lighting::of(&scene);
        let mut faces = cube_faces(&scene, 0);
        faces.extend(cube_faces(&scene, 1));
        let cubes = Objects::new(&faces, &[[0; 6], [1; 6]].concat());
        let m = material(&scene, 0);
        assert_eq!(
            scene.objects[0].material, scene.objects[1].material,
            "two cubes of the same grey metal"
        );
        // Ia·ka = 0.3·0.5 = 0.15 -> 38.25.
        let ambient = [38, 38, 38];
        let mut counts = HashMap::new();
        for y in 0..img.height() {
            for x in 0..img.width() {
                let Some(hit) = cubes.cast(&view, x, y, WELL_INSIDE) else {
                    continue;
                };
                let face = &faces[hit.polygon];
                let pixel = img.get_pixel(x, y).0;
                let c = corner_colours(&lighting, m, &faces, Normals::Face, hit.polygon);
                assert_one_of(
                    pixel,
                    &smooth_candidates(face, &c, hit.point),
                    1,
                    &format!("{name} ({x}, {y})"),
                );
                let (cube, n) = (hit.polygon / 6, face.normal.round());
                *counts
                    .entry((cube, n.to_array().map(|c| c as i32)))
                    .or_insert(0) += 1;
                if n == DVec3::X {
                    // Grey ambient plus green diffuse: 0.15 + 0.5·0.997 -> 165 (and a ~0
                    // specular term from these eyes).
                    assert_eq!([pixel[0], pixel[2]], [38, 38], "{name} ({x}, {y})");
                    assert!((164..=168).contains(&pixel[1]), "{pixel:?}");
                } else {
                    assert_eq!(pixel, ambient, "{name} ({x}, {y}), face {n}");
                }
            }
        }
        let seen = |cube: usize, n: [i32; 3]| counts.get(&(cube, n)).copied().unwrap_or(0);
        if name == "exercise-6-two-cubes.toml" {
            assert!(seen(0, [1, 0, 0]) > 300, "cube 1's face x = 3: {counts:?}");
            assert!(seen(1, [1, 0, 0]) > 100, "cube 2's face x = 6: {counts:?}");
            for n in [[0, 1, 0], [0, 0, 1]] {
                assert!(seen(0, n) > 300 && seen(1, n) > 300, "{n:?}: {counts:?}");
            }
        } else {
            for n in [[-1, 0, 0], [0, -1, 0], [0, 0, -1]] {
                assert!(seen(0, n) + seen(1, n) > 300, "{n:?}: {counts:?}");
            }
            assert!(counts.keys().all(|(_, n)| n != &[1, 0, 0]));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Flat versus Gouraud shading (the README's headline pair)

#[test]
fn flat_gives_each_triangle_one_vertex_colour_and_gouraud_interpolates() {
    let (flat_scene, flat) = render_example("flat.toml", 128, 128);
    let (smooth_scene, smooth) = render_example("smooth.toml", 128, 128);
    assert_eq!(flat_scene.objects, smooth_scene.objects, "the same mesh");
    assert_eq!(flat_scene.lights, smooth_scene.lights);
    assert_eq!(flat_scene.camera, smooth_scene.camera);
    assert_eq!(flat_scene.shading.mode, ShadingMode::Flat);
    assert_eq!(smooth_scene.shading.mode, ShadingMode::Smooth);
    let view = View::of(&flat_scene);
    let lighting = Lighting::of(&flat_scene);
    let m = material(&flat_scene, 0);
    let sphere = UvSphere::of(&flat_scene, 0);
    let shared = vertex_normals(&sphere.cells, 180.0);

    let mut per_cell: HashMap<usize, Vec<[u8; 3]>> = HashMap::new();
    let mut smooth_per_cell: HashMap<usize, Vec<[u8; 3]>> = HashMap::new();
    for y in 0..128 {
        for x in 0..128 {
            let Some(hit) = sphere.cast(&view, x, y, WELL_INSIDE) else {
                continue;
            };
            // Flat, face normals: the colour lit at one corner of the triangle (its last).
            let c = corner_colours(&lighting, m, &sphere.cells, Normals::Face, hit.polygon);
            assert_one_of(flat.get_pixel(x, y).0, &c, 1, &format!("flat ({x}, {y})"));
            per_cell
                .entry(hit.polygon)
                .or_default()
                .push(flat.get_pixel(x, y).0);
            // Smooth, vertex normals: the corner colours interpolated.
            let c = corner_colours(
                &lighting,
                m,
                &sphere.cells,
                Normals::Vertex(&shared),
                hit.polygon,
            );
            let expected = smooth_candidates(&sphere.cells[hit.polygon], &c, hit.point);
            assert_one_of(
                smooth.get_pixel(x, y).0,
                &expected,
                1,
                &format!("smooth ({x}, {y})"),
            );
            smooth_per_cell
                .entry(hit.polygon)
                .or_default()
                .push(smooth.get_pixel(x, y).0);
        }
    }
    let distinct = |v: &[[u8; 3]]| {
        let mut v = v.to_vec();
        v.sort();
        v.dedup();
        v.len()
    };
    // A cell is one triangle or two: at most two colours in flat shading...
    assert!(per_cell.len() > 100, "{} cells", per_cell.len());
    for (cell, colours) in &per_cell {
        assert!(distinct(colours) <= 2, "cell {cell}: {colours:?}");
    }
    // ...and many in smooth shading, wherever a cell covers enough pixels to show it.
    let big: Vec<_> = smooth_per_cell.values().filter(|v| v.len() >= 12).collect();
    let varied = big.iter().filter(|v| distinct(v) > 4).count();
    assert!(
        big.len() > 50 && varied * 10 > big.len() * 9,
        "{varied} of {}",
        big.len()
    );
    // Over the whole image: no more colours than triangles in flat shading, many more in smooth.
    let all = |img: &RgbImage| {
        distinct(
            &object_pixels(img, [0, 0, 0])
                .iter()
                .map(|p| p.2)
                .collect::<Vec<_>>(),
        )
    };
    let (nf, ns) = (all(&flat), all(&smooth));
    assert!(nf <= 16 * 32 * 2, "{nf} colours");
    assert!(ns > 4 * nf, "smooth {ns} colours, flat {nf}");
}

// ---------------------------------------------------------------------------------------------
// Problems of polygon shading

#[test]
fn a_highlight_in_the_middle_of_a_large_face_needs_finer_tessellation() {
    // 129 x 129: the centre pixel's centre lies on the view axis, over the face's centre.
    let (coarse_scene, coarse) = render_example("large-face-highlight-coarse.toml", 129, 129);
    let (fine_scene, fine) = render_example("large-face-highlight-fine.toml", 129, 129);
    let lighting = Lighting::of(&coarse_scene);
    let m = material(&coarse_scene, 0);
    assert_eq!(
        coarse_scene.objects[0].material,
        fine_scene.objects[0].material
    );
    let up = DVec3::Y;
    // Worked by hand (see the scene's comment): at a corner (2, 0, 2), N·L = 3/sqrt(17),
    // no specular: (0.02, 0.04, 0.08) + 0.728·(0.1, 0.2, 0.4) = (0.093, 0.186, 0.371).
    let corner = lighting.at(m, DVec3::new(2.0, 0.0, 2.0), up);
    assert_eq!(unorm8(corner), [24, 47, 95]);
    // At the centre: L = V = N, R·V = 1: 0.2·ka + kd + ks = (0.62, 0.74, 0.98).
    let peak = lighting.at(m, DVec3::ZERO, up);
    assert_eq!(unorm8(peak), [158, 189, 250]);

    // Two triangles: every pixel of the face is the corners' colour, the centre included.
    let face = object_pixels(&coarse, background(&coarse_scene));
    assert!(face.len() > 10000);
    for (x, y, p) in face {
        assert_close(p, unorm8(corner), 1, &format!("coarse ({x}, {y})"));
    }
    // The fine grid has a vertex at the centre: the highlight is back, its peak there.
    assert_close(fine.get_pixel(64, 64).0, unorm8(peak), 1, "fine, centre");
    let (_, _, max) = brightest(&fine);
    assert_close(max, unorm8(peak), 1, "the brightest pixel is the peak");
    // And every pixel of the fine grid is the interpolation of its own vertices' colours.
    let view = View::of(&fine_scene);
    let grid = FlatMesh::new(obj_triangles(&fine_scene, 0));
    for y in 0..129 {
        for x in 0..129 {
            if let Some(hit) = grid.cast(&view, x, y, CONTINUOUS) {
                let c = corner_colours(&lighting, m, &grid.polys, Normals::Face, hit.polygon);
                let e = smooth_candidates(&grid.polys[hit.polygon], &c, hit.point);
                assert_one_of(fine.get_pixel(x, y).0, &e, 1, &format!("fine ({x}, {y})"));
            }
        }
    }
}

#[test]
fn a_highlight_at_a_vertex_spreads_over_every_triangle_sharing_it() {
    let (scene, img) = render_example("vertex-highlight.toml", 129, 129);
    let view = View::of(&scene);
    let lighting = Lighting::of(&scene);
    let m = material(&scene, 0);
    let grid = obj_triangles(&scene, 0);
    assert_eq!(grid.len(), 32);
    let centre = DVec3::ZERO;
    let sharing: Vec<usize> = (0..grid.len())
        .filter(|&t| grid[t].corners.iter().any(|c| c.distance(centre) < 1e-9))
        .collect();
    assert_eq!(
        sharing.len(),
        6,
        "the centre vertex is shared by six triangles"
    );
    let specular_only = RefMaterial {
        ka: DVec3::ZERO,
        kd: DVec3::ZERO,
        ..m
    };
    for (t, tri) in grid.iter().enumerate() {
        let g = tri.centroid();
        let (x, y) = view.pixel(g);
        let hit = cast(&view, &grid, x, y, WELL_INSIDE).expect("the centroid is well inside");
        assert_eq!(hit.polygon, t);
        let c = corner_colours(&lighting, m, &grid, Normals::Face, t);
        let e = smooth_candidates(tri, &c, hit.point);
        assert_one_of(img.get_pixel(x, y).0, &e, 1, &format!("triangle {t}"));
        // The specular share the interpolation brings to the centroid, against the true
        // specular term at that point.
        let s = corner_colours(&lighting, specular_only, &grid, Normals::Face, t);
        let interpolated = smooth_candidates(tri, &s, hit.point)[0].x;
        let true_value = lighting.at(specular_only, hit.point, DVec3::Y).x;
        if sharing.contains(&t) {
            assert!(
                interpolated > 0.1,
                "triangle {t} lit by the vertex: {interpolated}"
            );
            assert!(
                true_value < 0.01,
                "where the true highlight is nil: {true_value}"
            );
        } else {
            assert!(interpolated < 0.001, "triangle {t}: {interpolated}");
        }
    }
    // The peak is the centre vertex: Ia·ka + If·kd + If·ks = (0.62, 0.74, 0.98).
    assert_close(img.get_pixel(64, 64).0, [158, 189, 250], 1, "centre vertex");
}

#[test]
fn a_light_close_to_a_large_polygon_is_lost_without_finer_tessellation() {
    let (coarse_scene, coarse) = render_example("close-light-coarse.toml", 128, 128);
    let (fine_scene, fine) = render_example("close-light-fine.toml", 128, 128);
    let lighting = Lighting::of(&coarse_scene);
    let m = material(&coarse_scene, 0);
    assert_eq!(
        coarse_scene.objects[0].material,
        fine_scene.objects[0].material
    );
    // By hand: right under the light N·L = 1: 0.2·0.8 + (1, 0.9, 0.7)·0.8 = (0.96, 0.88, 0.72);
    // at a corner N·L = 0.4/sqrt(8.16) = 0.140: (0.272, 0.2608, 0.238) -> (69.4, 66.5, 60.7).
    let under = lighting.at(m, DVec3::ZERO, DVec3::Y);
    let corner = lighting.at(m, DVec3::new(-2.0, 0.0, 2.0), DVec3::Y);
    assert_eq!(unorm8(under), [245, 224, 184]);
    assert_eq!(unorm8(corner), [69, 67, 61]);
    for (x, y, p) in object_pixels(&coarse, background(&coarse_scene)) {
        assert_close(p, unorm8(corner), 1, &format!("coarse ({x}, {y})"));
    }
    let view = View::of(&fine_scene);
    let (x, y) = view.pixel(DVec3::ZERO);
    let grid = FlatMesh::new(obj_triangles(&fine_scene, 0));
    let hit = grid.cast(&view, x, y, 0.0).unwrap();
    let c = corner_colours(&lighting, m, &grid.polys, Normals::Face, hit.polygon);
    assert_one_of(
        fine.get_pixel(x, y).0,
        &smooth_candidates(&grid.polys[hit.polygon], &c, hit.point),
        1,
        "fine, under the light",
    );
    assert_close(
        fine.get_pixel(x, y).0,
        unorm8(under),
        3,
        "fine, under the light",
    );
    assert!(coarse.get_pixel(x, y).0[0] + 150 < fine.get_pixel(x, y).0[0]);
}

/// Counts the steps in colour along the rows of the pixels `include` accepts: a difference
/// between two neighbours well above the differences on either side of it (a smooth ramp
/// changes by about as much at each pixel; an edge with a jump in colour stands out).
fn steps(img: &RgbImage, include: impl Fn(u32, u32) -> bool) -> usize {
    let mut steps = 0;
    for y in 0..img.height() {
        for x in 0..img.width().saturating_sub(3) {
            if !(x..x + 4).all(|k| include(k, y)) {
                continue;
            }
            let w: Vec<[u8; 3]> = (x..x + 4).map(|k| img.get_pixel(k, y).0).collect();
            let d = |i: usize| (0..3).map(|c| w[i][c].abs_diff(w[i + 1][c])).max().unwrap();
            if d(1) >= d(0).max(d(2)) + 8 {
                steps += 1;
            }
        }
    }
    steps
}

/// The pixels whose ray meets the side of object `object`'s cylinder.
fn side_pixels(
    scene: &Scene,
    polys: &[Polygon],
    objects: &[usize],
    object: usize,
) -> std::collections::HashSet<(u32, u32)> {
    let view = View::of(scene);
    let meshes = Objects::new(polys, objects);
    let mut out = std::collections::HashSet::new();
    for y in 0..scene.output.height {
        for x in 0..scene.output.width {
            if let Some(hit) = meshes.cast(&view, x, y, CONTINUOUS)
                && objects[hit.polygon] == object
                && is_side(&polys[hit.polygon])
            {
                out.insert((x, y));
            }
        }
    }
    out
}

/// Checks every pixel of the example against the reference for its polygons and normals; the
/// pixels of each polygon, by polygon.
fn check_polygons(
    scene: &Scene,
    img: &RgbImage,
    polys: &[Polygon],
    objects: &[usize],
    normals: Normals,
) -> HashMap<usize, Vec<[u8; 3]>> {
    let view = View::of(scene);
    let lighting = Lighting::of(scene);
    let meshes = Objects::new(polys, objects);
    let mut by_polygon: HashMap<usize, Vec<[u8; 3]>> = HashMap::new();
    for y in 0..img.height() {
        for x in 0..img.width() {
            if let Some(hit) = meshes.cast(&view, x, y, WELL_INSIDE) {
                let m = material(scene, objects[hit.polygon]);
                let c = corner_colours(&lighting, m, polys, normals, hit.polygon);
                let e = smooth_candidates(&polys[hit.polygon], &c, hit.point);
                assert_one_of(img.get_pixel(x, y).0, &e, 1, &format!("({x}, {y})"));
                by_polygon
                    .entry(hit.polygon)
                    .or_default()
                    .push(img.get_pixel(x, y).0);
            }
        }
    }
    by_polygon
}

#[test]
fn a_cube_with_shared_vertex_normals_looks_rounded_and_face_normals_fix_it() {
    let (vertex_scene, vertex_img) = render_example("cube-vertex-normals.toml", 128, 128);
    let (face_scene, face_img) = render_example("cube-face-normals.toml", 128, 128);
    let faces = cube_faces(&vertex_scene, 0);
    let objects = [0; 6];
    // Welded corners share the three faces' normals: each gets (±1, ±1, ±1)/sqrt(3).
    let shared = vertex_normals(&faces, vertex_scene.shading.crease_angle_deg);
    for (face, normals) in faces.iter().zip(&shared) {
        for (c, n) in face.corners.iter().zip(normals) {
            assert!((*n - *c / 3f64.sqrt()).length() < 1e-12, "{c}: {n}");
        }
    }
    let by_face = check_polygons(
        &vertex_scene,
        &vertex_img,
        &faces,
        &objects,
        Normals::Vertex(&shared),
    );
    assert_eq!(by_face.len(), 3, "three faces in view");
    for (f, colours) in &by_face {
        assert!(colours.len() > 500);
        assert!(
            channel_range(colours) > 40,
            "face {f} is shaded as if curved"
        );
    }
    let by_face = check_polygons(&face_scene, &face_img, &faces, &objects, Normals::Face);
    assert_eq!(by_face.len(), 3);
    for (f, colours) in &by_face {
        assert!(channel_range(colours) <= 1, "face {f} is uniform");
    }
    // By hand, the +x face: L ~ (1, 2, 3)/sqrt(14), N·L = 0.267:
    // 0.2·(0.9, 0.6, 0.2) + 0.267·(0.9, 0.6, 0.2) = (0.420, 0.280, 0.093) -> (107, 71, 24).
    let plus_x = faces.iter().position(|f| f.normal == DVec3::X).unwrap();
    assert_close(by_face[&plus_x][0], [107, 71, 24], 1, "+x face");
}

#[test]
fn sphere_edges_show_with_face_normals_vanish_with_vertex_normals_but_not_the_outline() {
    let (face_scene, face_img) = render_example("sphere-face-normals.toml", 128, 128);
    let (vertex_scene, vertex_img) = render_example("sphere-vertex-normals.toml", 128, 128);
    assert_eq!(face_scene.objects, vertex_scene.objects);
    let view = View::of(&face_scene);
    let lighting = Lighting::of(&face_scene);
    let m = material(&face_scene, 0);
    let sphere = UvSphere::of(&face_scene, 0);
    let shared = vertex_normals(&sphere.cells, 180.0);
    for y in 0..128 {
        for x in 0..128 {
            if let Some(hit) = sphere.cast(&view, x, y, WELL_INSIDE) {
                let cell = &sphere.cells[hit.polygon];
                for (img, normals, what) in [
                    (&face_img, Normals::Face, "face"),
                    (&vertex_img, Normals::Vertex(&shared), "vertex"),
                ] {
                    let c = corner_colours(&lighting, m, &sphere.cells, normals, hit.polygon);
                    let e = smooth_candidates(cell, &c, hit.point);
                    assert_one_of(img.get_pixel(x, y).0, &e, 1, &format!("{what} ({x}, {y})"));
                }
            }
        }
    }
    // Edges: a step in a row of pixels, a difference between two neighbours well above the
    // differences on either side of it (a smooth ramp changes by about as much at each pixel).
    let face_steps = steps(&face_img, |x, y| face_img.get_pixel(x, y).0 != [0, 0, 0]);
    let vertex_steps = steps(&vertex_img, |x, y| {
        vertex_img.get_pixel(x, y).0 != [0, 0, 0]
    });
    assert!(face_steps > 100, "{face_steps} steps with face normals");
    assert_eq!(vertex_steps, 0, "no step with vertex normals");
    // The outline is the mesh's polygon, the same with either normals: some pixels inside
    // the true sphere's outline show the background.
    let covered = |img: &RgbImage| {
        object_pixels(img, [0, 0, 0])
            .iter()
            .map(|p| (p.0, p.1))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        covered(&face_img),
        covered(&vertex_img),
        "the same coverage"
    );
    let mut gaps = 0;
    for y in 0..128 {
        for x in 0..128 {
            let d = view.ray(x, y);
            let miss = (view.eye - d * view.eye.dot(d)).length();
            if miss < 0.98 && vertex_img.get_pixel(x, y).0 == [0, 0, 0] {
                gaps += 1;
            }
        }
    }
    assert!(
        gaps > 20,
        "{gaps} pixels between the polygon and the circle"
    );
}

/// The side of the cylinder OBJ (x² + z² = 1 at its corners), for the checks along it.
fn is_side(poly: &Polygon) -> bool {
    poly.normal.y.abs() < 1e-9
}

/// The colours of the pixels showing the side of object `object`'s cylinder (centred on its
/// translation, axis y), binned by azimuth, degree by degree.
fn side_colours_by_azimuth(
    scene: &Scene,
    img: &RgbImage,
    polys: &[Polygon],
    objects: &[usize],
    object: usize,
) -> HashMap<i64, Vec<(f64, [u8; 3])>> {
    let view = View::of(scene);
    let meshes = Objects::new(polys, objects);
    let centre = scene.objects[object].translate;
    let mut bins: HashMap<i64, Vec<(f64, [u8; 3])>> = HashMap::new();
    for y in 0..img.height() {
        for x in 0..img.width() {
            if let Some(hit) = meshes.cast(&view, x, y, WELL_INSIDE) {
                let on_side = objects[hit.polygon] == object && is_side(&polys[hit.polygon]);
                if on_side && (hit.point - centre).y.abs() < 0.9 {
                    let d = hit.point - centre;
                    let azimuth = (-d.z).atan2(d.x).to_degrees();
                    bins.entry(azimuth.round() as i64)
                        .or_default()
                        .push((azimuth.to_radians(), img.get_pixel(x, y).0));
                }
            }
        }
    }
    bins.retain(|_, c| c.len() >= 4);
    bins
}

#[test]
fn cylinder_face_normals_show_facets_and_shared_vertex_normals_blur_the_rims() {
    let (face_scene, face_img) = render_example("cylinder-face-normals.toml", 128, 128);
    let (vertex_scene, vertex_img) = render_example("cylinder-vertex-normals.toml", 128, 128);
    let tris = obj_triangles(&face_scene, 0);
    assert_eq!(tris.len(), 96);
    let objects = vec![0; tris.len()];
    // Face normals: each triangle uniform (the light is far away, no specular).
    let by_tri = check_polygons(&face_scene, &face_img, &tris, &objects, Normals::Face);
    for (t, colours) in &by_tri {
        assert!(channel_range(colours) <= 1, "triangle {t}");
    }
    // Two triangles of neighbouring side quads differ: the facets show.
    let side: Vec<_> = by_tri.iter().filter(|(t, _)| is_side(&tris[**t])).collect();
    let mut side_colours: Vec<_> = side.iter().map(|(_, c)| c[0]).collect();
    side_colours.sort();
    side_colours.dedup();
    assert!(side_colours.len() >= 6, "{side_colours:?}");
    let side = side_pixels(&face_scene, &tris, &objects, 0);
    let facet_steps = steps(&face_img, |x, y| side.contains(&(x, y)));
    assert!(facet_steps > 100, "{facet_steps} steps between facets");

    // Shared vertex normals (crease 180): a rim vertex averages the side and the cap.
    let shared = vertex_normals(&tris, vertex_scene.shading.crease_angle_deg);
    let rim_normal = shared[0][0];
    assert!(
        rim_normal.y.abs() > 0.6,
        "the rim normal leans: {rim_normal}"
    );
    let by_tri = check_polygons(
        &vertex_scene,
        &vertex_img,
        &tris,
        &objects,
        Normals::Vertex(&shared),
    );
    // The side varies from top to bottom although its true normal does not: on every side
    // triangle in view, the colour changes by more than the facets' step.
    let varied = by_tri
        .iter()
        .filter(|(t, c)| is_side(&tris[**t]) && c.len() > 30 && channel_range(c) > 20)
        .count();
    assert!(varied >= 6, "{varied} side triangles shaded top to bottom");
    let by_azimuth = side_colours_by_azimuth(&vertex_scene, &vertex_img, &tris, &objects, 0);
    let tall = by_azimuth
        .values()
        .filter(|c| channel_range(&c.iter().map(|p| p.1).collect::<Vec<_>>()) > 10)
        .count();
    assert!(
        tall * 2 > by_azimuth.len(),
        "{tall} of {} azimuths vary with height",
        by_azimuth.len()
    );
    // The top cap is a dome, not flat.
    let cap: Vec<[u8; 3]> = by_tri
        .iter()
        .filter(|(t, _)| tris[**t].normal.y > 0.5)
        .flat_map(|(_, c)| c.clone())
        .collect();
    assert!(channel_range(&cap) > 20, "the cap varies");
}

#[test]
fn a_crease_angle_keeps_the_cube_sharp_and_the_cylinder_side_smooth() {
    let (scene, img) = render_example("crease-angle.toml", 192, 128);
    assert!(scene.shading.crease_angle_deg < 90.0 && scene.shading.crease_angle_deg > 15.0);
    let mut polys = cube_faces(&scene, 0);
    let mut objects = vec![0; polys.len()];
    let cylinder = obj_triangles(&scene, 1);
    objects.extend(vec![1; cylinder.len()]);
    polys.extend(cylinder);
    let shared = vertex_normals(&polys, scene.shading.crease_angle_deg);
    // The cube's corners keep their faces' normals (faces meet at 90 degrees); the cylinder's
    // side corners are horizontal (side faces meet at 15 degrees, the caps at 90) and its cap
    // corners vertical.
    for (i, (p, normals)) in polys.iter().zip(&shared).enumerate() {
        for n in normals {
            if i < 6 || !is_side(p) {
                assert!((*n - p.normal).length() < 1e-9, "polygon {i}: {n}");
            } else {
                assert!(n.y.abs() < 1e-9, "side normal {n}");
            }
        }
    }
    let by_polygon = check_polygons(&scene, &img, &polys, &objects, Normals::Vertex(&shared));
    for (i, colours) in &by_polygon {
        if *i < 6 {
            assert!(channel_range(colours) <= 1, "cube face {i} is uniform");
        } else if polys[*i].normal.y > 0.5 {
            assert!(channel_range(colours) <= 1, "the top cap is uniform");
        }
    }
    assert!(by_polygon.keys().filter(|&&i| i < 6).count() >= 2);
    // Around the side, no step from one facet to the next (cylinder-face-normals has them).
    let side = side_pixels(&scene, &polys, &objects, 1);
    assert!(side.len() > 1000);
    assert_eq!(
        steps(&img, |x, y| side.contains(&(x, y))),
        0,
        "a smooth side"
    );
    // Up the side, at a given azimuth, the colour is the same from bottom to top.
    let by_azimuth = side_colours_by_azimuth(&scene, &img, &polys, &objects, 1);
    assert!(by_azimuth.len() > 30, "{} azimuths", by_azimuth.len());
    let kd = material(&scene, 1).kd.max_element();
    for (deg, pixels) in &by_azimuth {
        // Around the side the colour changes with the normal, by at most 255·kd·|dθ| since
        // |d(N·L)/dθ| <= 1; up the side, not at all.
        let colours: Vec<[u8; 3]> = pixels.iter().map(|p| p.1).collect();
        let (lo, hi) = pixels.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
        let allowed = 1.0 + (255.0 * kd * (hi - lo)).ceil();
        assert!(
            f64::from(channel_range(&colours)) <= allowed,
            "azimuth {deg}: {colours:?}, allowed {allowed}"
        );
    }
}
