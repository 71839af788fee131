//! STL, binary and ASCII. A reader of our own rather than stl_io: stl_io takes a binary file
//! whose 80-byte header begins with "solid " (as SolidWorks and others write it) for ASCII and
//! fails on it, its ASCII messages carry no line, and it reads every line into `String`s.
//!
//! - Binary: an 80-byte header, a little-endian u32 triangle count, then 50 bytes per
//!   triangle (the facet normal, three vertices, a 16-bit attribute that is ignored). A file
//!   is binary when its size is exactly 84 + 50 * count, or when it does not start with
//!   `solid`; one shorter than its count needs is refused, naming the byte where the first
//!   incomplete triangle starts.
//! - ASCII: `solid [name]`, then `facet normal nx ny nz` / `outer loop` / three (or more,
//!   fanned) `vertex x y z` / `endloop` / `endfacet`, `endsolid [name]`; several solids may
//!   follow each other; keywords in any case.
//!
//! Corners that lie at bit-equal positions (-0.0 = 0.0) share a vertex, in first-use order:
//! STL stores every triangle's corners apart. The facet normals are the file's normals
//! (`normals = "file"`: each corner its facet's normal; a zero one counts as none); positions
//! must be finite.

use std::path::Path;

use rustc_hash::FxHashMap;

use super::normals::file_normal;
use super::weld::bits;
use super::{MeshError, RawMesh, skip_whitespace};
use crate::input::{MAX_MODEL_BYTES, read_file_limited};

const HEADER: usize = 84;
const TRIANGLE: usize = 50;

pub(super) fn load_stl(path: &Path) -> Result<RawMesh, MeshError> {
    let bytes =
        read_file_limited(path, MAX_MODEL_BYTES, "an STL file").map_err(MeshError::io(path))?;
    parse_stl(path, &bytes)
}

/// The mesh of an STL file held in `bytes`, named `path` in messages.
pub(super) fn parse_stl(path: &Path, bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let binary_size =
        binary_count(bytes).and_then(|n| n.checked_mul(TRIANGLE)?.checked_add(HEADER));
    let exact_binary = binary_size == Some(bytes.len());
    let fits_binary = binary_size.is_some_and(|b| b <= bytes.len());
    let mut mesh = Welder::default();
    if !exact_binary && starts_with_solid(bytes) {
        if let Err(ascii) = read_ascii(path, bytes, &mut mesh) {
            // A binary file with a "solid" header: bytes after its triangles, or too few for
            // them (ASCII STL has no NUL byte; a binary one's numbers nearly always do).
            if fits_binary {
                read_binary(path, bytes, &mut mesh).map_err(|_| ascii)?;
            } else if bytes.contains(&0) {
                read_binary(path, bytes, &mut mesh)?;
            } else {
                return Err(ascii);
            }
        }
    } else {
        read_binary(path, bytes, &mut mesh)?;
    }
    if mesh.triangles.is_empty() {
        return Err(MeshError::invalid(path, None, "has no facets"));
    }
    let any_normal = mesh.corner_normals.iter().any(|n| !n[0].is_nan());
    Ok(RawMesh {
        corner_normals: any_normal.then_some(mesh.corner_normals),
        ..RawMesh::single_material(mesh.positions, mesh.triangles)
    })
}

/// The triangle count of a binary STL's header.
fn binary_count(bytes: &[u8]) -> Option<usize> {
    let b = bytes.get(80..HEADER)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
}

fn starts_with_solid(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0);
    bytes[start..]
        .get(..5)
        .is_some_and(|w| w.eq_ignore_ascii_case(b"solid"))
        && bytes.get(start + 5).is_none_or(|b| b.is_ascii_whitespace())
}

/// The triangles, their corners welded by position as they come.
#[derive(Default)]
struct Welder {
    ids: FxHashMap<[u32; 3], u32>,
    positions: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    corner_normals: Vec<[f32; 3]>,
}

impl Welder {
    fn with_capacity(triangles: usize) -> Welder {
        Welder {
            ids: FxHashMap::with_capacity_and_hasher(triangles / 2 + 1, Default::default()),
            positions: Vec::with_capacity(triangles / 2 + 3),
            triangles: Vec::with_capacity(triangles),
            corner_normals: Vec::with_capacity(3 * triangles),
        }
    }

    fn vertex(&mut self, p: [f32; 3]) -> u32 {
        let next = self.positions.len() as u32;
        let id = *self.ids.entry(bits(p)).or_insert(next);
        if id == next {
            self.positions.push(p);
        }
        id
    }

