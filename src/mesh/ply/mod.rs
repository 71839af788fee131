//! PLY (Stanford triangle format): ASCII, binary little and big endian. A reader of our own
//! rather than ply-rs-bw: that crate builds a struct per element and a `Vec` per face and
//! matches property names per value, where this reads each vertex and face in place with the
//! roles of its properties worked out once; and its messages carry no byte offset.
//!
//! - The header (`header.rs`): `format`, `element NAME COUNT`, `property TYPE NAME`,
//!   `property list COUNT_TYPE ITEM_TYPE NAME`, comments; every count checked against the
//!   file's size before anything is allocated.
//! - `vertex`: `x`, `y`, `z` (any numeric type; finite), optional `nx ny nz` (the file's
//!   normals, used by `normals = "file"`) and `red green blue` (uchar / 255, ushort / 65535,
//!   uint / 2^32-1, float and double as they are: linear, like every colour in gouraud).
//! - `face`: a list `vertex_indices` (or `vertex_index`) of 3 or more indices (from 0),
//!   fanned from its first corner as an OBJ polygon is. Other elements and properties are
//!   read past.
//!
//! Errors name the file and, in ASCII files, the line; in binary ones the byte offset of the
//! element: `m.ply: at byte 1234: face 12 of 100 runs past the end of the file (1240 bytes)`.

mod header;
#[cfg(test)]
mod tests;

use std::path::Path;

use self::header::{Element, Encoding, Header, Kind, Scalar, parse_header};
use super::normals::file_normal;
use super::{MeshError, RawMesh, skip_whitespace};
use crate::input::{MAX_MODEL_BYTES, read_file_limited};

pub(super) fn load_ply(path: &Path) -> Result<RawMesh, MeshError> {
    let bytes =
        read_file_limited(path, MAX_MODEL_BYTES, "a PLY file").map_err(MeshError::io(path))?;
    parse_ply(path, &bytes)
}

/// The mesh of a PLY file held in `bytes`, named `path` in messages.
pub(super) fn parse_ply(path: &Path, bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let header =
        parse_header(bytes).map_err(|(line, message)| MeshError::invalid(path, line, message))?;
    let roles = Roles::of(&header).map_err(|(line, m)| MeshError::invalid(path, Some(line), m))?;
    let mut values = Values {
        bytes,
        at: header.body,
        line: header.lines + 1,
        encoding: header.encoding,
    };
    let mut mesh = Read {
        vertex_count: roles.vertex_count,
        ..Read::default()
    };
    for (e, element) in header.elements.iter().enumerate() {
        let result = if Some(e) == roles.vertex {
            mesh.read_vertices(&mut values, element, &roles)
        } else if Some(e) == roles.face.map(|(f, _)| f) {
            mesh.read_faces(&mut values, element, roles.face.map_or(0, |(_, p)| p))
        } else {
            skip(&mut values, element)
        };
        // Where it lies: its line (ASCII) or the byte offset of the element (binary).
        result.map_err(|(i, start, message)| {
            let message = format!("{} {i} of {}: {message}", element.name, element.count);
            match header.encoding {
                Encoding::Ascii => MeshError::invalid(path, Some(values.line), message),
                _ => MeshError::invalid(path, None, format!("at byte {start}: {message}")),
            }
        })?;
    }
    if mesh.triangles.is_empty() {
        return Err(MeshError::invalid(path, None, "has no faces"));
    }
    // One normal per vertex, each corner its vertex's (a zero or non-finite one: none,
    // generated).
    let position_normals = roles
        .normals
        .map(|_| mesh.normals.into_iter().map(file_normal).collect());
    Ok(RawMesh {
        position_normals,
        vertex_colors: roles.colors.is_some().then_some(mesh.colors),
        ..RawMesh::single_material(mesh.positions, mesh.triangles)
    })
}

/// What the vertex and face elements' properties are for, worked out once from the header.
struct Roles {
    /// The element index of `vertex`, and the properties of x, y, z.
    vertex: Option<usize>,
    vertex_count: usize,
    position: [usize; 3],
    normals: Option<[usize; 3]>,
    /// With the type each colour channel has (its scale).
    colors: Option<[usize; 3]>,
    /// The element index of `face`, and its index list's property.
    face: Option<(usize, usize)>,
}

