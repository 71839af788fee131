//! Overlays in PNGs, on lavapipe with the validation layer on: where an overlay draws, its
//! pixels have its colour (or, for a dot, the vertex's lit colour from the f64 formula of
//! tests/common); everywhere else the picture is the one without overlays, byte for byte;
//! and what is drawn lies where the scene's geometry projects, worked out here in f64
//! (gluLookAt, gluPerspective or glOrtho, the pixel grid) from the scene's definition.

mod common;

use std::sync::Arc;

use common::*;
use glam::{DVec2, DVec3, DVec4};
use gouraud::render::overlay::style;
use gouraud::render::{
    self, FrameJob, FramePasses, FrameRing, FrameSink as _, OffscreenSink, OverlayGpu, OverlaySet,
    PaneJob, PassSplit, Renderer, RgbImage, SceneGpu,
};
use gouraud::scene::Scene;
use gouraud::vk::types::{Extent2D, Offset2D, Rect2D};
use gouraud::vk::{ColorFormat, Gpu};

fn load(toml: &str, files: &[(&str, &str)]) -> (Scene, SceneDir) {
    let dir = write_scene(toml, files);
    let scene = Scene::from_file(&dir.scene).unwrap_or_else(|e| panic!("{e}"));
    (scene, dir)
}

/// The scene without and with `overlays`, on one validating device, and the overlays' notes.
fn renders(scene: &Scene, overlays: &str) -> (RgbImage, RgbImage, Vec<String>) {
    let prepared = render::prepare(scene).unwrap();
    let gpu = Gpu::new(&validating()).unwrap();
    let base = render::render_prepared(&gpu, &prepared).unwrap();
    let set = OverlaySet::parse(overlays).unwrap();
    let mut renderer = Renderer::with_overlays(&gpu, &prepared, ColorFormat::Unorm8, set).unwrap();
    renderer.render_frame(&prepared).unwrap();
    let over = renderer.read_rgb8().unwrap();
    let notes = renderer.overlays().unwrap().notes().to_vec();
    drop(renderer);
    let log = gpu.validation_log().clone();
    drop(gpu);
    render::check_log(&log).unwrap();
    (base, over, notes)
}

/// The pixels where `over` differs from `base`, with their colour.
fn changed(base: &RgbImage, over: &RgbImage) -> Vec<(u32, u32, [u8; 3])> {
    assert_eq!(base.dimensions(), over.dimensions());
    let mut out = Vec::new();
    for (x, y, p) in over.enumerate_pixels() {
        if base.get_pixel(x, y) != p {
            out.push((x, y, p.0));
        }
    }
    out
}

fn rgb(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// gluLookAt, from its definition.
fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> glam::DMat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    glam::DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// A camera as the test sees it: world point to image point (pixel units, y down; the
/// centre of pixel (x, y) is (x + 0.5, y + 0.5)).
struct View {
    view: glam::DMat4,
    /// Perspective: tan(fovy / 2); orthographic: None.
    tan_half: Option<f64>,
    ortho_half_height: f64,
    width: f64,
    height: f64,
}

impl View {
    fn to_pixel(&self, world: DVec3) -> DVec2 {
        let e = (self.view * DVec4::from((world, 1.0))).truncate();
        let aspect = self.width / self.height;
        let (nx, ny) = match self.tan_half {
            Some(t) => (e.x / (-e.z * t * aspect), -e.y / (-e.z * t)),
            None => (
                e.x / (self.ortho_half_height * aspect),
                -e.y / self.ortho_half_height,
            ),
        };
        DVec2::new(
            (nx + 1.0) / 2.0 * self.width,
            (ny + 1.0) / 2.0 * self.height,
        )
    }
}

fn centre(x: u32, y: u32) -> DVec2 {
    DVec2::new(x as f64 + 0.5, y as f64 + 0.5)
}

fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    (a + ab * t).distance(p)
}

/// Every changed pixel has `colour` and lies within `reach` pixels of one of `segments`;
/// along every segment, no sample point is further than `reach` from a pixel of `colour`.
#[track_caller]
fn assert_lines(
    base: &RgbImage,
    over: &RgbImage,
    segments: &[(DVec2, DVec2)],
    colour: [u8; 3],
    reach: f64,
) {
    let drawn = changed(base, over);
    assert!(!drawn.is_empty(), "the overlay draws something");
    for &(x, y, c) in &drawn {
        assert_eq!(c, colour, "pixel {x},{y} has the overlay's colour");
        let d = segments
            .iter()
            .map(|&(a, b)| distance_to_segment(centre(x, y), a, b))
            .fold(f64::INFINITY, f64::min);
        assert!(d <= reach, "pixel {x},{y} is {d:.2} px from every segment");
    }
    for &(a, b) in segments {
        for i in 1..20 {
            let p = a.lerp(b, i as f64 / 20.0);
            let near = drawn
                .iter()
                .any(|&(x, y, _)| centre(x, y).distance(p) <= reach);
            assert!(near, "the segment {a:?}-{b:?} is drawn at {p:?}");
        }
    }
}

