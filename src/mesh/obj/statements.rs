//! What each OBJ statement means, and the message it gets when it is wrong: the reader's one
//! set of rules. A piece of the file (whole statements) is read on its own, so that pieces can
//! be read in parallel; what depends on the pieces before (the counts that indices are
//! checked against and relative indices count back from) is settled when they are joined.
//!
//! - `v x y z`, `v x y z w` (the position divided by w, in f32), `v x y z r g b` (a vertex
//!   colour); the position must be finite, w non-zero, the colour finite.
//! - `vt u v`, `vn x y z`: the numbers they need, more are ignored. A `vn` that is zero or not
//!   finite is no error: the corners naming it get a generated normal.
//! - `f` with 3 or more corners `v`, `v/vt`, `v//vn` or `v/vt/vn`; indices from 1, or
//!   negative counting back from the last element defined so far; fanned from its first corner.
//! - `l` (polylines): indices checked as in `f`, then ignored (not surfaces).
//! - `o`, `g`: a new model; `usemtl NAME`: a material (and a new model if it changes);
//!   `mtllib NAME`: a material library, read once the OBJ is read; `s N` / `s off`: a smoothing
//!   group.
//! - Anything else (`p`, `vp`, curves, surfaces, unknown words) is ignored.

use super::cursor::Cursor;
use super::number::index;

/// "No normal" for a corner.
pub(super) const NONE: u32 = u32::MAX;

/// Something that happens between faces.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Event {
    /// `o` or `g`.
    NewModel,
    /// `usemtl`, with its line (in the piece until joined, then in the file).
    Material { name: String, line: u32 },
    /// `mtllib`, with its line (in the piece until joined, then in the file).
    Library { name: String, line: u32 },
    /// `s`: 0 for `off`.
    Smoothing(u32),
}

/// One piece of the file, read.
#[derive(Debug, Default)]
pub(super) struct Piece {
    pub positions: Vec<[f32; 3]>,
    /// Empty, or one per position once a vertex has a colour (`[NAN; 3]` for those without).
    pub colors: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub texcoords: u32,
    /// Per face corner: the position and normal index (`NONE`: no normal), 0-based; a relative
    /// one holds 0 until the piece is joined.
    pub corners: Vec<[u32; 2]>,
    /// The relative indices of `corners`: (corner, 0 for the position or 1 for the normal,
    /// count-in-this-piece + index).
    pub relative: Vec<(u32, u8, i64)>,
    /// The end (into `corners`) of each face.
    pub face_ends: Vec<u32>,
    /// With the number of this piece's faces before each.
    pub events: Vec<(u32, Event)>,
    /// Per kind (v, vt, vn), for the range check once the counts before the piece are known:
    /// the largest positive index minus the count defined so far in the piece (must be <= the
    /// count before), and the smallest count-so-far + negative index (must be >= -the count
    /// before).
    pub forward: [i64; 3],
    pub backward: [i64; 3],
    /// The piece's line breaks.
    pub newlines: u32,
    /// The first error: the 0-based line in the piece, and the message.
    pub error: Option<(u32, String)>,
    /// Where its first NUL byte is, if it has one: an OBJ file is text, and a NUL is the
    /// first sign of a binary file or a device read as one.
    pub nul: Option<usize>,
}

/// Reads a piece. `before`: the counts of v, vt and vn defined before it, when known; then
/// every index is checked as it is read and the first error is the file's first, whatever
/// kind it is. Without them, index ranges are left to `in_range`.
pub(super) fn read_piece(text: &[u8], before: Option<[i64; 3]>) -> Piece {
    let mut p = Piece {
        forward: [i64::MIN; 3],
        backward: [i64::MAX; 3],
        nul: text.iter().position(|&b| b == 0),
        ..Piece::default()
    };
    let mut c = Cursor::new(text);
    while let Some(keyword) = c.next_statement() {
        let line = c.newlines;
        let result = match keyword {
            b"v" => vertex(&mut p, &mut c),
            b"vt" => floats::<2>(&mut c)
                .map(|_| p.texcoords += 1)
                .map_err(|e| format!("vt needs {e}")),
            b"vn" => floats::<3>(&mut c)
                .map(|n| p.normals.push(n))
                .map_err(|e| format!("vn needs {e}")),
            b"f" => face(&mut p, &mut c, before, false),
            b"l" => face(&mut p, &mut c, before, true),
            b"o" | b"g" => event(&mut p, Event::NewModel),
            b"usemtl" => match c.name() {
                name if name.is_empty() => Err("usemtl needs a material name".to_string()),
                name => event(&mut p, Event::Material { name, line }),
            },
            b"mtllib" => match c.name() {
                name if name.is_empty() => Err("mtllib needs a file name".to_string()),
                name => event(&mut p, Event::Library { name, line }),
            },
            b"s" => {
                smoothing_group(&mut c).and_then(|group| event(&mut p, Event::Smoothing(group)))
            }
            _ => Ok(()),
        };
        if let Err(message) = result {
            p.error = Some((line, message));
            return p;
        }
        c.end_statement();
    }
    p.newlines = c.newlines;
    p
}