impl Roles {
    fn of(header: &Header) -> Result<Roles, (usize, String)> {
        let vertex = header.elements.iter().position(|e| e.name == "vertex");
        let Some(v) = vertex else {
            return Err((
                header.lines,
                "the header declares no vertex element".to_string(),
            ));
        };
        let element = &header.elements[v];
        let scalar = |name: &str| -> Result<Option<usize>, (usize, String)> {
            let scalar = |i: usize| match element.properties[i].kind {
                Kind::Scalar(_) => Ok(i),
                Kind::List { .. } => Err((
                    element.line,
                    format!("vertex property {name} is a list; it must be a number"),
                )),
            };
            element.property(name).map(scalar).transpose()
        };
        let three = |names: [&str; 3]| -> Result<Option<[usize; 3]>, (usize, String)> {
            let found = [scalar(names[0])?, scalar(names[1])?, scalar(names[2])?];
            match found {
                [Some(a), Some(b), Some(c)] => Ok(Some([a, b, c])),
                [None, None, None] => Ok(None),
                _ => Err((
                    element.line,
                    format!(
                        "the vertex element has some of {} {} {} but not all three",
                        names[0], names[1], names[2]
                    ),
                )),
            }
        };
        let Some(position) = three(["x", "y", "z"])? else {
            return Err((element.line, "the vertex element has no x y z".to_string()));
        };
        let normals = three(["nx", "ny", "nz"])?;
        let colors = three(["red", "green", "blue"])?;
        if let Some(c) = colors {
            for i in c {
                let p = &element.properties[i];
                if matches!(p.kind, Kind::Scalar(Scalar::I8 | Scalar::I16 | Scalar::I32)) {
                    return Err((
                        element.line,
                        format!(
                            "vertex property {}: a colour is uchar, ushort, uint, float or double",
                            p.name
                        ),
                    ));
                }
            }
        }
        let face_list = |f: usize| {
            let element = &header.elements[f];
            let list = element
                .property("vertex_indices")
                .or_else(|| element.property("vertex_index"));
            match list.map(|i| (i, element.properties[i].kind)) {
                Some((i, Kind::List { item, .. })) if item.is_integer() => Ok((f, i)),
                Some(_) => Err((
                    element.line,
                    "the face's vertex_indices must be a list of integers".to_string(),
                )),
                None => Err((
                    element.line,
                    "the face element has no vertex_indices list".to_string(),
                )),
            }
        };
        let face = header.elements.iter().position(|e| e.name == "face");
        let face = face.map(face_list).transpose()?;
        Ok(Roles {
            vertex,
            vertex_count: element.count,
            position,
            normals,
            colors,
            face,
        })
    }
}

/// An element's error: its number, the byte it starts at, and the message.
type ElementError = (usize, usize, String);

/// The mesh as it is read.
#[derive(Default)]
struct Read {
    positions: Vec<[f32; 3]>,
    /// Per vertex, when the file gives normals.
    normals: Vec<[f32; 3]>,
    colors: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    vertex_count: usize,
}

impl Read {
    fn read_vertices(
        &mut self,
        values: &mut Values,
        element: &Element,
        roles: &Roles,
    ) -> Result<(), ElementError> {
        self.positions.reserve_exact(element.count);
        if roles.normals.is_some() {
            self.normals.reserve_exact(element.count);
        }
        if roles.colors.is_some() {
            self.colors.reserve_exact(element.count);
        }
        let mut row = vec![0.0f64; element.properties.len()];
        for i in 0..element.count {
            let start = values.begin_element();
            let fail = |m: String| (i, start, m);
            for (slot, p) in row.iter_mut().zip(&element.properties) {
                *slot = values.property(p.kind).map_err(fail)?;
            }
            values.end_element(element).map_err(fail)?;
            let position = roles.position.map(|k| row[k] as f32);
            if !position.iter().all(|c| c.is_finite()) {
                return Err(fail(format!("position {position:?} is not finite")));
            }
            self.positions.push(position);
            if let Some(n) = roles.normals {
                self.normals.push(n.map(|k| row[k] as f32));
            }
            if let Some(c) = roles.colors {
                let rgb = c.map(|k| match element.properties[k].kind {
                    Kind::Scalar(Scalar::U8) => row[k] as f32 / 255.0,
                    Kind::Scalar(Scalar::U16) => row[k] as f32 / 65535.0,
                    Kind::Scalar(Scalar::U32) => (row[k] / 4294967295.0) as f32,
                    _ => row[k] as f32,
                });
                let max = crate::appearance::MAX_LIGHTING_VALUE as f32;
                if !rgb.iter().all(|c| (0.0..=max).contains(c)) {
                    return Err(fail(format!("colour {rgb:?} must be in 0..={max:e}")));
                }
                self.colors.push(rgb);
            }
        }
        Ok(())
    }