    fn add(&mut self, normal: [f32; 3], corners: [[f32; 3]; 3]) {
        let t = corners.map(|p| self.vertex(p));
        self.triangles.push(t);
        self.corner_normals.extend([file_normal(normal); 3]);
    }
}

fn read_binary(path: &Path, bytes: &[u8], mesh: &mut Welder) -> Result<(), MeshError> {
    let Some(count) = binary_count(bytes) else {
        return Err(MeshError::invalid(
            path,
            None,
            format!(
                "is not an STL file: {} bytes, shorter than a binary STL's 84-byte header, and \
                 it does not start with 'solid'",
                bytes.len()
            ),
        ));
    };
    let whole = (bytes.len() - HEADER) / TRIANGLE;
    if whole < count {
        return Err(MeshError::invalid(
            path,
            None,
            format!(
                "at byte {}: truncated: the header says {count} triangles, which need {} bytes; \
                 the file has {} (triangle {whole} is the first incomplete one)",
                HEADER + whole * TRIANGLE,
                HEADER as u64 + count as u64 * TRIANGLE as u64,
                bytes.len()
            ),
        ));
    }
    *mesh = Welder::with_capacity(count);
    let float = |b: &[u8], k: usize| {
        f32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]])
    };
    for (t, b) in bytes[HEADER..HEADER + count * TRIANGLE]
        .chunks_exact(TRIANGLE)
        .enumerate()
    {
        let v = |i: usize| [float(b, i), float(b, i + 1), float(b, i + 2)];
        let corners = [v(3), v(6), v(9)];
        if !corners.iter().flatten().all(|c| c.is_finite()) {
            return Err(MeshError::invalid(
                path,
                None,
                format!(
                    "at byte {}: triangle {t} has a vertex that is not finite: {corners:?}",
                    HEADER + t * TRIANGLE
                ),
            ));
        }
        mesh.add(v(0), corners);
    }
    Ok(())
}

/// ASCII words with their line numbers.
struct Words<'a> {
    bytes: &'a [u8],
    at: usize,
    /// The line of `at`.
    line: usize,
    /// The line of the last word read: where a message points.
    word_line: usize,
}

impl<'a> Words<'a> {
    fn next(&mut self) -> Option<&'a [u8]> {
        skip_whitespace(self.bytes, &mut self.at, &mut self.line);
        let start = self.at;
        let rest = &self.bytes[self.at..];
        self.at += rest.iter().take_while(|b| !b.is_ascii_whitespace()).count();
        if self.at > start {
            self.word_line = self.line;
        }
        (self.at > start).then(|| &self.bytes[start..self.at])
    }

    /// The rest of the current line (a solid's name).
    fn skip_line(&mut self) {
        self.at += self.bytes[self.at..]
            .iter()
            .take_while(|&&b| b != b'\n')
            .count();
    }
}

fn read_ascii(path: &Path, bytes: &[u8], mesh: &mut Welder) -> Result<(), MeshError> {
    let mut w = Words {
        bytes,
        at: 0,
        line: 1,
        word_line: 1,
    };
    let err = |w: &Words, message: String| MeshError::invalid(path, Some(w.word_line), message);
    let fail = |w: &Words, message: String| Err(err(w, message));
    let shown = |word: Option<&[u8]>| match word {
        Some(word) => format!("'{}'", String::from_utf8_lossy(word)),
        None => "the end of the file".to_string(),
    };
    let is = |word: Option<&[u8]>, keyword: &str| {
        word.is_some_and(|w| w.eq_ignore_ascii_case(keyword.as_bytes()))
    };
    let mut corners: Vec<[f32; 3]> = Vec::new();
    loop {
        let word = w.next();
        if word.is_none() {
            return Ok(());
        }
        if !is(word, "solid") {
            return fail(&w, format!("expected 'solid', found {}", shown(word)));
        }
        w.skip_line();
        loop {
            let word = w.next();
            if is(word, "endsolid") {
                w.skip_line();
                break;
            }
            if !is(word, "facet") || !is(w.next(), "normal") {
                return fail(
                    &w,
                    format!(
                        "expected 'facet normal' or 'endsolid', found {}",
                        shown(word)
                    ),
                );
            }
            let normal = numbers(&mut w).map_err(|m| err(&w, format!("facet normal needs {m}")))?;
            for keyword in ["outer", "loop"] {
                let word = w.next();
                if !is(word, keyword) {
                    return fail(&w, format!("expected 'outer loop', found {}", shown(word)));
                }
            }
            corners.clear();
            loop {
                let word = w.next();
                if is(word, "endloop") {
                    break;
                }
                if !is(word, "vertex") {
                    return fail(
                        &w,
                        format!("expected 'vertex' or 'endloop', found {}", shown(word)),
                    );
                }
                let p = numbers(&mut w).map_err(|m| err(&w, format!("vertex needs {m}")))?;
                if !p.iter().all(|c| c.is_finite()) {
                    return fail(&w, format!("vertex {p:?} is not finite"));
                }
                corners.push(p);
            }
            if corners.len() < 3 {
                return fail(
                    &w,
                    format!("a facet has {} vertices; at least 3 needed", corners.len()),
                );
            }
            let word = w.next();
            if !is(word, "endfacet") {
                return fail(&w, format!("expected 'endfacet', found {}", shown(word)));
            }
            for k in 2..corners.len() {
                mesh.add(normal, [corners[0], corners[k - 1], corners[k]]);
            }
        }
    }
}