const PLANE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 96
height = 80
background = [0.1, 0.1, 0.1]
[camera]
eye = [0.6, 2.5, 2.2]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 50.0
[shading]
mode = "smooth"
normals = "NORMALS"
[[light]]
position = [0.3, 0.8, 0.2]
color = [1.0, 0.4, 0.0]
[[object]]
shape = "plane"
material = { ka = [0.3, 0.3, 0.6], kd = [0.2, 0.3, 0.5], ks = [0.0, 0.0, 0.0], shininess = 1.0 }
"#;

fn plane_view() -> View {
    View {
        view: look_at(DVec3::new(0.6, 2.5, 2.2), DVec3::ZERO, DVec3::Y),
        tan_half: Some(25f64.to_radians().tan()),
        ortho_half_height: 0.0,
        width: 96.0,
        height: 80.0,
    }
}

/// The built-in plane's corners in its vertex order, (x, z) = (-1,-1), (-1,1), (1,1), (1,-1),
/// its triangles [0, 1, 2] and [0, 2, 3].
fn plane_corners() -> [DVec3; 4] {
    [(-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0), (1.0, -1.0)].map(|(x, z)| DVec3::new(x, 0.0, z))
}

#[test]
fn wireframe_lines_lie_on_the_projected_edges_and_change_nothing_else() {
    let (scene, _dir) = load(&PLANE.replace("NORMALS", "vertex"), &[]);
    let (base, over, notes) = renders(&scene, "wireframe");
    assert_eq!(notes.len(), 1);
    assert!(notes[0].starts_with("wireframe: 5 edges"), "{notes:?}");
    let v = plane_view();
    let c = plane_corners().map(|p| v.to_pixel(p));
    // Four sides and the diagonal between corners 0 and 2 (the triangles' shared edge).
    let edges = [
        (c[0], c[1]),
        (c[1], c[2]),
        (c[2], c[3]),
        (c[3], c[0]),
        (c[0], c[2]),
    ];
    assert_lines(&base, &over, &edges, rgb(style::WIREFRAME), 1.0);
}

#[test]
fn the_wireframe_and_marks_are_those_of_the_triangles_drawn() {
    let plane = PLANE.replace("NORMALS", "vertex");
    let v = plane_view();
    // A mirrored plane (scale x by -1) is the same square, still facing up: its winding is
    // kept outside-front by the renderer, and the overlays follow it.
    let mirrored = plane.replace(
        "shape = \"plane\"",
        "shape = \"plane\"\nscale = [-1.0, 1.0, 1.0]",
    );
    let (scene, _dir) = load(&mirrored, &[]);
    let (base, over, _) = renders(&scene, "wireframe");
    let m = plane_corners().map(|p| v.to_pixel(p * DVec3::new(-1.0, 1.0, 1.0)));
    let mirrored_edges = [
        (m[0], m[1]),
        (m[1], m[2]),
        (m[2], m[3]),
        (m[3], m[0]),
        (m[0], m[2]),
    ];
    assert_lines(&base, &over, &mirrored_edges, rgb(style::WIREFRAME), 1.0);
    // From below, with back faces culled, no triangle is drawn, and neither are its edges
    // or its marks.
    let below = plane.replace("eye = [0.6, 2.5, 2.2]", "eye = [0.6, -2.5, 2.2]");
    let flat_below = below.replace("mode = \"smooth\"", "mode = \"flat\"");
    let (scene, _dir) = load(&flat_below, &[]);
    let (base, over, notes) = renders(&scene, "wireframe,provoking,vertices");
    assert_eq!(base, over, "{notes:?}");
    // With both sides drawn, they are.
    let both = flat_below.replace("[shading]", "[shading]\ncull = \"none\"");
    let (scene, _dir) = load(&both, &[]);
    let (base, over, _) = renders(&scene, "wireframe");
    let v = View {
        view: look_at(DVec3::new(0.6, -2.5, 2.2), DVec3::ZERO, DVec3::Y),
        ..plane_view()
    };
    let c = plane_corners().map(|p| v.to_pixel(p));
    let edges = [
        (c[0], c[1]),
        (c[1], c[2]),
        (c[2], c[3]),
        (c[3], c[0]),
        (c[0], c[2]),
    ];
    assert_lines(&base, &over, &edges, rgb(style::WIREFRAME), 1.0);
    for overlay in ["provoking", "vertices"] {
        let (base, over, _) = renders(&scene, overlay);
        assert!(changed(&base, &over).len() > 10, "{overlay}");
    }
    // The mirrored plane from above keeps its dots (its normals turn with it).
    let (scene, _dir) = load(&mirrored, &[]);
    let (base, over, _) = renders(&scene, "vertices");
    assert!(changed(&base, &over).len() > 10);
}

