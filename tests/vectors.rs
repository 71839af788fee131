//! The lecture's vectors at a point, as a user asks for them: `gouraud probe --json` gives
//! Φ and α equal to acos of its cosines, worked here in f64 from the vectors it prints, and
//! `render --overlay vectors --pixel X,Y` draws N, V, L and R (H with Blinn) from the point,
//! projected here from the camera's definition, changing no pixel away from them.

mod common;

use common::*;
use glam::{DVec2, DVec3};
use gouraud::figure::vectors::{ARROW_FRACTION, END_ON, style};
use serde_json::Value;

/// A sphere under two lights, 320x240.
const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 320
height = 240
background = [0.0, 0.0, 0.0]
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
[shading]
mode = "smooth"
SPECULAR
[[light]]
position = [3.0, 2.0, 3.0]
color = [0.8, 0.8, 0.8]
[[light]]
position = [-3.0, -1.0, 2.0]
color = [0.3, 0.3, 0.3]
[[object]]
shape = "sphere"
stacks = 16
slices = 24
material = { ka = [0.2, 0.2, 0.6], kd = [0.2, 0.2, 0.6], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
"#;

fn scene(blinn: bool) -> SceneDir {
    let specular = if blinn { "specular = \"blinn\"" } else { "" };
    write_scene(&SCENE.replace("SPECULAR", specular), &[])
}

fn v3(v: &Value) -> DVec3 {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    DVec3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

fn probe(dir: &SceneDir, pixel: &str) -> Value {
    let root = dir.dir.path();
    let scene = dir.scene.to_str().unwrap();
    let out = gouraud(&["probe", scene, "--json", "--pixel", pixel], root);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The angle between two vectors in degrees, from their dot product as printed.
fn acos_deg(cos: f64) -> f64 {
    cos.clamp(-1.0, 1.0).acos().to_degrees()
}

#[track_caller]
fn check_angles(light: &Value, n: DVec3, v: DVec3, blinn: bool, what: &str) {
    let l = v3(&light["l"]);
    let r = v3(&light["r"]);
    let n_dot_l = light["n_dot_l"].as_f64().unwrap();
    let r_dot_v = light["r_dot_v"].as_f64().unwrap();
    // The cosines printed are those of the vectors printed...
    assert!((n.dot(l) - n_dot_l).abs() < 1e-12, "{what}: N.L");
    let (cos_alpha, r_or_h) = if blinn {
        let h = (l + v).normalize();
        assert!((h - r).length() < 1e-12, "{what}: with Blinn, r is H");
        (n.dot(h), "N.H")
    } else {
        let reflected = 2.0 * n * n.dot(l) - l;
        assert!((reflected - r).length() < 1e-12, "{what}: R = 2N(N.L) - L");
        (reflected.dot(v), "R.V")
    };
    assert!((cos_alpha - r_dot_v).abs() < 1e-12, "{what}: {r_or_h}");
    // ...and the angles are their arc cosines, to 1e-6 degrees.
    let phi = light["phi_deg"].as_f64().unwrap();
    let alpha = light["alpha_deg"].as_f64().unwrap();
    assert!((phi - acos_deg(n.dot(l))).abs() < 1e-6, "{what}: phi {phi}");
    assert!(
        (alpha - acos_deg(cos_alpha)).abs() < 1e-6,
        "{what}: alpha {alpha}"
    );
    assert!((0.0..=180.0).contains(&phi) && (0.0..=180.0).contains(&alpha));
}

#[test]
fn phi_and_alpha_are_the_arc_cosines_at_every_vertex_and_the_fragment() {
    for blinn in [false, true] {
        let dir = scene(blinn);
        for pixel in ["160,120", "200,90", "120,160"] {
            let p = probe(&dir, pixel);
            assert_eq!(p["background"], false, "{pixel}");
            let mut checked = 0;
            for (k, vertex) in p["vertices"].as_array().unwrap().iter().enumerate() {
                let (n, v) = (v3(&vertex["normal"]), v3(&vertex["view"]));
                for light in vertex["lights"].as_array().unwrap() {
                    check_angles(light, n, v, blinn, &format!("{pixel} vertex {k}"));
                    checked += 1;
                }
            }
            let (n, v) = (v3(&p["fragment_normal"]), v3(&p["fragment_view"]));
            assert!((v - (-v3(&p["fragment_position"])).normalize()).length() < 1e-12);
            for light in p["fragment_lights"].as_array().unwrap() {
                check_angles(light, n, v, blinn, &format!("{pixel} fragment"));
                checked += 1;
            }
            assert_eq!(
                checked,
                2 * 4,
                "two lights at three vertices and the fragment"
            );
        }
    }
}

/// The camera of `SCENE` as a pinhole, written here: eye-space point to pixel coordinates.
fn project(p: DVec3) -> DVec2 {
    let (w, h) = (320.0, 240.0);
    let t = (45f64.to_radians() / 2.0).tan();
    let nx = p.x / (-p.z * t * w / h);
    let ny = -p.y / (-p.z * t);
    DVec2::new((nx + 1.0) / 2.0 * w, (ny + 1.0) / 2.0 * h)
}

fn render(dir: &SceneDir, extra: &[&str], out: &str) -> image::RgbImage {
    let root = dir.dir.path();
    let mut args = vec!["render", dir.scene.to_str().unwrap(), "-o", out];
    args.extend_from_slice(extra);
    let o = gouraud(&args, root);
    assert!(o.status.success(), "{}", stderr(&o));
    image::open(root.join(out)).unwrap().to_rgb8()
}

fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).length()
}

#[test]
fn the_arrows_start_at_the_point_and_point_along_the_vectors_and_nothing_else_changes() {
    for blinn in [false, true] {
        let dir = scene(blinn);
        let pixel = (200u32, 90u32);
        let p = probe(&dir, "200,90");
        let base = render(&dir, &[], "base.png");
        let with = render(
            &dir,
            &["--overlay", "vectors", "--pixel", "200,90"],
            "vectors.png",
        );
        let point = v3(&p["fragment_position"]);
        let origin = project(point);
        let centre = DVec2::new(pixel.0 as f64 + 0.5, pixel.1 as f64 + 0.5);
        assert!((origin - centre).length() < 0.51, "{origin} vs {centre}");
        // The arrows' length: ARROW_FRACTION of the smaller side, across the view.
        let t = (45f64.to_radians() / 2.0).tan();
        let length = ARROW_FRACTION * 240.0 * (2.0 * point.z.abs() * t / 240.0);
        let n = v3(&p["fragment_normal"]);
        let mut arrows = vec![(style::N, n)];
        for light in p["fragment_lights"].as_array().unwrap() {
            let l = v3(&light["l"]);
            arrows.push((style::L, l));
            arrows.push((style::R, (2.0 * n * n.dot(l) - l).normalize()));
            if blinn {
                arrows.push((style::H, v3(&light["r"])));
            }
        }
        assert_eq!(arrows.len(), if blinn { 7 } else { 5 });
        let tips: Vec<DVec2> = arrows
            .iter()
            .map(|&(_, d)| project(point + d * length))
            .collect();
        // A label: at most 12 glyphs of 8 pixels, beside a tip or the point.
        let label_reach = 12.0 * 8.0 + 8.0;
        let ours: Vec<[u8; 3]> = vec![style::N, style::V, style::L, style::R, style::H, [0; 3]];
        let mut changed = 0;
        for (x, y, q) in with.enumerate_pixels() {
            let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            if q == base.get_pixel(x, y) {
                continue;
            }
            changed += 1;
            let on_a_shape = tips
                .iter()
                .any(|&tip| distance_to_segment(c, origin, tip) <= 7.0)
                || (c - origin).length() <= 9.0;
            let by_a_label = ours.contains(&q.0)
                && tips
                    .iter()
                    .chain([&origin])
                    .any(|&tip| (c - tip).length() <= label_reach);
            assert!(
                on_a_shape || by_a_label,
                "pixel {x},{y} changed to {:?}, away from every arrow and label",
                q.0
            );
        }
        assert!(changed > 100, "{changed} pixels changed");
        for (color, d) in arrows {
            let tip = project(point + d * length);
            assert!((tip - origin).length() > END_ON, "drawn as an arrow");
            // The shaft: pixels in an arrow's colour all along the segment (where arrows
            // cross, a later one covers an earlier one).
            let along = (tip - origin).length();
            let on_shaft = with
                .enumerate_pixels()
                .filter(|(x, y, q)| {
                    let c = DVec2::new(*x as f64 + 0.5, *y as f64 + 0.5);
                    ours[..5].contains(&q.0) && distance_to_segment(c, origin, tip) <= 1.0
                })
                .count();
            assert!(
                on_shaft as f64 >= 0.8 * along,
                "{color:?}: {on_shaft} pixels on a {along} pixel arrow"
            );
            // Its head at the tip, in its own colour (unless another arrow ends next to it,
            // whose head or label may cover it).
            let crowded = tips
                .iter()
                .any(|&other| other != tip && (other - tip).length() < 14.0);
            assert!(
                crowded
                    || with.enumerate_pixels().any(|(x, y, q)| {
                        let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                        q.0 == color && (c - tip).length() < 3.0
                    }),
                "{color:?}: nothing at the tip {tip}"
            );
        }
        // V points at the eye: a ring around the point in V's colour.
        let ring = with
            .enumerate_pixels()
            .filter(|(x, y, q)| {
                let c = DVec2::new(*x as f64 + 0.5, *y as f64 + 0.5);
                q.0 == style::V && ((c - origin).length() - 6.0).abs() < 1.5
            })
            .count();
        assert!(ring >= 12, "V's ring: {ring} pixels");
    }
}

#[test]
fn the_vectors_options_are_checked_before_anything_is_written() {
    let dir = scene(false);
    let root = dir.dir.path();
    let s = dir.scene.to_str().unwrap();
    for (args, says) in [
        (vec!["--overlay", "vectors"], "needs --pixel"),
        (
            vec!["--overlay", "wireframe", "--pixel", "3,4"],
            "only with --overlay vectors",
        ),
        (
            vec!["--overlay", "vectors", "--pixel", "3,4", "--at", "5"],
            "expected fragment",
        ),
        (vec!["--overlay", "vectors", "--pixel", "3;4"], "X,Y"),
        (
            vec!["--overlay", "vectors", "--pixel", "320,4"],
            "outside the 320x240 image",
        ),
        (vec!["--overlay", "vector"], "lights, vectors"),
    ] {
        let mut all = vec!["render", s, "-o", "out.png"];
        all.extend_from_slice(&args);
        let o = gouraud(&all, root);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!root.join("out.png").exists(), "{args:?} wrote a file");
    }
    // At a vertex, with another overlay: drawn; on the background: said, and the PNG written.
    let o = gouraud(
        &[
            "render",
            s,
            "-o",
            "v.png",
            "--overlay",
            "vectors,wireframe",
            "--pixel",
            "160,120",
            "--at",
            "2",
        ],
        root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("vectors at pixel 160,120: N, V, L0, R0, L1, R1"),
        "{}",
        stderr(&o)
    );
    let o = gouraud(
        &[
            "render",
            s,
            "-o",
            "b.png",
            "--overlay",
            "vectors",
            "--pixel",
            "0,0",
        ],
        root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("no surface covers pixel 0,0"));
}