/// Three numbers, each exactly as `str::parse::<f32>` reads it. Err: what is missing.
fn numbers(w: &mut Words) -> Result<[f32; 3], String> {
    let mut out = [0.0f32; 3];
    for (i, slot) in out.iter_mut().enumerate() {
        let word = w.next().ok_or_else(|| format!("3 numbers, found {i}"))?;
        *slot = fast_float2::parse::<f32, _>(word).map_err(|_| {
            format!(
                "3 numbers; '{}' is not a number",
                String::from_utf8_lossy(word)
            )
        })?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(triangles: &[([f32; 3], [[f32; 3]; 3])], header: &[u8]) -> Vec<u8> {
        let mut b = header.to_vec();
        b.resize(80, b' ');
        b.extend((triangles.len() as u32).to_le_bytes());
        for (n, corners) in triangles {
            for x in n.iter().chain(corners.iter().flatten()) {
                b.extend(x.to_le_bytes());
            }
            b.extend([0u8; 2]);
        }
        b
    }

    const QUAD: [([f32; 3], [[f32; 3]; 3]); 2] = [
        (
            [0.0, 0.0, 1.0],
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        ),
        (
            [0.0, 0.0, 0.0],
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-0.0, 1.0, 0.0]],
        ),
    ];

    #[test]
    fn binary_and_ascii_read_the_same_welded_mesh() {
        let path = Path::new("q.stl");
        // A binary header that starts with "solid", as many exporters write it.
        let bin = parse_stl(path, &binary(&QUAD, b"solid exported by a CAD tool")).unwrap();
        let ascii = "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
            vertex 1 1 0\nendloop\nendfacet\n  FACET NORMAL 0 0 0\r\n OUTER LOOP\n vertex 0 0 0\n\
            vertex 1 1 0\nvertex -0 1 0\nendloop\nendfacet\nendsolid q\n";
        let text = parse_stl(path, ascii.as_bytes()).unwrap();
        for m in [&bin, &text] {
            assert_eq!(m.positions.len(), 4, "welded");
            assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
            let n = m.corner_normals.as_ref().unwrap();
            assert_eq!(n[0], [0.0, 0.0, 1.0]);
            assert!(n[3][0].is_nan(), "a zero facet normal is none");
        }
        assert_eq!(bin.positions, text.positions);
    }

    #[test]
    fn truncated_and_bad_files_name_the_byte_or_line() {
        let path = Path::new("q.stl");
        let full = binary(&QUAD, b"binary");
        let err = parse_stl(path, &full[..full.len() - 1])
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("q.stl: at byte 134: truncated: the header says 2 triangles"),
            "{err}"
        );
        let err = parse_stl(path, b"abc").unwrap_err().to_string();
        assert!(err.contains("not an STL file"), "{err}");
        let mut nan = QUAD;
        nan[1].1[2][0] = f32::NAN;
        let err = parse_stl(path, &binary(&nan, b"x"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("q.stl: at byte 134: triangle 1"), "{err}");
        let ascii = |s: &str| parse_stl(path, s.as_bytes()).unwrap_err().to_string();
        assert_eq!(
            ascii("solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0\nendloop\n"),
            "q.stl:5: vertex needs 3 numbers; 'endloop' is not a number"
        );
        assert_eq!(
            ascii("solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"),
            "q.stl:6: a facet has 2 vertices; at least 3 needed"
        );
        assert!(ascii("solid a\nfacet\n").starts_with("q.stl:2: expected 'facet normal'"));
        assert_eq!(ascii("solid a\nendsolid a\n"), "q.stl: has no facets");
        let err = parse_stl(path, &binary(&[], b"x")).unwrap_err().to_string();
        assert_eq!(err, "q.stl: has no facets");
    }
}