#[test]
fn vertex_normals_start_at_the_vertices_and_face_normals_at_the_faces_centres() {
    // The plane: size |(1, 0, 1)| = 1.414, edges 2 (four) and 2.83: the segment is the
    // smaller of 0.15 * 1.414 and the median edge, 2: 0.212 long, straight up.
    let length = 0.15 * 2f64.sqrt();
    let v = plane_view();
    let up = |p: DVec3| (v.to_pixel(p), v.to_pixel(p + DVec3::Y * length));
    let (scene, _dir) = load(&PLANE.replace("NORMALS", "vertex"), &[]);
    let (base, over, notes) = renders(&scene, "normals");
    assert!(
        notes[0].starts_with("normals: 4 vertex normals"),
        "{notes:?}"
    );
    let segments = plane_corners().map(up);
    assert_lines(&base, &over, &segments, rgb(style::NORMALS), 1.0);

    let (scene, _dir) = load(&PLANE.replace("NORMALS", "face"), &[]);
    let (base, over, notes) = renders(&scene, "normals");
    assert!(notes[0].starts_with("normals: 2 face normals"), "{notes:?}");
    let c = plane_corners();
    let centres = [(c[0] + c[1] + c[2]) / 3.0, (c[0] + c[2] + c[3]) / 3.0];
    assert_lines(&base, &over, &centres.map(up), rgb(style::NORMALS), 1.0);
}

#[test]
fn a_light_marker_has_the_lights_colour_where_the_light_projects() {
    let (scene, _dir) = load(&PLANE.replace("NORMALS", "vertex"), &[]);
    let (base, over, notes) = renders(&scene, "lights");
    assert!(
        notes[0].starts_with("lights: 1 as 13-pixel markers"),
        "{notes:?}"
    );
    let at = plane_view().to_pixel(DVec3::new(0.3, 0.8, 0.2));
    let fill = [255, 102, 0];
    let ring = rgb(style::LIGHT_OUTLINE);
    let drawn = changed(&base, &over);
    assert!(drawn.len() > 50, "{} pixels", drawn.len());
    for &(x, y, c) in &drawn {
        let d = centre(x, y).distance(at);
        assert!(
            d <= style::LIGHT_DOT as f64 / 2.0 + 0.75,
            "pixel {x},{y}: {d} px away"
        );
        assert!(c == fill || c == ring, "pixel {x},{y}: {c:?}");
        if d <= style::LIGHT_FILL as f64 / 2.0 - 0.75 {
            assert_eq!(c, fill, "inside the ring at {x},{y}");
        }
    }
    let (x, y) = (at.x as u32, at.y as u32);
    assert_eq!(over.get_pixel(x, y).0, fill);
}

#[test]
fn light_markers_read_every_frame_block_layout() {
    // Ten lights (the light count read from the frame block), then a spot and a directional
    // light (the extended layout): each point light's marker at its projection, in its
    // colour; the directional one has no position and no marker.
    let v = plane_view();
    let mut lights = String::new();
    let mut at = Vec::new();
    for i in 0..10 {
        let p = DVec3::new(-0.9 + 0.2 * i as f64, 0.3, 0.4 * (i % 3) as f64 - 0.4);
        let c = [0.1 * (i + 1) as f64, 1.0 - 0.1 * i as f64, 0.5];
        lights += &format!(
            "[[light]]\nposition = [{}, {}, {}]\ncolor = [{}, {}, {}]\n",
            p.x, p.y, p.z, c[0], c[1], c[2]
        );
        at.push((v.to_pixel(p), unorm8(DVec3::from(c))));
    }
    let many = PLANE.replace("NORMALS", "vertex").replace(
        "[[light]]\nposition = [0.3, 0.8, 0.2]\ncolor = [1.0, 0.4, 0.0]\n",
        &lights,
    );
    let (scene, _dir) = load(&many, &[]);
    let (_, over, notes) = renders(&scene, "lights");
    assert!(notes[0].starts_with("lights: 10 as"), "{notes:?}");
    for (p, colour) in &at {
        let got = over.get_pixel(p.x as u32, p.y as u32).0;
        assert_close(got, *colour, 1, &format!("light at {p:?}"));
    }
    let extended = PLANE.replace("NORMALS", "vertex").replace(
        "[[light]]\nposition = [0.3, 0.8, 0.2]",
        "[[light]]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\ncolor = [0.2, 0.2, 0.2]\n\
         [[light]]\ntype = \"spot\"\ndirection = [0.0, -1.0, 0.0]\ncutoff = 60.0\n\
         position = [0.3, 0.8, 0.2]",
    );
    let (scene, _dir) = load(&extended, &[]);
    let (base, over, notes) = renders(&scene, "lights");
    assert!(
        notes[0].starts_with("lights: 1 as") && notes[0].contains("1 directional"),
        "{notes:?}"
    );
    let p = v.to_pixel(DVec3::new(0.3, 0.8, 0.2));
    assert_eq!(over.get_pixel(p.x as u32, p.y as u32).0, [255, 102, 0]);
    let drawn = changed(&base, &over);
    assert!(
        drawn
            .iter()
            .all(|&(x, y, _)| centre(x, y).distance(p) <= 7.25)
    );
}