    fn read_faces(
        &mut self,
        values: &mut Values,
        element: &Element,
        list: usize,
    ) -> Result<(), ElementError> {
        self.triangles.reserve(element.count);
        let mut corners: Vec<u32> = Vec::new();
        for i in 0..element.count {
            let start = values.begin_element();
            let fail = |m: String| (i, start, m);
            for (k, p) in element.properties.iter().enumerate() {
                match p.kind {
                    Kind::List { count, item } if k == list => {
                        let n = values.count(count).map_err(fail)?;
                        corners.clear();
                        for _ in 0..n {
                            let v = values.number(item).map_err(fail)?;
                            if !(v >= 0.0 && v < self.vertex_count as f64) {
                                return Err(fail(format!(
                                    "vertex index {v} out of range ({} vertices)",
                                    self.vertex_count
                                )));
                            }
                            corners.push(v as u32);
                        }
                    }
                    kind => {
                        values.property(kind).map_err(fail)?;
                    }
                }
            }
            values.end_element(element).map_err(fail)?;
            if corners.len() < 3 {
                return Err(fail(format!(
                    "face has {} vertices; at least 3 needed",
                    corners.len()
                )));
            }
            // Fanned from the first corner, as the OBJ reader fans a polygon.
            let fan = (2..corners.len()).map(|k| [corners[0], corners[k - 1], corners[k]]);
            self.triangles.extend(fan);
        }
        Ok(())
    }
}

/// Reads past an element the mesh does not use.
fn skip(values: &mut Values, element: &Element) -> Result<(), ElementError> {
    let fixed = element
        .properties
        .iter()
        .map(|p| match p.kind {
            Kind::Scalar(s) => Some(s.size()),
            Kind::List { .. } => None,
        })
        .sum::<Option<usize>>();
    if let (Some(size), true) = (fixed, values.encoding != Encoding::Ascii) {
        // Checked against the file's size by the header.
        values.at += size * element.count;
        return Ok(());
    }
    for i in 0..element.count {
        let start = values.begin_element();
        for p in &element.properties {
            values.property(p.kind).map_err(|m| (i, start, m))?;
        }
        values.end_element(element).map_err(|m| (i, start, m))?;
    }
    Ok(())
}

/// The body's numbers, one after another.
struct Values<'a> {
    bytes: &'a [u8],
    at: usize,
    /// ASCII: the line of `at`.
    line: usize,
    encoding: Encoding,
}

