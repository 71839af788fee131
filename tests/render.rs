//! The headless renderer on lavapipe, validation on: pixels against values worked out by hand
//! or by the f64 formula in tests/common (never by the renderer's own code).

mod common;

use common::*;
use glam::DVec3;
use gouraud::scene::Scene;
use gouraud::vk::GpuOptions;

fn count_non_background(img: &gouraud::render::RgbImage, bg: [u8; 3]) -> usize {
    img.as_raw().chunks_exact(3).filter(|p| *p != bg).count()
}

#[test]
fn ambient_only_is_ia_times_ka_everywhere_on_the_object() {
    let img = render_toml(
        r#"
ambient = [0.3, 0.5, 0.7]
[output]
width = 64
height = 64
[shading]
terms = ["ambient"]
[[light]]
position = [0.0, 3.0, 3.0]
[[object]]
shape = "cube"
rotate = [20.0, 30.0, 0.0]
material = { ka = [0.5, 0.8, 0.2], kd = [0.9, 0.9, 0.9], ks = [1.0, 1.0, 1.0], shininess = 10.0 }
"#,
        &[],
    );
    // Ia*ka = (0.15, 0.40, 0.14) -> (38.25, 102, 35.7) -> (38, 102, 36).
    let expected = [38, 102, 36];
    assert_close(img.get_pixel(32, 32).0, expected, 1, "centre");
    let mut object = 0;
    for p in img.as_raw().chunks_exact(3) {
        if p != [0, 0, 0] {
            object += 1;
            assert_close([p[0], p[1], p[2]], expected, 1, "every object pixel");
        }
    }
    assert!(
        object > 500,
        "the cube covers the centre of the view ({object} pixels)"
    );
}