/// A 2 x 2 grid of cells on the square [-1, 1]^2 in xz, facing up: nine vertices, the
/// centre one shared by four cells, each cell split as the built-in plane is.
fn grid_obj() -> (String, Vec<DVec3>, Vec<[usize; 3]>) {
    let mut vertices = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            vertices.push(DVec3::new(i as f64 - 1.0, 0.0, j as f64 - 1.0));
        }
    }
    let at = |i: usize, j: usize| j * 3 + i;
    let mut faces = Vec::new();
    for j in 0..2 {
        for i in 0..2 {
            let q = [at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)];
            faces.push([q[0], q[1], q[2]]);
            faces.push([q[0], q[2], q[3]]);
        }
    }
    let mut obj = String::new();
    for v in &vertices {
        obj += &format!("v {} {} {}\n", v.x, v.y, v.z);
    }
    for f in &faces {
        obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    (obj, vertices, faces)
}

/// Straight down on the grid, orthographic, 3 units across 90 pixels: (x, z) maps to pixel
/// (15 + 30 (x + 1), 15 + 30 (z + 1)), every vertex on a pixel corner.
const GRID: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 90
height = 90
background = [0.05, 0.05, 0.05]
[camera]
eye = [0.0, 5.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
projection = "orthographic"
ortho_height = 3.0
[shading]
mode = "MODE"
normals = "vertex"
[[light]]
position = [0.7, 1.2, 0.4]
color = [1.0, 1.0, 1.0]
[[object]]
mesh = "grid.obj"
material = { ka = [0.2, 0.2, 0.2], kd = [0.5, 0.4, 0.3], ks = [0.3, 0.3, 0.3], shininess = 10.0 }
"#;

fn grid_pixel(p: DVec3) -> DVec2 {
    DVec2::new(15.0 + 30.0 * (p.x + 1.0), 15.0 + 30.0 * (p.z + 1.0))
}

#[test]
fn vertex_dots_have_each_vertexs_lit_colour_where_it_projects() {
    // In every mode the dots are the per-vertex model: what Gouraud interpolates, flat takes
    // at the last vertex, and per-fragment shading does not use.
    for mode in ["smooth", "flat", "fragment"] {
        vertex_dots_in(mode);
    }
}

#[test]
fn vertex_dots_take_the_vertex_colours_as_kd_and_ka() {
    for mode in ["smooth", "flat", "fragment"] {
        vertex_dots_with(mode, true);
    }
}

/// The grid vertex `i`'s colour in the coloured test.
fn grid_colour(i: usize) -> DVec3 {
    DVec3::new(i as f64 / 8.0, 1.0 - i as f64 / 8.0, 0.5)
}

fn vertex_dots_in(mode: &str) {
    vertex_dots_with(mode, false)
}

/// With `colored`, each vertex has a colour (`v x y z r g b`) and the scene's material gives
/// neither ka nor kd, so the colours stand for both.
fn vertex_dots_with(mode: &str, colored: bool) {
    let (mut obj, vertices, _) = grid_obj();
    let mut toml = GRID.replace("MODE", mode);
    if colored {
        let mut text = String::new();
        for (i, line) in obj.lines().enumerate() {
            if i < vertices.len() {
                let c = grid_colour(i);
                text += &format!("{line} {} {} {}\n", c.x, c.y, c.z);
            } else {
                text += &format!("{line}\n");
            }
        }
        obj = text;
        toml = toml.replace("ka = [0.2, 0.2, 0.2], kd = [0.5, 0.4, 0.3], ", "");
    }
    let (scene, _dir) = load(&toml, &[("grid.obj", &obj)]);
    let (base, over, notes) = renders(&scene, "vertices");
    assert!(
        notes[0].starts_with(&format!(
            "vertices: 9 vertices as {}-pixel dots",
            style::VERTEX_DOT
        )),
        "{notes:?}"
    );
    // The lecture's model at each vertex, in f64 (tests/common), relative to the eye (the
    // model's V is towards the eye point, whatever the projection).
    let eye = DVec3::new(0.0, 5.0, 0.0);
    let m = RefMaterial {
        ka: DVec3::splat(0.2),
        kd: DVec3::new(0.5, 0.4, 0.3),
        ks: DVec3::splat(0.3),
        n: 10.0,
    };
    let light = RefLight {
        position: DVec3::new(0.7, 1.2, 0.4) - eye,
        color: DVec3::ONE,
    };
    let colours: Vec<[u8; 3]> = vertices
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let m = if colored {
                RefMaterial {
                    ka: grid_colour(i),
                    kd: grid_colour(i),
                    ..m
                }
            } else {
                m
            };
            unorm8(phong(p - eye, DVec3::Y, DVec3::splat(0.2), m, &[light]))
        })
        .collect();
    assert!(colours.windows(2).any(|w| w[0] != w[1]), "{colours:?}");
    let outline = rgb(style::DOT_OUTLINE);
    let drawn = changed(&base, &over);
    for &(x, y, c) in &drawn {
        let (nearest, d) = vertices
            .iter()
            .enumerate()
            .map(|(i, &p)| (i, centre(x, y).distance(grid_pixel(p))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d <= style::VERTEX_DOT as f64 / 2.0 + 0.75,
            "pixel {x},{y}: {d} px away"
        );
        if c != outline {
            assert_close(c, colours[nearest], 1, &format!("dot of vertex {nearest}"));
        }
    }
    // The four pixels around each vertex (0.7 px from it) are its fill.
    for (i, &p) in vertices.iter().enumerate() {
        let at = grid_pixel(p);
        for (dx, dy) in [(-1, -1), (0, -1), (-1, 0), (0, 0)] {
            let (x, y) = ((at.x as i64 + dx) as u32, (at.y as i64 + dy) as u32);
            assert_close(
                over.get_pixel(x, y).0,
                colours[i],
                1,
                &format!("vertex {i}"),
            );
        }
    }
}

