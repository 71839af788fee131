//! The reader on small files written here, each mesh worked out by hand.

use std::fs;
use std::path::PathBuf;

use glam::DVec3;

use super::*;
use crate::appearance::Material;

/// A scratch folder, removed when dropped.
pub(super) struct TempDir(pub(super) PathBuf);

impl TempDir {
    pub(super) fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("gouraud-obj-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    pub(super) fn write(&self, name: &str, text: impl AsRef<[u8]>) -> PathBuf {
        let path = self.0.join(name);
        fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

pub(super) fn load(name: &str, obj: &str) -> Result<RawMesh, MeshError> {
    let dir = TempDir::new(name);
    load_obj(&dir.write("mesh.obj", obj))
}

/// The error's (line, message), for an OBJ that must be invalid.
pub(super) fn invalid_at(name: &str, obj: &str) -> (Option<usize>, String) {
    match load(name, obj) {
        Err(MeshError::Invalid {
            file,
            line,
            message,
        }) => {
            assert!(file.ends_with("mesh.obj"), "{}", file.display());
            (line, message)
        }
        other => panic!("expected an invalid-OBJ error, got {other:?}"),
    }
}

pub(super) const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
const A: [f32; 3] = [0.0, 0.0, 0.0];
const B: [f32; 3] = [1.0, 0.0, 0.0];
const C: [f32; 3] = [1.0, 1.0, 0.0];
const D: [f32; 3] = [0.0, 1.0, 0.0];

/// The positions of each triangle's corners.
fn corners(raw: &RawMesh) -> Vec<[f32; 3]> {
    raw.triangles
        .iter()
        .flatten()
        .map(|&v| raw.positions[v as usize])
        .collect()
}

fn rgb(r: f64, g: f64, b: f64) -> DVec3 {
    DVec3::new(r, g, b)
}

#[test]
fn one_triangle() {
    let raw = load("one", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert_eq!(raw.positions, vec![A, B, D]);
    assert_eq!(raw.triangles, vec![[0, 1, 2]]);
    assert_eq!(raw.triangle_materials, vec![0]);
    assert_eq!(raw.materials, vec![Material::default()]);
    assert_eq!(raw.corner_normals, None);
    assert_eq!(raw.smoothing_groups, None);
    assert_eq!(raw.vertex_colors, None);
}

#[test]
fn polygons_are_fanned_from_their_first_corner() {
    let raw = load("quad", &format!("{SQUARE}f 1 2 3 4\n")).unwrap();
    assert_eq!(raw.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    let pentagon = format!("{SQUARE}v 0.5 2 0\nf 1 2 3 5 4\n");
    let raw = load("pentagon", &pentagon).unwrap();
    // First use: 1 2 3 5 4 -> 0 1 2 3 4.
    assert_eq!(raw.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    assert_eq!(raw.positions, vec![A, B, C, [0.5, 2.0, 0.0], D]);
    assert_eq!(raw.triangle_materials, vec![0; 3]);
}

#[test]
fn vertices_are_kept_in_the_order_faces_first_use_them() {
    // The unused first vertex is left out; 5 3 4 then 2.
    let raw = load(
        "order",
        "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 5 3 4\nf 2 3 4\n",
    )
    .unwrap();
    assert_eq!(raw.positions, vec![C, B, D, A]);
    assert_eq!(raw.triangles, vec![[0, 1, 2], [3, 1, 2]]);
}

#[test]
fn each_model_has_its_own_copy_of_the_vertices_it_uses() {
    // o, g and a usemtl that changes the material start a model once the current one has
    // faces; `o` before any face, a repeated usemtl and `s` do not.
    let dir = TempDir::new("models");
    dir.write("x.mtl", "newmtl x\nKd 1 1 1\n");
    let text = format!(
        "mtllib x.mtl\no first\n{SQUARE}f 1 2 3\ng second\nf 3 4 1\nf 1 2 4\nusemtl x\nf 2 3 4\n\
         usemtl x\ns 1\nf 1 2 3\no c\no d\nf 4 3 2\n"
    );
    let raw = load_obj(&dir.write("mesh.obj", text)).unwrap();
    assert_eq!(
        raw.positions,
        vec![
            A, B, C, /* second */ C, D, A, B, /* x */ B, C, D, A, /* d */ D, C, B
        ]
    );
    assert_eq!(
        raw.triangles,
        vec![
            [0, 1, 2],
            [3, 4, 5],
            [5, 6, 4],
            [7, 8, 9],
            [10, 7, 8],
            [11, 12, 13]
        ]
    );
    assert_eq!(
        corners(&raw),
        [A, B, C, C, D, A, A, B, D, B, C, D, A, B, C, D, C, B]
    );
    assert_eq!(raw.triangle_materials, vec![1, 1, 1, 0, 0, 0]);
    assert_eq!(raw.smoothing_groups, Some(vec![0, 0, 0, 0, 1, 1]));
}

#[test]
fn relative_indices_and_crlf() {
    let raw = load(
        "relative",
        "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf -3 -2 -1\r\nv 1 1 0\r\nf -1 -3 +2\r\n",
    )
    .unwrap();
    assert_eq!(raw.positions, vec![A, B, D, C]);
    assert_eq!(raw.triangles, vec![[0, 1, 2], [3, 1, 1]]);
}

#[test]
fn file_normals_per_corner_with_gaps() {
    // Object "lit" names normals (the third one zero), object "bare" names none.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvn 0 0 0\n\
               o lit\nf 1//1 2//1 3//2\no bare\nf 1 3 4\n";
    let raw = load("normals", obj).unwrap();
    assert_eq!(raw.triangles.len(), 2);
    assert_eq!(raw.positions.len(), 6, "one copy per model");
    assert_eq!(raw.triangles[1], [3, 4, 5]);
    // Each vertex's corners name one vn: the normals are per position.
    assert!(raw.corner_normals.is_none());
    let mut raw = raw;
    raw.expand_position_normals();
    let normals = raw.corner_normals.unwrap();
    assert_eq!(normals[..2], [[0.0, 0.0, 1.0]; 2]);
    assert!(
        normals[2..].iter().flatten().all(|c| c.is_nan()),
        "{normals:?}"
    );
}

#[test]
fn corner_forms_and_texture_coordinates() {
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0 0.5\nvn 0 0 1\nvn 0 1 0\n\
               f 1/1/1 2/2/2 3//1\nf 1/1 2/-1 3/\nf -3//-1 2// 3/2/-2\n";
    let raw = load("corners", obj).unwrap();
    assert_eq!(raw.triangles, vec![[0, 1, 2]; 3]);
    // Vertex 1's corners name vn 1, none and vn 2: the normals stay per corner.
    assert!(raw.position_normals.is_none());
    let n = raw.corner_normals.unwrap();
    let (z, y, none) = ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [f32::NAN; 3]);
    let bits =
        |v: &[[f32; 3]]| -> Vec<[u32; 3]> { v.iter().map(|c| c.map(f32::to_bits)).collect() };
    assert_eq!(bits(&n), bits(&[z, y, z, none, none, none, y, none, z]));
}

#[test]
fn vertex_weights_divide_the_position() {
    let raw = load("w", "v 2 4 6 2\nv 1 0 0 1\nv 0 1 0 -0.5\nf 1 2 3\n").unwrap();
    assert_eq!(raw.positions, vec![[1.0, 2.0, 3.0], B, [-0.0, -2.0, -0.0]]);
    assert_eq!(raw.vertex_colors, None);
}

#[test]
fn comments_end_any_line() {
    let dir = TempDir::new("comments");
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\n");
    let obj = "# header\nmtllib m.mtl # the library\nv 0 0 0 # a\nv 1 0 0 #b\nv 0 1 0\t#\n\
               usemtl red # a note\nf 1 2 3 # note\ns 1 # on\nf 3 2 1 #\n";
    let raw = load_obj(&dir.write("mesh.obj", obj)).unwrap();
    assert_eq!(raw.positions, vec![A, B, D]);
    assert_eq!(raw.triangles, vec![[0, 1, 2], [2, 1, 0]]);
    let red = Material {
        kd: rgb(1.0, 0.0, 0.0),
        ..Material::default()
    };
    assert_eq!(raw.materials, vec![red]);
    assert_eq!(raw.triangle_materials, vec![0, 0]);
    assert_eq!(raw.smoothing_groups, Some(vec![0, 1]));
    // A `#` inside a word is no comment.
    let (line, message) = invalid_at("hash", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3#x\n");
    assert_eq!(line, Some(4));
    assert_eq!(message, "vertex index '3#x' is not an integer");
}

#[test]
fn a_trailing_backslash_continues_a_line() {
    let obj = "v 0 0 \\\n0\nv 1 \\\n 0 \\  \r\n 0\nv 0 1 0\nf 1 \\\n2 3\n\\\nf 1 2 3\n";
    let raw = load("continued", obj).unwrap();
    assert_eq!(raw.positions, vec![A, B, D]);
    assert_eq!(raw.triangles, vec![[0, 1, 2]; 2]);
    // Messages name the line where the statement starts.
    let (line, message) = invalid_at("continued-error", "v 0 0 0\nv 1 \\\n0 \\\nx\n");
    assert_eq!(line, Some(2));
    assert_eq!(message, "v needs 3 numbers; 'x' is not a number");
    let (line, message) = invalid_at("continued-index", "v 0 0 0\nv 1 0 0\n\nf 1 \\\n2 \\\n3\n");
    assert_eq!(line, Some(4));
    assert_eq!(message, "vertex index 3 out of range (2 defined so far)");
    // Lines after a continued statement keep their numbers.
    let (line, _) = invalid_at("after", "v 0 \\\n0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    assert_eq!(line, Some(5));
}

#[test]
fn separators_are_any_whitespace() {
    let obj = "v\t0 0 0\nv 1\u{a0}0\u{3000}0\nv  0\x0b1\x0c0\r\n \tf 1 2 3\r\n";
    let raw = load("spaces", obj).unwrap();
    assert_eq!(raw.positions, vec![A, B, D]);
    // Other non-ASCII text is part of a word.
    let (line, message) = invalid_at("latin1", "v 0 0 0\nv 1 0 0\nv 0 1 caf\u{e9}\n");
    assert_eq!(
        (line, message.as_str()),
        (Some(3), "v needs 3 numbers; 'caf\u{e9}' is not a number")
    );
}

#[test]
fn vertex_colours_are_read_when_present() {
    let raw = load(
        "colours",
        "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0.5 1\nf 1 2 3\no b\nf 3 1 2\n",
    )
    .unwrap();
    let (red, blue, none) = ([1.0, 0.0, 0.0], [0.0, 0.5, 1.0], [f32::NAN; 3]);
    let bits =
        |v: &[[f32; 3]]| -> Vec<[u32; 3]> { v.iter().map(|c| c.map(f32::to_bits)).collect() };
    // One per position of the mesh, copies included.
    assert_eq!(raw.positions, vec![A, B, D, D, A, B]);
    assert_eq!(
        bits(raw.vertex_colors.as_ref().unwrap()),
        bits(&[red, none, blue, blue, red, none])
    );
    let (line, message) = invalid_at("bad-colour", "v 0 0 0\nv 1 0 0 1 x 0\n");
    assert_eq!(line, Some(2));
    assert_eq!(message, "v colour needs 3 numbers; 'x' is not a number");
    let (line, message) = invalid_at("inf-colour", "v 0 0 0 1 inf 0\n");
    assert_eq!(
        (line, message.as_str()),
        (Some(1), "v colour [1.0, inf, 0.0] is not finite")
    );
}

#[test]
fn smoothing_groups_are_read_when_present() {
    let obj = format!(
        "{SQUARE}f 1 2 3\ns 1\nf 1 2 3\nf 1 3 4 2\ns off\nf 1 2 3\ns 7\nf 1 2 3\ns 0\nf 1 2 3\n"
    );
    let raw = load("smoothing", &obj).unwrap();
    assert_eq!(raw.smoothing_groups, Some(vec![0, 1, 1, 1, 0, 7, 0]));
    assert_eq!(raw.triangles.len(), 7);
    let (line, message) = invalid_at("bad-s", &format!("{SQUARE}s on\n"));
    assert_eq!(line, Some(5));
    assert_eq!(
        message,
        "s needs a smoothing group number or 'off', not 'on'"
    );
    let (line, _) = invalid_at("no-s", &format!("{SQUARE}f 1 2 3\ns\n"));
    assert_eq!(line, Some(6));
}

#[test]
fn unknown_statements_are_ignored() {
    let obj = format!(
        "{SQUARE}vp 0.5\np 1\ncstype bezier\ndeg 3\ncurv 0 1 1 2 \\\n 3 4\nend\nmg 1\n\
         lod 1\nfoo bar\nf 1 2 3\nvertex 1\n"
    );
    let raw = load("unknown", &obj).unwrap();
    assert_eq!(raw.triangles, vec![[0, 1, 2]]);
}

#[test]
fn polylines_are_checked_then_ignored() {
    // Not surfaces: their vertices are not copied into the mesh.
    let raw = load(
        "lines",
        &format!("{SQUARE}l 1 2 3 4\nl 1 2\nl -1\nf 2 3 4\n"),
    )
    .unwrap();
    assert_eq!(raw.triangles, vec![[0, 1, 2]]);
    assert_eq!(raw.positions, vec![B, C, D]);
    let (line, message) = invalid_at("line-index", &format!("{SQUARE}l 1 5\nf 1 2 3\n"));
    assert_eq!(line, Some(5));
    assert_eq!(message, "vertex index 5 out of range (4 defined so far)");
    let (line, message) = invalid_at("line-vt", &format!("{SQUARE}l 1 -1/1\nf 1 2 3\n"));
    assert_eq!(line, Some(5));
    assert_eq!(
        message,
        "texture coordinate index 1 out of range (0 defined so far)"
    );
    let (line, message) = invalid_at("onlylines", &format!("{SQUARE}l 1 2 3\n"));
    assert_eq!((line, message.as_str()), (None, "has no faces"));
}

#[test]
fn two_material_groups_load_their_constants() {
    let dir = TempDir::new("materials");
    dir.write(
        "two.mtl",
        "# two materials\nnewmtl red\nKa 0.1 0 0\nKd 0.9 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\n\n\
         newmtl blue\nKd 0 0 1\n",
    );
    let obj =
        format!("mtllib two.mtl\n{SQUARE}f 1 2 3\nusemtl red\nf 1 3 4\nusemtl blue\nf 1 2 4\n");
    let raw = load_obj(&dir.write("mesh.obj", &obj)).unwrap();
    let red = Material {
        ka: rgb(0.1, 0.0, 0.0),
        kd: rgb(0.9, 0.1, 0.1),
        ks: rgb(0.5, 0.5, 0.5),
        shininess: 32.0,
        ke: DVec3::ZERO,
    };
    // Keys the MTL leaves out keep OpenGL's defaults.
    let blue = Material {
        kd: rgb(0.0, 0.0, 1.0),
        ..Material::default()
    };
    // The triangle before any usemtl gets a default material, appended last.
    assert_eq!(raw.materials, vec![red, blue, Material::default()]);
    assert_eq!(raw.triangle_materials, vec![2, 0, 1]);
    assert_eq!(corners(&raw), vec![A, B, C, A, C, D, A, B, D]);
    // Each material starts a model: 3 + 3 + 3 copied vertices.
    assert_eq!(raw.positions.len(), 9);
}

#[test]
fn material_names_are_the_rest_of_the_line() {
    let dir = TempDir::new("names");
    dir.write(
        "my lib.mtl",
        "newmtl my red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n",
    );
    // A name may hold spaces; a tab may follow the keyword; a library counts from its
    // `mtllib` on (the first usemtl, before it, finds nothing).
    let obj = format!(
        "usemtl blue\n{SQUARE}f 1 2 3\nmtllib\tmy lib.mtl\nf 1 2 3\n  usemtl   my red  \nf 1 2 3\nusemtl blue\nf 1 2 3\nusemtl none\nf 1 2 3\n"
    );
    let raw = load_obj(&dir.write("mesh.obj", obj)).unwrap();
    assert_eq!(raw.materials.len(), 3);
    assert_eq!(raw.materials[0].kd, rgb(1.0, 0.0, 0.0));
    assert_eq!(raw.materials[2], Material::default());
    assert_eq!(raw.triangle_materials, vec![2, 2, 0, 1, 2]);
}

#[test]
fn without_materials_there_is_one_default() {
    let raw = load("nomtl", &format!("{SQUARE}f 1 2 3\n")).unwrap();
    assert_eq!(raw.materials, vec![Material::default()]);
    assert_eq!(raw.triangle_materials, vec![0]);
    // A usemtl naming no known material also means the default.
    let raw = load("unknown-mtl", &format!("{SQUARE}usemtl nothing\nf 1 2 3\n")).unwrap();
    assert_eq!(raw.materials, vec![Material::default()]);
}

/// An OBJ that is a named pipe is refused by what it is, before it is opened (opening it would
/// wait for a writer): a mesh is a regular file (docs/reliability.md, "Only regular files").
#[test]
fn an_obj_that_is_a_pipe_is_refused_before_it_is_opened() {
    let dir = TempDir::new("pipe");
    let fifo = dir.0.join("mesh.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("no mkfifo here: skipped");
        return;
    }
    match load_obj(&fifo) {
        Err(MeshError::Io { message, .. }) => {
            assert!(
                message.starts_with("is a FIFO (named pipe), not a regular file"),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn normals_named_like_their_vertices_are_kept_per_position() {
    // A 40 x 30 grid of quads, `f a//a b//b c//c`, then a second model over the same file
    // vertices: each model has its own copies, each copy one normal.
    let (w, h) = (41, 31);
    let normal = |v: usize| [(v % 7) as f32, 1.0, (v % 5) as f32];
    let mut obj = String::new();
    for v in 0..w * h {
        obj += &format!("v {} {} 0\n", v % w, v / w);
    }
    for v in 0..w * h {
        let [x, y, z] = normal(v);
        obj += &format!("vn {x} {y} {z}\n");
    }
    let mut file_corners = Vec::new();
    for model in ["o first", "o second"] {
        obj += model;
        obj += "\n";
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let (a, b, c, d) = (
                    y * w + x,
                    y * w + x + 1,
                    (y + 1) * w + x + 1,
                    (y + 1) * w + x,
                );
                let [a1, b1, c1, d1] = [a, b, c, d].map(|v| v + 1);
                obj += &format!("f {a1}//{a1} {b1}//{b1} {c1}//{c1} {d1}//{d1}\n");
                file_corners.extend([a, b, c, a, c, d]);
            }
        }
    }
    let raw = load("position-normals", &obj).unwrap();
    assert!(raw.corner_normals.is_none());
    let per_position = raw.position_normals.clone().expect("per position");
    assert_eq!(per_position.len(), raw.positions.len());
    assert_eq!(raw.positions.len(), 2 * w * h, "one copy per model");
    let mut expanded = raw;
    expanded.expand_position_normals();
    let corners = expanded.corner_normals.unwrap();
    let want: Vec<[f32; 3]> = file_corners.iter().map(|&v| normal(v)).collect();
    assert_eq!(corners, want);
    // A shared vertex with another normal at one corner: per corner again, the same values.
    let changed = obj.replacen("f 1//1 2//2 ", "f 1//1 2//3 ", 1);
    let raw = load("corner-normals", &changed).unwrap();
    assert!(raw.position_normals.is_none());
    let mut want = want;
    want[1] = normal(2);
    assert_eq!(raw.corner_normals.unwrap(), want);
}