#[test]
fn lambert_at_sixty_degrees_is_half_of_kd() {
    // A plane under an orthographic camera looking straight down; a light 1e6 away at 60
    // degrees from the normal, so cos(phi) = 0.5 at every vertex to ~1e-6.
    let img = render_toml(
        r#"
[output]
width = 32
height = 32
[camera]
eye = [0.0, 5.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
projection = "orthographic"
ortho_height = 4.0
[shading]
terms = ["diffuse"]
[[light]]
position = [866025.4037844386, 500000.0, 0.0]
color = [1.0, 1.0, 1.0]
[[object]]
shape = "plane"
scale = [10.0, 1.0, 10.0]
material = { kd = [0.9, 0.5, 0.3] }
"#,
        &[],
    );
    // kd * cos(60) = (0.45, 0.25, 0.15) -> (114.75, 63.75, 38.25) -> (115, 64, 38).
    for (x, y) in [(16, 16), (0, 0), (31, 31), (5, 27)] {
        assert_close(img.get_pixel(x, y).0, [115, 64, 38], 1, "Lambert pixel");
    }
}

#[test]
fn specular_peak_of_a_light_at_the_eye_is_the_sum_of_all_terms() {
    // The sphere's pole faces the camera (rotate x 90) and projects onto the centre of pixel
    // (32, 32) of a 65x65 image. With the light at the eye, L = V = N there: cos(phi) = 1 and
    // cos(alpha) = 1, so the colour is Ia*ka + If*kd + If*ks.
    let img = render_toml(
        r#"
ambient = [0.1, 0.1, 0.1]
[output]
width = 65
height = 65
[camera]
eye = [0.0, 0.0, 3.0]
fovy = 60.0
[shading]
normals = "file"
[[light]]
position = [0.0, 0.0, 0.0]
space = "camera"
color = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
stacks = 24
slices = 48
rotate = [90.0, 0.0, 0.0]
material = { ka = [0.2, 0.2, 0.2], kd = [0.3, 0.2, 0.1], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
"#,
        &[],
    );
    // 0.02 + (0.3, 0.2, 0.1) + 0.5 = (0.82, 0.72, 0.62) -> (209.1, 183.6, 158.1).
    assert_close(img.get_pixel(32, 32).0, [209, 184, 158], 1, "peak");
    // It is the brightest pixel: the highlight falls off around it.
    let max_r = img.as_raw().chunks_exact(3).map(|p| p[0]).max().unwrap();
    assert!(max_r <= img.get_pixel(32, 32).0[0], "peak is the maximum");
    assert!(
        img.get_pixel(32, 22).0[0] + 10 < img.get_pixel(32, 32).0[0],
        "falls off above"
    );
    assert!(
        img.get_pixel(42, 32).0[0] + 10 < img.get_pixel(32, 32).0[0],
        "falls off to the right"
    );
}

const TRIANGLE_OBJ: &str = "\
v -1 -1 0
v 1 -1 0
v 0 1 0
vn -0.5 0 1
vn 0.5 -0.2 1
vn 0 0.7 1
f 1//1 2//2 3//3
";

fn triangle_scene(mode: &str) -> String {
    format!(
        r#"
ambient = [0.0, 0.0, 0.0]
[output]
width = 64
height = 64
[camera]
eye = [0.0, 0.0, 3.0]
projection = "orthographic"
ortho_height = 2.5
[shading]
mode = "{mode}"
normals = "file"
terms = ["diffuse"]
[[light]]
position = [0.3, 0.2, 0.0]
space = "camera"
[[object]]
mesh = "tri.obj"
material = {{ ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.0, 0.0, 0.0] }}
"#
    )
}

/// Vertex colours of TRIANGLE_OBJ in that scene, in f64 (eye space: z - 3; normal matrix I).
fn triangle_vertex_colours() -> [DVec3; 3] {
    let light = [RefLight {
        position: DVec3::new(0.3, 0.2, 0.0),
        color: DVec3::ONE,
    }];
    let m = RefMaterial {
        ka: DVec3::ZERO,
        kd: DVec3::ONE,
        ks: DVec3::ZERO,
        n: 0.0,
    };
    let v = [(-1.0, -1.0), (1.0, -1.0), (0.0, 1.0)];
    let n = [
        DVec3::new(-0.5, 0.0, 1.0),
        DVec3::new(0.5, -0.2, 1.0),
        DVec3::new(0.0, 0.7, 1.0),
    ];
    std::array::from_fn(|i| {
        phong(
            DVec3::new(v[i].0, v[i].1, -3.0),
            n[i],
            DVec3::ZERO,
            m,
            &light,
        )
    })
}

fn inside_triangle_pixels() -> Vec<(u32, u32)> {
    // Pixel centres well inside the triangle (ortho height 2.5 over 64 px: 25.6 px per unit).
    let to_px = |x: f64, y: f64| (((x + 1.25) * 25.6) as u32, ((1.25 - y) * 25.6) as u32);
    vec![
        to_px(0.0, 0.0),
        to_px(-0.5, -0.7),
        to_px(0.5, -0.7),
        to_px(0.0, 0.6),
    ]
}

#[test]
fn flat_takes_the_colour_of_the_last_vertex() {
    let expected = unorm8(triangle_vertex_colours()[2]);
    for no_ext in [false, true] {
        let dir = write_scene(&triangle_scene("flat"), &[("tri.obj", TRIANGLE_OBJ)]);
        let options = GpuOptions {
            no_provoking_vertex_ext: no_ext,
            ..validating()
        };
        let img = render_file(&dir.scene, &options);
        for (x, y) in inside_triangle_pixels() {
            assert_close(
                img.get_pixel(x, y).0,
                expected,
                1,
                &format!("flat pixel ({x},{y}), no_ext={no_ext}"),
            );
        }
    }
}

#[test]
fn smooth_interpolates_the_vertex_colours() {
    let c = triangle_vertex_colours();
    let dir = write_scene(&triangle_scene("smooth"), &[("tri.obj", TRIANGLE_OBJ)]);
    let img = render_file(&dir.scene, &validating());
    // Pixel (32, 32) has its centre at (x, y) = (0.5/25.6, -0.5/25.6) in view units, i.e.
    // (0.01953125, -0.01953125); barycentrics from the vertices (-1,-1), (1,-1), (0,1):
    let (x, y) = (0.5 / 25.6, -0.5 / 25.6);
    let w2 = (y + 1.0) / 2.0;
    let w1 = (x + 1.0 - w2) / 2.0;
    let w0 = 1.0 - w1 - w2;
    let expected = c[0] * w0 + c[1] * w1 + c[2] * w2;
    assert_close(img.get_pixel(32, 32).0, unorm8(expected), 1, "centre");
    // And the corners differ from each other: it is not flat.
    assert_ne!(unorm8(c[0]), unorm8(c[2]));
}

#[test]
fn an_object_up_left_in_view_is_up_left_in_the_png() {
    let img = render_toml(
        r#"
[output]
width = 64
height = 64
[camera]
eye = [0.0, 0.0, 4.0]
[shading]
terms = ["ambient"]
[[object]]
shape = "cube"
scale = [0.25, 0.25, 0.25]
translate = [-1.0, 1.0, 0.0]
material = { ka = [5.0, 0.0, 0.0] }
[[object]]
shape = "cube"
scale = [0.25, 0.25, 0.25]
translate = [1.0, -1.0, 0.0]
material = { ka = [0.0, 5.0, 0.0] }
"#,
        &[],
    );
    let centroid = |want: [u8; 3]| {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for y in 0..64 {
            for x in 0..64 {
                if img.get_pixel(x, y).0 == want {
                    sx += x as f64;
                    sy += y as f64;
                    n += 1.0;
                }
            }
        }
        assert!(n > 20.0, "object {want:?} visible");
        (sx / n, sy / n)
    };
    let (rx, ry) = centroid([255, 0, 0]);
    let (gx, gy) = centroid([0, 255, 0]);
    assert!(rx < 24.0 && ry < 24.0, "red cube up-left: ({rx}, {ry})");
    assert!(
        gx > 40.0 && gy > 40.0,
        "green cube down-right: ({gx}, {gy})"
    );
}

fn two_planes(red_first: bool) -> String {
    let red = r#"
[[object]]
shape = "plane"
rotate = [90.0, 0.0, 0.0]
material = { ka = [5.0, 0.0, 0.0] }
"#;
    let green = r#"
[[object]]
shape = "plane"
rotate = [90.0, 0.0, 0.0]
translate = [0.0, 0.0, 0.5]
scale = [0.5, 0.5, 0.5]
material = { ka = [0.0, 5.0, 0.0] }
"#;
    let (a, b) = if red_first {
        (red, green)
    } else {
        (green, red)
    };
    format!(
        "[output]\nwidth = 48\nheight = 48\n[shading]\nterms = [\"ambient\"]\ncull = \"none\"\n{a}{b}"
    )
}

#[test]
fn the_nearer_surface_wins_whatever_the_draw_order() {
    for red_first in [true, false] {
        let img = render_toml(&two_planes(red_first), &[]);
        assert_eq!(
            img.get_pixel(24, 24).0,
            [0, 255, 0],
            "the near green plane in the centre"
        );
        assert_eq!(
            img.get_pixel(24, 12).0,
            [255, 0, 0],
            "the far red plane around it"
        );
    }
}

fn plane_seen_from(eye_y: f64, cull: &str) -> String {
    format!(
        r#"
[output]
width = 32
height = 32
[camera]
eye = [0.0, {eye_y}, 0.0]
up = [0.0, 0.0, -1.0]
[shading]
terms = ["ambient"]
cull = "{cull}"
[[object]]
shape = "plane"
material = {{ ka = [5.0, 5.0, 5.0] }}
"#
    )
}

#[test]
fn back_faces_are_culled_only_with_cull_back() {
    let above_back = render_toml(&plane_seen_from(3.0, "back"), &[]);
    let below_back = render_toml(&plane_seen_from(-3.0, "back"), &[]);
    let below_none = render_toml(&plane_seen_from(-3.0, "none"), &[]);
    assert_eq!(
        above_back.get_pixel(16, 16).0,
        [255, 255, 255],
        "front face seen"
    );
    assert_eq!(
        count_non_background(&below_back, [0, 0, 0]),
        0,
        "back face culled"
    );
    assert_eq!(
        below_none.get_pixel(16, 16).0,
        [255, 255, 255],
        "back face drawn with cull none"
    );
}

fn lit_sphere(eye: &str, light: &str) -> String {
    format!(
        r#"
[output]
width = 48
height = 48
[camera]
eye = {eye}
[[light]]
{light}
[[object]]
shape = "sphere"
stacks = 16
slices = 32
material = {{ kd = [0.7, 0.6, 0.5], ks = [0.5, 0.5, 0.5], shininess = 30.0 }}
"#
    )
}

fn max_diff(a: &gouraud::render::RgbImage, b: &gouraud::render::RgbImage) -> u8 {
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap()
}

#[test]
fn camera_space_lights_move_with_the_camera_world_lights_do_not() {
    // Camera at (0,0,3) looking at the origin: eye space is world space shifted by -3 in z,
    // so the camera-space point (0,2,0) is the world point (0,2,3).
    let camera = render_toml(
        &lit_sphere(
            "[0.0, 0.0, 3.0]",
            "position = [0.0, 2.0, 0.0]\nspace = \"camera\"",
        ),
        &[],
    );
    let world = render_toml(
        &lit_sphere(
            "[0.0, 0.0, 3.0]",
            "position = [0.0, 2.0, 3.0]\nspace = \"world\"",
        ),
        &[],
    );
    assert!(max_diff(&camera, &world) <= 1, "same light, two spaces");
    // Move the camera to (3,0,0): the world light stays at (0,2,3), the camera light goes
    // with the eye, so the two images now differ; the camera-lit one looks like the first
    // (a sphere is symmetric about its axis, and the camera-space light keeps its place
    // relative to the view).
    let camera_moved = render_toml(
        &lit_sphere(
            "[3.0, 0.0, 0.0]",
            "position = [0.0, 2.0, 0.0]\nspace = \"camera\"",
        ),
        &[],
    );
    let world_moved = render_toml(
        &lit_sphere(
            "[3.0, 0.0, 0.0]",
            "position = [0.0, 2.0, 3.0]\nspace = \"world\"",
        ),
        &[],
    );
    assert!(
        max_diff(&camera_moved, &world_moved) > 40,
        "they differ once the camera moves"
    );
    // The sphere's tessellation is not symmetric under the 90-degree turn, so allow a few
    // levels of difference from the facets.
    assert!(
        max_diff(&camera_moved, &camera) <= 12,
        "a camera light keeps its place in view"
    );
}

#[test]
fn builtin_scene_renders_with_no_blue_and_a_dark_yellow_unlit_zone() {
    let scene = Scene::builtin_default();
    let img = render_scene(&scene, &validating());
    assert!(
        img.as_raw().chunks_exact(3).all(|p| p[2] == 0),
        "no blue anywhere"
    );
    // The bottom of the sphere, turned away from the green light above the camera: ambient
    // only, 0.5 * (0.5, 0.5, 0) = (0.25, 0.25, 0) -> (63.75, 63.75, 0).
    let (w, h) = (scene.output.width, scene.output.height);
    let bottom = img.get_pixel(w / 2, h * 86 / 100).0;
    assert_close(bottom, [64, 64, 0], 1, "unlit zone is dark yellow");
    // The top is lit green on top of it: more green than red.
    let top = img.get_pixel(w / 2, h / 2 - h / 5).0;
    assert!(top[1] > top[0] + 50, "lit zone is green-yellow: {top:?}");
}

#[test]
fn moving_the_camera_on_a_live_renderer_equals_a_fresh_render() {
    use gouraud::render::{Renderer, prepare};
    use gouraud::vk::{ColorFormat, Gpu};
    let first = lit_sphere("[0.0, 0.0, 3.0]", "position = [2.0, 2.0, 2.0]");
    let second = lit_sphere("[2.0, 1.0, 2.0]", "position = [2.0, 2.0, 2.0]");
    let dir_a = write_scene(&first, &[]);
    let dir_b = write_scene(&second, &[]);
    let scene_a = Scene::from_file(&dir_a.scene).unwrap();
    let scene_b = Scene::from_file(&dir_b.scene).unwrap();
    let expected = render_scene(&scene_b, &validating());

    let gpu = Gpu::new(&validating()).unwrap();
    let mut prepared = prepare(&scene_a).unwrap();
    let mut renderer = Renderer::new(&gpu, &prepared, ColorFormat::Unorm8).unwrap();
    renderer.render_frame(&prepared).unwrap();
    prepared.set_camera(&scene_b.camera, 48, 48).unwrap();
    renderer.render_frame(&prepared).unwrap();
    assert_eq!(renderer.read_rgb8().unwrap(), expected);
    drop(renderer);
    assert!(gpu.validation_messages().is_empty());
}

#[test]
fn a_buffer_beyond_the_allocation_limit_is_refused_with_the_limit_named() {
    use gouraud::vk::{Buffer, Gpu, VkError};
    let gpu = Gpu::new(&validating()).unwrap();
    let limit = gpu.max_allocation_size();
    let err = Buffer::new(
        &gpu,
        "positions",
        limit + 1,
        ash::vk::BufferUsageFlags::VERTEX_BUFFER,
        gpu_allocator::MemoryLocation::GpuOnly,
    )
    .err()
    .expect("refused");
    assert!(matches!(err, VkError::TooLarge { .. }), "{err}");
    assert!(err.to_string().contains("maxMemoryAllocationSize"), "{err}");
    assert!(gpu.validation_messages().is_empty());
}

/// An octahedron (radius 1) with its vertex normals: `plain` as a minimal file, `exported` as
/// exporters write it (comments ending lines, continued lines, objects, groups, smoothing
/// groups, texture coordinates, colours, relative indices, CRLF). The scene's material gives
/// ka and kd, so the colours stand for neither (tests/formats.rs draws them).
fn octahedron_objs() -> (String, String) {
    let vertices = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    // Counter-clockwise seen from outside.
    let faces = [
        [1, 3, 5],
        [3, 2, 5],
        [2, 4, 5],
        [4, 1, 5],
        [3, 1, 6],
        [2, 3, 6],
        [4, 2, 6],
        [1, 4, 6],
    ];
    let mut plain = String::new();
    for [x, y, z] in vertices {
        plain += &format!("v {x} {y} {z}\nvn {x} {y} {z}\n");
    }
    for [a, b, c] in faces {
        plain += &format!("f {a}//{a} {b}//{b} {c}//{c}\n");
    }
    let mut exported = String::from("# Exported\r\n\r\no octahedron\r\n");
    for (i, [x, y, z]) in vertices.into_iter().enumerate() {
        let colour = if i % 2 == 0 { " 0.5 0.25 1" } else { "" };
        exported += &format!("v {x:.6} {y:.6} \\\r\n  {z:.6}{colour} # vertex {i}\r\n");
        exported += &format!("vn {x} {y} {z}\r\nvt 0.5 0.5\r\n");
    }
    // One smoothing group for every face (`s off` then `s 1`): groups that split the faces
    // would change the vertex normals (tests/formats.rs checks that they do).
    exported += "s off\r\ns 1\r\ng top\r\n";
    for (k, [a, b, c]) in faces.into_iter().enumerate() {
        if k == 4 {
            exported += "s 1\r\ng bottom # the lower half\r\n";
        }
        let corner = |v: i32| {
            if k < 4 {
                format!("{v}/{v}/{v}")
            } else {
                let r = v - 7;
                format!("{r}/{r}/{r}")
            }
        };
        exported += &format!(
            "f {} {} \\\r\n{} # face {k}\r\n",
            corner(a),
            corner(b),
            corner(c)
        );
    }
    (plain, exported)
}

#[test]
fn an_obj_as_exporters_write_it_renders_as_the_plain_file() {
    let (plain, exported) = octahedron_objs();
    for (mode, normals) in [
        ("smooth", "file"),
        ("smooth", "vertex"),
        ("flat", "face"),
        ("fragment", "file"),
    ] {
        let scene = |mesh: &str| {
            format!(
                "[output]\nwidth = 64\nheight = 64\n[shading]\nmode = \"{mode}\"\nnormals = \"{normals}\"\n\
                 [[light]]\nposition = [2.0, 3.0, 4.0]\n\
                 [[object]]\nmesh = \"{mesh}\"\nrotate = [20.0, 30.0, 0.0]\n\
                 material = {{ ka = [0.2, 0.2, 0.2], kd = [0.8, 0.6, 0.4], ks = [0.5, 0.5, 0.5], shininess = 20.0 }}\n"
            )
        };
        let a = render_toml(&scene("plain.obj"), &[("plain.obj", &plain)]);
        let b = render_toml(&scene("exported.obj"), &[("exported.obj", &exported)]);
        assert!(
            count_non_background(&a, [0, 0, 0]) > 500,
            "{mode} {normals}"
        );
        assert!(
            a == b,
            "{mode} {normals}: the exported file renders differently"
        );
    }
}