#[test]
fn provoking_marks_sit_inside_each_triangle_next_to_its_last_vertex() {
    let (obj, vertices, faces) = grid_obj();
    let (scene, _dir) = load(&GRID.replace("MODE", "flat"), &[("grid.obj", &obj)]);
    let (base, over, notes) = renders(&scene, "provoking");
    assert!(notes[0].starts_with("provoking: 8 marks"), "{notes:?}");
    let marks: Vec<DVec2> = faces
        .iter()
        .map(|f| {
            let last = vertices[f[2]];
            let centre = (vertices[f[0]] + vertices[f[1]] + last) / 3.0;
            grid_pixel(last.lerp(centre, 0.3))
        })
        .collect();
    let (fill, outline) = (rgb(style::PROVOKING), rgb(style::DOT_OUTLINE));
    for &(x, y, c) in &changed(&base, &over) {
        let d = marks
            .iter()
            .map(|&m| centre(x, y).distance(m))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d <= style::PROVOKING_DOT as f64 / 2.0 + 0.75,
            "pixel {x},{y}: {d} px away"
        );
        assert!(c == fill || c == outline, "pixel {x},{y}: {c:?}");
    }
    for m in &marks {
        assert_eq!(
            over.get_pixel(m.x as u32, m.y as u32).0,
            fill,
            "mark at {m:?}"
        );
    }

    // Without flat shading no vertex gives a triangle its colour: nothing is drawn or made.
    let (scene, _dir) = load(&GRID.replace("MODE", "smooth"), &[("grid.obj", &obj)]);
    let (base, over, notes) = renders(&scene, "provoking");
    assert_eq!(base, over);
    assert!(
        notes[0].contains("not drawn") && notes[0].contains("not flat"),
        "{notes:?}"
    );
}