/// `event` after the faces read so far.
fn event(p: &mut Piece, event: Event) -> Result<(), String> {
    p.events.push((p.face_ends.len() as u32, event));
    Ok(())
}

/// Whether every index of `p` names an element defined before it, given the counts (v, vt,
/// vn) defined before the piece.
pub(super) fn in_range(p: &Piece, before: [i64; 3]) -> bool {
    (0..3).all(|k| p.forward[k] <= before[k] && p.backward[k] >= -before[k])
}

/// The next N numbers. Err: what is missing ("3 numbers, found 1", "3 numbers; 'x' is not
/// a number").
fn floats<const N: usize>(c: &mut Cursor) -> Result<[f32; N], String> {
    let mut out = [0.0; N];
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = c.float().map_err(|word| match word {
            None => format!("{N} numbers, found {i}"),
            Some(word) => format!("{N} numbers; '{}' is not a number", lossy(word)),
        })?;
    }
    Ok(out)
}

fn lossy(word: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(word)
}

/// `v x y z`, `v x y z w` or `v x y z r g b`.
fn vertex(p: &mut Piece, c: &mut Cursor) -> Result<(), String> {
    let xyz = floats::<3>(c).map_err(|e| format!("v needs {e}"))?;
    let mut rest: [&[u8]; 3] = [&[]; 3];
    let mut extra = 0;
    while let Some(word) = c.word() {
        if let Some(slot) = rest.get_mut(extra) {
            *slot = word;
        }
        extra += 1;
    }
    let (w, color) = match extra {
        0 => (1.0, None),
        1 => match number(rest[0]) {
            Some(w) if w != 0.0 => (w, None),
            _ => return Err(format!("v has a bad weight w '{}'", lossy(rest[0]))),
        },
        3 => (1.0, Some(vertex_color(&rest)?)),
        _ => {
            return Err(format!(
                "v has {} numbers; it takes x y z, x y z w or x y z r g b",
                3 + extra
            ));
        }
    };
    let position = if extra == 1 { xyz.map(|x| x / w) } else { xyz };
    if !position.iter().all(|x| x.is_finite()) {
        return Err(format!("vertex position {xyz:?} / {w} is not finite"));
    }
    match color {
        Some(rgb) => {
            p.colors.resize(p.positions.len(), [f32::NAN; 3]);
            p.colors.push(rgb);
        }
        None if !p.colors.is_empty() => p.colors.push([f32::NAN; 3]),
        None => {}
    }
    p.positions.push(position);
    Ok(())
}

fn vertex_color(words: &[&[u8]; 3]) -> Result<[f32; 3], String> {
    let mut rgb = [0.0; 3];
    for (slot, word) in rgb.iter_mut().zip(words) {
        *slot = number(word).ok_or_else(|| {
            format!(
                "v colour needs 3 numbers; '{}' is not a number",
                lossy(word)
            )
        })?;
    }
    if !rgb.iter().all(|x| x.is_finite()) {
        Err(format!("v colour {rgb:?} is not finite"))
    } else if !rgb.iter().all(|&x| (0.0..=MAX_COLOR).contains(&x)) {
        // As kd and ka, under the same bound as an MTL's colours.
        Err(format!("v colour {rgb:?} must be in 0..={MAX_COLOR:e}"))
    } else {
        Ok(rgb)
    }
}

const MAX_COLOR: f32 = crate::appearance::MAX_LIGHTING_VALUE as f32;

/// A word that is a number, whole.
fn number(word: &[u8]) -> Option<f32> {
    super::number::float_prefix(word)
        .filter(|&(_, length)| length == word.len())
        .map(|(value, _)| value)
}

/// `s N` or `s off` (`s 0`: off, too).
fn smoothing_group(c: &mut Cursor) -> Result<u32, String> {
    let needs = "s needs a smoothing group number or 'off'";
    match c.word() {
        None => Err(needs.to_string()),
        Some(b"off") => Ok(0),
        Some(word) => std::str::from_utf8(word)
            .ok()
            .filter(|w| w.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|w| w.parse().ok())
            .ok_or_else(|| format!("{needs}, not '{}'", lossy(word))),
    }
}

