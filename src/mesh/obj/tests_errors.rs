//! The reader's messages: each names the file and the line, worked out by hand.

use std::fs;

use super::tests::{SQUARE, TempDir, invalid_at, load};
use super::*;
use crate::appearance::Material;

#[test]
fn bad_index_names_the_line() {
    let cases = [
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n",
            5,
            "vertex index 4 out of range (3 defined so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n",
            5,
            "vertex index 0: OBJ indices start at 1",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n",
            4,
            "vertex index -4 out of range (3 defined so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n",
            4,
            "normal index 1 out of range (0 defined so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2 3\n",
            4,
            "texture coordinate index 1 out of range (0 defined so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n",
            4,
            "vertex index 'x' is not an integer",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
            4,
            "vertex index '99999999999999999999' is not an integer",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n",
            4,
            "'3/1/1/1' is not a face vertex (v/vt/vn)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 /1\n",
            4,
            "face vertex '/1' has no position index",
        ),
        (
            "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n",
            3,
            "vertex index 3 out of range (2 defined so far)",
        ),
    ];
    for (i, (obj, want_line, want)) in cases.into_iter().enumerate() {
        let (line, message) = invalid_at(&format!("index-{i}"), obj);
        assert_eq!((line, message.as_str()), (Some(want_line), want), "{obj}");
    }
}

#[test]
fn bad_vertex_names_the_line() {
    let cases = [
        (
            "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n",
            2,
            "v needs 3 numbers; 'x' is not a number",
        ),
        (
            "# c\nv 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n",
            4,
            "vertex position [0.0, NaN, 0.0] / 1 is not finite",
        ),
        (
            "v 1e39 0 0\n",
            1,
            "vertex position [inf, 0.0, 0.0] / 1 is not finite",
        ),
        (
            "v 1e30 0 0 1e-30\n",
            1,
            "vertex position [1e30, 0.0, 0.0] / 0.000000000000000000000000000001 is not finite",
        ),
        ("v 0 0\n", 1, "v needs 3 numbers, found 2"),
        ("v 1 1 1 0\n", 1, "v has a bad weight w '0'"),
        ("v 1 1 1 \\\nw\n", 1, "v has a bad weight w 'w'"),
        (
            "v 1 1 1 1 1\n",
            1,
            "v has 5 numbers; it takes x y z, x y z w or x y z r g b",
        ),
        ("vn 1 1\n", 1, "vn needs 3 numbers, found 2"),
        ("vt 1 y\n", 1, "vt needs 2 numbers; 'y' is not a number"),
        ("vt 1\n", 1, "vt needs 2 numbers, found 1"),
        ("usemtl\n", 1, "usemtl needs a material name"),
        ("usemtl # no name\n", 1, "usemtl needs a material name"),
        ("mtllib\n", 1, "mtllib needs a file name"),
    ];
    for (i, (obj, want_line, want)) in cases.into_iter().enumerate() {
        let (line, message) = invalid_at(&format!("vertex-{i}"), obj);
        assert_eq!((line, message.as_str()), (Some(want_line), want), "{obj}");
    }
    // A normal that is zero or not finite is no error: the corner's normal is generated.
    let raw = load(
        "bad-vn",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn nan 0 0\nvn 0 0 0\nf 1//1 2//2 3//1\n",
    );
    assert!(raw.unwrap().corner_normals.is_none());
}

#[test]
fn short_face_names_the_line() {
    let (line, message) = invalid_at("short-face", &format!("{SQUARE}f 1 2 3\nf 1 2\n"));
    assert_eq!(
        (line, message.as_str()),
        (Some(6), "face has 2 vertices; at least 3 needed")
    );
    let (line, _) = invalid_at("empty-face", &format!("{SQUARE}f\n"));
    assert_eq!(line, Some(5));
    let (line, _) = invalid_at("comment-face", &format!("{SQUARE}f 1 2 # 3\n"));
    assert_eq!(line, Some(5));
}

#[test]
fn the_first_error_is_reported() {
    // The OBJ's own errors come before its libraries', which come before "has no faces".
    let (line, message) = invalid_at("first", "mtllib gone.mtl\nv 0 0 0\nf 1 1 2\nv x\n");
    assert_eq!(
        (line, message.as_str()),
        (Some(3), "vertex index 2 out of range (1 defined so far)")
    );
    let dir = TempDir::new("mtl-first");
    dir.write("bad.mtl", "newmtl m\nKd 1 1\n");
    match load_obj(&dir.write("mesh.obj", "mtllib bad.mtl\nv 0 0 0\n")) {
        Err(MeshError::Invalid { file, line, .. }) => {
            assert_eq!((file, line), (dir.0.join("bad.mtl"), Some(2)))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_obj_without_faces_is_an_error() {
    for text in ["", "\n\n", "# c\n", SQUARE, "\\", "v 0 0 0 \\"] {
        let err = load("nofaces", text).unwrap_err();
        assert!(err.to_string().ends_with("mesh.obj: has no faces"), "{err}");
    }
}

#[test]
fn a_missing_obj_is_an_io_error() {
    let dir = TempDir::new("missing");
    let path = dir.0.join("absent.obj");
    match load_obj(&path) {
        Err(MeshError::Io { file, .. }) => assert_eq!(file, path),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_missing_mtl_is_a_warning_naming_it_and_the_obj_line() {
    let dir = TempDir::new("missing-mtl");
    let obj = dir.write(
        "mesh.obj",
        format!("# x\nmtllib gone.mtl\n{SQUARE}usemtl red\nf 1 2 3\nusemtl red\nf 1 3 4\n"),
    );
    let raw = load_obj(&obj).unwrap();
    assert_eq!(raw.materials, vec![Material::default()]);
    assert_eq!(raw.triangle_materials, vec![0, 0]);
    let [missing, unknown] = &raw.notes[..] else {
        panic!("{:?}", raw.notes);
    };
    assert!(missing.warning && unknown.warning);
    let gone = dir.0.join("gone.mtl").display().to_string();
    assert!(
        missing
            .message
            .starts_with(&format!("{gone}: cannot read: ")),
        "{missing:?}"
    );
    let named_at = format!("(the material library named at {}:2)", obj.display());
    assert!(missing.message.contains(&named_at), "{missing:?}");
    // One warning per name, at its first usemtl.
    assert!(
        unknown.message.starts_with(&format!(
            "{}:7: usemtl red: no material library",
            obj.display()
        )),
        "{unknown:?}"
    );
}

#[test]
fn bad_mtl_values_name_the_file_and_key() {
    let dir = TempDir::new("bad-mtl");
    let obj = format!("mtllib bad.mtl\n{SQUARE}usemtl m\nf 1 2 3\n");
    let obj = dir.write("mesh.obj", obj);
    let mtl = dir.0.join("bad.mtl");
    // Negative, non-finite, and too short (on which tobj itself would panic).
    for (text, key) in [
        ("newmtl m\nKd 0.5 -0.1 0.5\n", "Kd"),
        ("newmtl m\nNs inf\nKa 0 0 0\n", "Ns"),
        ("newmtl m\nKs 0.5\n", "Ks"),
        ("newmtl m\nKa 1 one 1\n", "Ka"),
    ] {
        fs::write(&mtl, text).unwrap();
        match load_obj(&obj) {
            Err(MeshError::Invalid {
                file,
                line,
                message,
            }) => {
                assert_eq!(file, mtl);
                assert_eq!(line, Some(2), "{text}");
                assert!(message.starts_with(key), "{message}");
                assert!(message.contains("mesh.obj"), "{message}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}