#[test]
fn every_overlay_at_once_keeps_each_ones_pixels() {
    // Drawn together, later overlays cover earlier ones where they meet; every changed pixel
    // still has one of the overlays' colours or a vertex colour, and nothing else changes.
    let (obj, _, _) = grid_obj();
    let (scene, _dir) = load(&GRID.replace("MODE", "flat"), &[("grid.obj", &obj)]);
    let (base, over, notes) = renders(&scene, "wireframe,normals,vertices,provoking,lights");
    assert_eq!(notes.len(), 5, "{notes:?}");
    let (_, wire, _) = renders(&scene, "wireframe");
    // Where only the wireframe draws, the two pictures agree.
    let mut agree = 0;
    for (x, y, p) in wire.enumerate_pixels() {
        if p != base.get_pixel(x, y) && over.get_pixel(x, y) == p {
            agree += 1;
        }
    }
    assert!(agree > 100, "{agree}");
    assert!(changed(&base, &over).len() > changed(&base, &wire).len());
}

#[test]
fn unlit_scenes_draw_no_normals_and_no_lights() {
    let (scene, _dir) = load(
        &PLANE
            .replace("NORMALS", "vertex")
            .replace("[shading]", "[shading]\nterms = [\"ambient\"]"),
        &[],
    );
    let (base, over, notes) = renders(&scene, "normals,lights,vertices");
    assert!(
        notes[0].starts_with("normals: not drawn: no lit term"),
        "{notes:?}"
    );
    assert!(notes[2].starts_with("lights: not drawn"), "{notes:?}");
    // The dots of an unlit scene: Ia*ka = 0.2 * (0.3, 0.3, 0.6), in a black ring.
    let fill = unorm8(DVec3::new(0.06, 0.06, 0.12));
    let drawn = changed(&base, &over);
    assert!(drawn.iter().any(|p| p.2 == fill), "some dot pixel is Ia*ka");
    for &(x, y, c) in &drawn {
        assert!(c == fill || c == [0, 0, 0], "pixel {x},{y}: {c:?}");
    }
    // The wireframe of an unlit scene (no normal matrix: every edge drawn, depth-tested).
    let v = plane_view();
    let c = plane_corners().map(|p| v.to_pixel(p));
    let edges = [
        (c[0], c[1]),
        (c[1], c[2]),
        (c[2], c[3]),
        (c[3], c[0]),
        (c[0], c[2]),
    ];
    let (base, over, _) = renders(&scene, "wireframe");
    assert_lines(&base, &over, &edges, rgb(style::WIREFRAME), 1.0);
    // And its provoking marks, in flat mode.
    let text = PLANE
        .replace("NORMALS", "vertex")
        .replace("[shading]", "[shading]\nterms = [\"ambient\"]")
        .replace("mode = \"smooth\"", "mode = \"flat\"");
    let (scene, _dir) = load(&text, &[]);
    let (base, over, _) = renders(&scene, "provoking");
    let drawn = changed(&base, &over);
    assert!(drawn.len() > 10);
    let (fill, ring) = (rgb(style::PROVOKING), rgb(style::DOT_OUTLINE));
    assert!(drawn.iter().all(|p| p.2 == fill || p.2 == ring));
}

/// Reads an 8-bit offscreen target as RGB.
fn read(target: &gouraud::vk::OffscreenTarget) -> RgbImage {
    let texels = target.texels().unwrap();
    let e = target.extent();
    let mut out = RgbImage::new(e.width, e.height);
    for y in 0..e.height {
        let row = texels.row(y as usize);
        for x in 0..e.width {
            let t = &row[4 * x as usize..4 * x as usize + 3];
            out.put_pixel(x, y, image::Rgb([t[0], t[1], t[2]]));
        }
    }
    out
}