impl Values<'_> {
    /// Where the next element starts. ASCII: each element is one line (the spec), so blank
    /// lines before it are passed and its values must all be on the line it starts on.
    fn begin_element(&mut self) -> usize {
        if self.encoding == Encoding::Ascii {
            skip_whitespace(self.bytes, &mut self.at, &mut self.line);
        }
        self.at
    }

    /// ASCII: the element's line must end after its values (a value too many is an error at
    /// that line, not a shift of every element after it).
    fn end_element(&mut self, element: &Element) -> Result<(), String> {
        if self.encoding != Encoding::Ascii {
            return Ok(());
        }
        self.skip_blanks();
        match self.bytes.get(self.at) {
            None | Some(b'\n') => Ok(()),
            Some(_) => {
                let rest = &self.bytes[self.at..];
                let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
                let extra = String::from_utf8_lossy(&rest[..end]);
                Err(format!(
                    "the line has more values than the element's {} properties take: '{}'",
                    element.properties.len(),
                    extra.trim_end()
                ))
            }
        }
    }

    /// The next number of type `s`, as f64 (exact for every type but a huge 64-bit one, which
    /// PLY has not).
    fn number(&mut self, s: Scalar) -> Result<f64, String> {
        match self.encoding {
            Encoding::Ascii => self.ascii(s),
            Encoding::BinaryLittleEndian => self.binary(s, false),
            Encoding::BinaryBigEndian => self.binary(s, true),
        }
    }

    /// The next property's value: a number, or 0 for a list, which is read past.
    fn property(&mut self, kind: Kind) -> Result<f64, String> {
        match kind {
            Kind::Scalar(s) => self.number(s),
            Kind::List { count, item } => self.skip_list(count, item).map(|()| 0.0),
        }
    }

    /// A list's count: a non-negative integer.
    fn count(&mut self, s: Scalar) -> Result<usize, String> {
        let n = self.number(s)?;
        if n < 0.0 {
            return Err(format!("a list of {n} items"));
        }
        Ok(n as usize)
    }

    fn skip_list(&mut self, count: Scalar, item: Scalar) -> Result<(), String> {
        let n = self.count(count)?;
        if self.encoding != Encoding::Ascii {
            let end = n
                .checked_mul(item.size())
                .and_then(|b| b.checked_add(self.at))
                .filter(|&end| end <= self.bytes.len());
            self.at = end.ok_or_else(|| self.past_end())?;
            return Ok(());
        }
        for _ in 0..n {
            self.number(item)?;
        }
        Ok(())
    }

    fn past_end(&self) -> String {
        format!("runs past the end of the file ({} bytes)", self.bytes.len())
    }

    fn binary(&mut self, s: Scalar, big: bool) -> Result<f64, String> {
        let size = s.size();
        let Some(b) = self.bytes.get(self.at..self.at + size) else {
            return Err(self.past_end());
        };
        self.at += size;
        macro_rules! read {
            ($t:ty) => {{
                let a = b.try_into().expect("sized slice");
                if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        Ok(match s {
            Scalar::I8 => f64::from(b[0] as i8),
            Scalar::U8 => f64::from(b[0]),
            Scalar::I16 => f64::from(read!(i16)),
            Scalar::U16 => f64::from(read!(u16)),
            Scalar::I32 => f64::from(read!(i32)),
            Scalar::U32 => f64::from(read!(u32)),
            Scalar::F32 => f64::from(read!(f32)),
            Scalar::F64 => read!(f64),
        })
    }

    /// Passes the spaces and tabs before the line's end.
    fn skip_blanks(&mut self) {
        while self
            .bytes
            .get(self.at)
            .is_some_and(|&b| b != b'\n' && b.is_ascii_whitespace())
        {
            self.at += 1;
        }
    }

    /// The next whitespace-separated word, its number read as type `s` (a float type exactly
    /// as `str::parse` of that type reads it; an integer type in its range).
    fn ascii(&mut self, s: Scalar) -> Result<f64, String> {
        let bytes = self.bytes;
        // Within the element's line (`begin_element` passed the line breaks before it).
        self.skip_blanks();
        let start = self.at;
        while bytes.get(self.at).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.at += 1;
        }
        let word = &bytes[start..self.at];
        if word.is_empty() {
            return Err(if start < bytes.len() {
                "the line ends before the element does (too few values)".to_string()
            } else {
                "the file ends before the element does".to_string()
            });
        }
        let bad = || format!("'{}' is not a {}", String::from_utf8_lossy(word), s.name());
        match s {
            Scalar::F32 => fast_float2::parse::<f32, _>(word)
                .map(f64::from)
                .map_err(|_| bad()),
            Scalar::F64 => fast_float2::parse::<f64, _>(word).map_err(|_| bad()),
            _ => {
                let v: i64 = std::str::from_utf8(word)
                    .ok()
                    .and_then(|w| w.parse().ok())
                    .ok_or_else(bad)?;
                let (lo, hi) = match s {
                    Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
                    Scalar::U8 => (0, u8::MAX.into()),
                    Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
                    Scalar::U16 => (0, u16::MAX.into()),
                    Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
                    _ => (0, u32::MAX.into()),
                };
                if (lo..=hi).contains(&v) {
                    Ok(v as f64)
                } else {
                    Err(bad())
                }
            }
        }
    }
}