/// A face's (or, with `polyline`, a polyline's) corners.
fn face(
    p: &mut Piece,
    c: &mut Cursor,
    before: Option<[i64; 3]>,
    polyline: bool,
) -> Result<(), String> {
    let mut count = 0;
    loop {
        if let Some(indices) = c.plain_corner() {
            add_corner(p, indices, before, !polyline)?;
        } else if let Some(word) = c.word() {
            corner(p, word, before, !polyline)?;
        } else {
            break;
        }
        count += 1;
    }
    if !polyline {
        if count < 3 {
            return Err(format!("face has {count} vertices; at least 3 needed"));
        }
        p.face_ends.push(p.corners.len() as u32);
    }
    Ok(())
}

/// What each part of a corner (`v`, `vt`, `vn`) is called in messages.
const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];

/// A corner as written, `v`, `v/vt`, `v//vn` or `v/vt/vn`: read and checked part by part, so
/// that its first fault is the one reported.
fn corner(p: &mut Piece, word: &[u8], before: Option<[i64; 3]>, keep: bool) -> Result<(), String> {
    let parts = parts(word)?;
    let mut indices = [0; 3];
    for (kind, part) in parts.into_iter().enumerate() {
        let Some(part) = part else { continue };
        let i = index(part)
            .ok_or_else(|| format!("{} index '{}' is not an integer", KINDS[kind], lossy(part)))?;
        if i == 0 {
            return Err(format!("{} index 0: OBJ indices start at 1", KINDS[kind]));
        }
        if let Some(before) = before {
            check_range(kind, i, before[kind] + defined_here(p)[kind])?;
        }
        indices[kind] = i;
    }
    // Checked above, part by part.
    add_corner(p, indices, None, keep)
}

/// A corner's indices (v, vt, vn; 0: none), checked; with `keep`, its position and normal
/// index are added to the piece's corners.
fn add_corner(
    p: &mut Piece,
    indices: [i64; 3],
    before: Option<[i64; 3]>,
    keep: bool,
) -> Result<(), String> {
    let this = p.corners.len() as u32;
    let here = defined_here(p);
    let mut corner = [0, NONE];
    for kind in 0..3 {
        let i = indices[kind];
        if i == 0 {
            continue;
        }
        if let Some(before) = before {
            check_range(kind, i, before[kind] + here[kind])?;
        }
        let index = if i > 0 {
            p.forward[kind] = p.forward[kind].max(i - here[kind]);
            // Out of u32 range only if out of range: then the file is refused.
            (i - 1) as u32
        } else {
            // Relative: count-in-this-piece + i until the piece is joined.
            let local = here[kind] + i;
            p.backward[kind] = p.backward[kind].min(local);
            if keep && kind != 1 {
                p.relative.push((this, (kind / 2) as u8, local));
            }
            0
        };
        // Texture coordinates are checked, not kept: v in corner[0], vn in corner[1].
        if kind != 1 {
            corner[kind / 2] = index;
        }
    }
    if keep {
        p.corners.push(corner);
    }
    Ok(())
}

/// The parts of a corner (`v/vt/vn`, empty ones None), with the message for a word that is not
/// a face vertex.
fn parts(word: &[u8]) -> Result<[Option<&[u8]>; 3], String> {
    let mut split = word.split(|&b| b == b'/');
    let mut parts = [None; 3];
    for slot in &mut parts {
        *slot = split.next().filter(|part| !part.is_empty());
    }
    if split.next().is_some() {
        return Err(format!("'{}' is not a face vertex (v/vt/vn)", lossy(word)));
    }
    if parts[0].is_none() {
        return Err(format!(
            "face vertex '{}' has no position index",
            lossy(word)
        ));
    }
    Ok(parts)
}

/// How many of each element (v, vt, vn) the piece has defined so far.
fn defined_here(p: &Piece) -> [i64; 3] {
    [
        p.positions.len() as i64,
        i64::from(p.texcoords),
        p.normals.len() as i64,
    ]
}

/// Index `i` of `kind` must name one of the `defined` elements defined so far.
fn check_range(kind: usize, i: i64, defined: i64) -> Result<(), String> {
    // i > 0 names the i-th defined so far, i < 0 the |i|-th from the last: either way |i|.
    if i.unsigned_abs() > defined as u64 {
        return Err(format!(
            "{} index {i} out of range ({defined} defined so far)",
            KINDS[kind]
        ));
    }
    Ok(())
}