#[test]
fn overlays_on_one_pane_of_a_split_frame_leave_the_other_pane_alone() {
    // The viewer's path: one frame of two panes side by side, the right one with overlays.
    // Each half equals the headless render of its pane at the pane's size.
    let (obj, _, _) = grid_obj();
    let (scene, _dir) = load(&GRID.replace("MODE", "flat"), &[("grid.obj", &obj)]);
    let all = "wireframe,normals,vertices,provoking,lights";
    let (base, over, _) = renders(&scene, all);
    let prepared = render::prepare(&scene).unwrap();
    let (w, h) = (prepared.width, prepared.height);
    let gpu: Arc<Gpu> = Gpu::new(&validating()).unwrap();
    let sink = OffscreenSink::new(&gpu, 2 * w, h, ColorFormat::Unorm8, false).unwrap();
    let mut ring = FrameRing::new(&gpu, sink, 1, false).unwrap();
    let pass = ring.sink().render_pass();
    let left = SceneGpu::new(&gpu, &prepared, pass).unwrap();
    let right = SceneGpu::new(&gpu, &prepared, pass).unwrap();
    let set = OverlaySet::parse(all).unwrap();
    let overlays = OverlayGpu::new(&gpu, &prepared, &right, pass, set).unwrap();
    let passes = FramePasses::new(
        &gpu,
        PassSplit::Auto,
        2 * prepared.triangle_count(),
        ColorFormat::Unorm8.vk(),
        ring.sink().color_use(),
    )
    .unwrap();
    let pane = |x: u32| Rect2D {
        offset: Offset2D { x: x as i32, y: 0 },
        extent: Extent2D {
            width: w,
            height: h,
        },
    };
    // Overlays made for another scene are refused.
    let wrong = FrameJob {
        panes: vec![PaneJob {
            scene: &left,
            prepared: &prepared,
            runs: left.whole_draws(),
            viewport: Some(pane(0)),
            overlays: Some(&overlays),
            scissor: None,
        }],
        passes: &passes,
        last_pass: None,
        composite: None,
        layer: None,
    };
    assert!(ring.submit(wrong).is_err());
    let job = FrameJob {
        panes: vec![
            PaneJob {
                scene: &left,
                prepared: &prepared,
                runs: left.whole_draws(),
                viewport: Some(pane(0)),
                overlays: None,
                scissor: None,
            },
            PaneJob {
                scene: &right,
                prepared: &prepared,
                runs: right.whole_draws(),
                viewport: Some(pane(w)),
                overlays: Some(&overlays),
                scissor: None,
            },
        ],
        passes: &passes,
        last_pass: None,
        composite: None,
        layer: None,
    };
    let slot = ring.submit(job).unwrap().unwrap();
    let frame = read(ring.finish(slot).unwrap());
    let half = |x0: u32| image::imageops::crop_imm(&frame, x0, 0, w, h).to_image();
    assert_eq!(half(0), base, "the left pane: no overlays");
    assert_eq!(
        half(w),
        over,
        "the right pane: as the headless render with overlays"
    );
    drop(ring);
    drop((overlays, left, right, passes));
    gouraud::render::check_validation(&gpu).unwrap();
}

