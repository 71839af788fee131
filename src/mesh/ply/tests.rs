use std::path::Path;

use super::*;

/// A square of two triangles as one quad, with normals and colours, plus an `edge` element
/// the reader skips; written in `encoding`.
fn square(encoding: &str, faces_first: bool) -> Vec<u8> {
    let vertices: [([f32; 3], [f32; 3], [u8; 3]); 4] = [
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [255, 0, 0]),
        ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0, 255, 0]),
        ([1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0, 0, 255]),
        ([0.0, 1.0, 0.5], [0.0, 0.0, 2.0], [51, 102, 153]),
    ];
    let vertex_header = "element vertex 4\nproperty float x\nproperty float y\nproperty double z\n\
        property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n\
        property uchar green\nproperty uchar blue\nproperty list uchar float skipped\n";
    let face_header =
        "element face 1\nproperty uchar flags\nproperty list uchar uint vertex_indices\n";
    let mut text = format!("ply\nformat {encoding} 1.0\ncomment a square\n");
    if faces_first {
        text += face_header;
        text += vertex_header;
    } else {
        text += vertex_header;
        text += face_header;
    }
    text += "element edge 2\nproperty int a\nproperty int b\nend_header\n";
    let mut out = text.into_bytes();
    let big = encoding == "binary_big_endian";
    let mut put = |out: &mut Vec<u8>, bytes: &[u8]| {
        if big {
            out.extend(bytes.iter().rev());
        } else {
            out.extend(bytes);
        }
    };
    let write_vertices = |out: &mut Vec<u8>, put: &mut dyn FnMut(&mut Vec<u8>, &[u8])| {
        for (p, n, c) in vertices {
            if encoding == "ascii" {
                out.extend(
                    format!(
                        "{} {} {} {} {} {} {} {} {} 1 7.5\n",
                        p[0], p[1], p[2], n[0], n[1], n[2], c[0], c[1], c[2]
                    )
                    .bytes(),
                );
                continue;
            }
            put(out, &p[0].to_le_bytes());
            put(out, &p[1].to_le_bytes());
            put(out, &f64::from(p[2]).to_le_bytes());
            for x in n {
                put(out, &x.to_le_bytes());
            }
            out.extend(c);
            out.push(1);
            put(out, &7.5f32.to_le_bytes());
        }
    };
    let write_faces = |out: &mut Vec<u8>, put: &mut dyn FnMut(&mut Vec<u8>, &[u8])| {
        if encoding == "ascii" {
            out.extend(b"9 4 0 1 2 3\n");
            return;
        }
        out.push(9);
        out.push(4);
        for i in [0u32, 1, 2, 3] {
            put(out, &i.to_le_bytes());
        }
    };
    if faces_first {
        write_faces(&mut out, &mut put);
        write_vertices(&mut out, &mut put);
    } else {
        write_vertices(&mut out, &mut put);
        write_faces(&mut out, &mut put);
    }
    if encoding == "ascii" {
        out.extend(b"0 1\n1 2\n");
    } else {
        for i in [0i32, 1, 1, 2] {
            put(&mut out, &i.to_le_bytes());
        }
    }
    out
}

