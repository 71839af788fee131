//! A generated test model: a bumpy (2, 3) torus knot written as OBJ text, a closed tube of
//! 2 * along * around triangles (70,000 for 700 x 50: the size of a scanned bunny). No
//! third-party model is committed; every test makes its own. Included by path
//! (`#[path = "common/knot.rs"]`) where a test needs it.
#![allow(dead_code)]

use std::fmt::Write as _;

use glam::DVec3;

/// The knot's centre line: (2 + cos 3t) (cos 2t, sin 2t) / 2, height -sin(3t) / 2.
fn centre(t: f64) -> DVec3 {
    let r = 2.0 + (3.0 * t).cos();
    DVec3::new(r * (2.0 * t).cos(), r * (2.0 * t).sin(), -(3.0 * t).sin()) * 0.5
}

/// OBJ text (`v` and `f` lines, counter-clockwise seen from outside) of the knot's tube,
/// radius 0.22 with bumps of 15%, `along` rings of `around` vertices.
pub fn torus_knot_obj(along: usize, around: usize) -> String {
    let mut out = String::new();
    let h = 1e-4;
    for i in 0..along {
        let t = std::f64::consts::TAU * i as f64 / along as f64;
        let c = centre(t);
        let tangent = (centre(t + h) - centre(t - h)).normalize();
        let bend = centre(t + h) + centre(t - h) - 2.0 * c;
        let normal = (bend - tangent * bend.dot(tangent)).normalize();
        let binormal = tangent.cross(normal);
        for j in 0..around {
            let a = std::f64::consts::TAU * j as f64 / around as f64;
            let r = 0.22 * (1.0 + 0.15 * (9.0 * t).sin() * (3.0 * a).cos());
            let p = c + (normal * a.cos() + binormal * a.sin()) * r;
            let _ = writeln!(out, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z);
        }
    }
    let at = |i: usize, j: usize| (i % along) * around + (j % around) + 1;
    for i in 0..along {
        for j in 0..around {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            let _ = writeln!(out, "f {a} {b} {c}\nf {a} {c} {d}");
        }
    }
    out
}

/// A scene of the knot (`knot.obj` beside it), lit from the upper right, with a highlight.
pub const KNOT_SCENE: &str = r#"
ambient = [0.3, 0.3, 0.3]
[output]
width = 64
height = 64
[camera]
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
fovy = 45.0
[shading]
mode = "smooth"
normals = "vertex"
[[light]]
position = [2.0, 3.0, 4.0]
[[object]]
mesh = "knot.obj"
material = { ka = [0.3, 0.15, 0.1], kd = [0.7, 0.35, 0.2], ks = [0.6, 0.6, 0.6], shininess = 40.0 }
"#;