#[test]
fn render_overlay_writes_the_same_png_on_every_path_and_refuses_unknown_names() {
    let (obj, _, _) = grid_obj();
    let dir = write_scene(&GRID.replace("MODE", "flat"), &[("grid.obj", &obj)]);
    let root = dir.dir.path();
    let all = "wireframe,normals,vertices,provoking,lights";
    let run = |env: &[(&str, &str)], out: &str, extra: &[&str]| {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"));
        command
            .args(["render", "scene.toml", "-o", out])
            .args(extra)
            .current_dir(root)
            .env("GOURAUD_VALIDATION", "1");
        for (k, v) in env {
            command.env(k, v);
        }
        let o = command.output().unwrap();
        assert!(o.status.success(), "{env:?}: {}", stderr(&o));
        o
    };
    let explain = run(&[], "plain.png", &["--explain"]);
    let text = String::from_utf8_lossy(&explain.stdout);
    assert!(
        text.contains("overlays: none (no overlay pipeline or buffer made)"),
        "{text}"
    );
    let explain = run(&[], "all.png", &["--overlay", all, "--explain"]);
    let text = String::from_utf8_lossy(&explain.stdout);
    assert!(
        text.contains("overlays: wireframe,normals,vertices,provoking,lights (5 pipelines"),
        "{text}"
    );
    let png = |name: &str| image::open(root.join(name)).unwrap().to_rgb8();
    let (scene, _d) = load(&GRID.replace("MODE", "flat"), &[("grid.obj", &obj)]);
    let (base, over, _) = renders(&scene, all);
    assert_eq!(png("plain.png"), base);
    assert_eq!(png("all.png"), over, "the CLI draws what the library draws");
    // The device paths a GPU takes, and a frame cut into render passes: the same bytes.
    for env in [
        ("GOURAUD_NO_PROVOKING_VERTEX", "1"),
        ("GOURAUD_FORCE_STAGING", "1"),
    ] {
        run(&[env], "path.png", &["--overlay", all]);
        assert_eq!(png("path.png"), over, "{env:?}");
    }
    std::fs::write(root.join("keep.png"), b"previous").unwrap();
    for (list, needle) in [
        ("wireframe,edges", "unknown overlay 'edges'"),
        ("", "no overlay named"),
        ("Wireframe", "unknown overlay 'Wireframe'"),
    ] {
        let o = gouraud(
            &["render", "scene.toml", "-o", "keep.png", "--overlay", list],
            root,
        );
        assert_eq!(o.status.code(), Some(2), "{list:?}: {}", stderr(&o));
        let message = stderr(&o);
        assert!(
            message.contains("--overlay") && message.contains(needle),
            "{message}"
        );
        assert!(
            message.contains("wireframe, normals, vertices, provoking, lights"),
            "names the allowed ones: {message}"
        );
        assert_eq!(std::fs::read(root.join("keep.png")).unwrap(), b"previous");
    }
    let o = gouraud(
        &[
            "render",
            "scene.toml",
            "--overlay",
            "lights",
            "--turntable",
            "4",
            "-o",
            "f%d.png",
        ],
        root,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn overlays_are_drawn_once_over_a_frame_cut_into_render_passes() {
    // 2208 triangles in passes of one 341-triangle cluster: the overlays go in the last
    // pass, over the finished depth, and the PNG is the one-pass frame's.
    let dir = write_scene(
        r#"
[output]
width = 64
height = 48
[camera]
eye = [0.5, 0.6, 3.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
[shading]
mode = "flat"
[[light]]
position = [1.0, 2.0, 3.0]
[[object]]
shape = "sphere"
stacks = 24
slices = 48
material = { kd = [0.6, 0.5, 0.4], ks = [0.3, 0.3, 0.3], shininess = 10.0 }
"#,
        &[],
    );
    let root = dir.dir.path();
    let mut pictures = Vec::new();
    for per_pass in ["0", "400"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
            .args(["render", "scene.toml", "-o", "out.png", "--overlay"])
            .arg("wireframe,vertices,provoking,normals")
            .current_dir(root)
            .env("GOURAUD_VALIDATION", "1")
            .env("GOURAUD_PASS_TRIANGLES", per_pass)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        pictures.push(image::open(root.join("out.png")).unwrap().to_rgb8());
    }
    assert_eq!(pictures[0], pictures[1]);
}

/// The overlays' cost (a benchmark, not a timed test): frames of the plain renderer and of
/// one with overlays interleaved on one device, medians of the wall time of a frame (record,
/// draw, read back): a 69,732-triangle sphere at 1280x720, and the lecture's 48x96 sphere
/// (9,024 triangles) at 320x320. Run with
/// `cargo test --release --test overlay -- --ignored --nocapture overlay_frame_times`.
#[test]
#[ignore]
fn overlay_frame_times() {
    let frames: usize = std::env::var("OVERLAY_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    let options = gouraud::vk::GpuOptions::default();
    let gpu = Gpu::new(&options).unwrap();
    let cases = [(1280, 720, 150, 234), (320, 320, 48, 96)];
    for (width, height, stacks, slices) in cases {
        for mode in ["smooth", "flat"] {
            let (scene, _dir) = load(
                &format!(
                    r#"
[output]
width = {width}
height = {height}
[camera]
eye = [0.0, 0.3, 2.6]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
[shading]
mode = "{mode}"
[[light]]
position = [1.0, 2.0, 3.0]
[[object]]
shape = "sphere"
stacks = {stacks}
slices = {slices}
material = {{ kd = [0.6, 0.5, 0.4], ks = [0.3, 0.3, 0.3], shininess = 10.0 }}
"#
                ),
                &[],
            );
            let prepared = render::prepare(&scene).unwrap();
            let lists: &[&str] = if mode == "flat" {
                &["provoking", "wireframe,normals,vertices,provoking,lights"]
            } else {
                &[
                    "wireframe",
                    "normals",
                    "vertices",
                    "lights",
                    "wireframe,normals,vertices,lights",
                ]
            };
            for list in lists {
                let set = OverlaySet::parse(list).unwrap();
                let mut plain = Renderer::new(&gpu, &prepared, ColorFormat::Unorm8).unwrap();
                let mut with =
                    Renderer::with_overlays(&gpu, &prepared, ColorFormat::Unorm8, set).unwrap();
                // The first frames compile the shaders (lavapipe JIT at the first draw).
                for _ in 0..2 {
                    plain.render_frame(&prepared).unwrap();
                    with.render_frame(&prepared).unwrap();
                }
                let (mut a, mut b) = (Vec::new(), Vec::new());
                for _ in 0..frames {
                    let t = std::time::Instant::now();
                    plain.render_frame(&prepared).unwrap();
                    a.push(t.elapsed().as_secs_f64());
                    let t = std::time::Instant::now();
                    with.render_frame(&prepared).unwrap();
                    b.push(t.elapsed().as_secs_f64());
                }
                let median = |v: &mut Vec<f64>| {
                    v.sort_by(f64::total_cmp);
                    v[v.len() / 2]
                };
                let (a, b) = (median(&mut a), median(&mut b));
                println!(
                    "{} triangles, {width}x{height}, {mode}, --overlay {list}: without {:.2} ms, \
                     with {:.2} ms, ratio {:.2}",
                    prepared.triangle_count(),
                    a * 1e3,
                    b * 1e3,
                    b / a
                );
            }
        }
    }
}