#[test]
fn every_encoding_reads_the_same_mesh() {
    let path = Path::new("s.ply");
    let want = parse_ply(path, &square("ascii", false)).unwrap();
    assert_eq!(want.positions.len(), 4);
    assert_eq!(want.positions[3], [0.0, 1.0, 0.5]);
    // The quad fanned from its first corner, as the OBJ reader fans it.
    assert_eq!(want.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    let colors = want.vertex_colors.as_ref().unwrap();
    assert_eq!(colors[0], [1.0, 0.0, 0.0]);
    assert_eq!(colors[3], [51.0 / 255.0, 102.0 / 255.0, 153.0 / 255.0]);
    // One normal per vertex, each corner its vertex's.
    assert!(want.corner_normals.is_none());
    let corner_normals = |m: &RawMesh| {
        let mut m = m.clone();
        m.expand_position_normals();
        m.corner_normals.unwrap()
    };
    let normals = corner_normals(&want);
    assert_eq!(normals[0], [0.0, 0.0, 1.0]);
    assert!(normals[2][0].is_nan(), "a zero normal is none");
    assert_eq!(normals[5], [0.0, 0.0, 2.0]);
    for encoding in ["binary_little_endian", "binary_big_endian", "ascii"] {
        for faces_first in [false, true] {
            let got = parse_ply(path, &square(encoding, faces_first)).unwrap();
            assert_eq!(got.positions, want.positions, "{encoding}");
            assert_eq!(got.triangles, want.triangles, "{encoding}");
            assert_eq!(got.vertex_colors, want.vertex_colors, "{encoding}");
            let bits = |m: &RawMesh| -> Vec<[u32; 3]> {
                corner_normals(m)
                    .iter()
                    .map(|n| n.map(f32::to_bits))
                    .collect()
            };
            assert_eq!(bits(&got), bits(&want), "{encoding}");
        }
    }
}

#[test]
fn a_truncated_binary_file_names_the_element_and_its_byte() {
    let path = Path::new("s.ply");
    let full = square("binary_little_endian", false);
    let body = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    // Vertices of 4 + 4 + 8 + 12 + 3 + 1 + 4 bytes; the face's index list cut short.
    let face = body + 4 * 36;
    let cut = &full[..face + 2 + 4 * 3];
    let err = parse_ply(path, cut).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!(
            "s.ply: at byte {face}: face 0 of 1: runs past the end"
        )),
        "{err}"
    );
    // Cut so short that the header's counts cannot fit: refused before reading.
    let err = parse_ply(path, &full[..body + 10]).unwrap_err().to_string();
    assert!(err.contains("truncated"), "{err}");
}

#[test]
fn bad_bodies_name_the_element_and_line() {
    let path = Path::new("s.ply");
    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let fails = |body: &str| {
        parse_ply(path, format!("{header}{body}").as_bytes())
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        fails("0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
        "s.ply:13: face 0 of 1: vertex index 3 out of range (3 vertices)"
    );
    assert_eq!(
        fails("0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"),
        "s.ply:11: vertex 1 of 3: 'x' is not a float"
    );
    assert_eq!(
        fails("0 0 0\n1 0 0\n0 1 inf\n3 0 1 2\n"),
        "s.ply:12: vertex 2 of 3: position [0.0, 1.0, inf] is not finite"
    );
    assert_eq!(
        fails("0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
        "s.ply:13: face 0 of 1: face has 2 vertices; at least 3 needed"
    );
    assert_eq!(
        fails("0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n"),
        "s.ply:13: face 0 of 1: '300' is not a uchar"
    );
    assert!(fails("0 0 0\n1 0 0\n0 1 0\n3 0 1\n").contains("ends before the element"));
    // One element a line (the spec): a value too many or too few is an error at its line, not
    // a shift of every element after it.
    assert_eq!(
        fails("0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n"),
        "s.ply:11: vertex 1 of 3: the line has more values than the element's 3 properties \
         take: '5'"
    );
    assert_eq!(
        fails("0 0 0\n1 0\n0 0 1 0\n3 0 1 2\n"),
        "s.ply:11: vertex 1 of 3: the line ends before the element does (too few values)"
    );
    assert_eq!(
        fails("0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0\n"),
        "s.ply:13: face 0 of 1: the line has more values than the element's 1 properties take: \
         '0'"
    );
    // Blank lines between elements and CR LF line ends are fine.
    let ok = format!("{header}0 0 0\r\n\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n");
    assert_eq!(
        parse_ply(path, ok.as_bytes()).unwrap().triangles,
        vec![[0, 1, 2]]
    );
    let no_faces = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
        property float z\nend_header\n0 0 0\n";
    let err = parse_ply(path, no_faces.as_bytes())
        .unwrap_err()
        .to_string();
    assert_eq!(err, "s.ply: has no faces");
    let no_xyz = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n";
    let err = parse_ply(path, no_xyz.as_bytes()).unwrap_err().to_string();
    assert_eq!(
        err,
        "s.ply:3: the vertex element has some of x y z but not all three"
    );
}
