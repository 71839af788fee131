//! A parallel parser for the plain OBJ files that large meshes nearly always are: `v x y z`,
//! `vn`, `vt`, `f` with `v`, `v/vt`, `v//vn` or `v/vt/vn` corners (negative indices too),
//! `o`, `g`, `s` and comment lines. The file is read in chunks of `CHUNK_BYTES`, each cut
//! at line ends into one piece per core; each piece is parsed on its own thread, then the
//! pieces are joined in order. Only one chunk of the text is held at a time: the file's
//! bytes never sit in memory beside the mesh parsed from them.
//!
//! It gives exactly the mesh that the general path (`obj.rs`: its own checks, then tobj)
//! gives for such a file: the same positions in the same order (tobj's: each model's
//! vertices in the order its faces first use them), the same fanned triangles, the same
//! corner normals. Anything else (materials, polylines, `v` with w or colours, a number or
//! index that does not parse or is out of range, any byte outside printable ASCII on a line
//! that is not a comment) sends the whole file to the general path, which also writes the
//! error messages with their line numbers. `tests` checks the two agree.

use std::thread;

use super::RawMesh;
use crate::input::LimitedReader;
use crate::scene::Material;

/// "No index" for a corner's normal.
const NONE: u32 = u32::MAX;

/// Below this size the file is parsed on one thread: a thread costs more than it saves.
const PARALLEL_BYTES: usize = 1 << 20;

/// The text read and parsed at a time (plus the partial line carried over).
const CHUNK_BYTES: usize = 16 << 20;

/// Parses the file `reader` reads as a plain OBJ file. Ok(None): it is not one (the caller
/// reads it whole for the general path). Err: it could not be read, or is over its limit.
pub fn parse_file(reader: &mut LimitedReader) -> Result<Option<RawMesh>, String> {
    parse_chunks(reader, CHUNK_BYTES)
}

/// `parse_file` with chunks of `chunk` bytes.
fn parse_chunks(reader: &mut LimitedReader, chunk: usize) -> Result<Option<RawMesh>, String> {
    let threads = thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    let first = reader.size.map_or(chunk, |s| (s as usize).min(chunk));
    let mut buffer: Vec<u8> = Vec::with_capacity(first + 1);
    let mut pieces = Vec::new();
    loop {
        let at_end = reader.read_into(&mut buffer, chunk)? == 0;
        // Whole lines only, but for the file's last.
        let Some(cut) = (if at_end {
            Some(buffer.len())
        } else {
            buffer.iter().rposition(|&b| b == b'\n').map(|i| i + 1)
        }) else {
            continue;
        };
        match parse_text(&buffer[..cut], threads) {
            Some(parsed) => pieces.extend(parsed),
            None => return Ok(None),
        }
        buffer.drain(..cut);
        if at_end {
            break;
        }
    }
    Ok(join(pieces))
}

/// Parses `bytes` as a plain OBJ file, or gives them back for the general path (for input
/// that cannot be read twice: a pipe).
pub fn parse(bytes: Vec<u8>) -> Result<RawMesh, Vec<u8>> {
    let threads = thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    match parse_text(&bytes, threads).and_then(join) {
        Some(raw) => Ok(raw),
        None => Err(bytes),
    }
}

/// The pieces of `text` (whole lines), parsed on up to `threads` threads; None if any is not
/// plain.
fn parse_text(text: &[u8], threads: usize) -> Option<Vec<Piece>> {
    let threads = if text.len() < PARALLEL_BYTES {
        1
    } else {
        threads
    };
    let pieces = split_at_lines(text, threads);
    let parsed: Vec<Option<Piece>> = if pieces.len() == 1 {
        vec![parse_piece(pieces[0])]
    } else {
        thread::scope(|s| {
            let handles: Vec<_> = pieces
                .iter()
                .map(|&p| s.spawn(move || parse_piece(p)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().ok().flatten())
                .collect()
        })
    };
    parsed.into_iter().collect()
}

/// The mesh of all the pieces, in order; None if an index is out of range or no piece has a
/// face (the general path writes the error).
fn join(pieces: Vec<Piece>) -> Option<RawMesh> {
    if !indices_in_range(&pieces) || pieces.iter().all(|p| p.face_ends.is_empty()) {
        return None;
    }
    Some(assemble(pieces))
}

/// Up to `n` pieces of about equal size, each ending just after a '\n' (the last at the end).
fn split_at_lines(bytes: &[u8], n: usize) -> Vec<&[u8]> {
    let mut pieces = Vec::with_capacity(n);
    let mut start = 0;
    for k in 1..n {
        let target = (bytes.len() * k / n).max(start);
        let end = match bytes[target..].iter().position(|&b| b == b'\n') {
            Some(i) => target + i + 1,
            None => bytes.len(),
        };
        if end > start {
            pieces.push(&bytes[start..end]);
            start = end;
        }
    }
    pieces.push(&bytes[start..]);
    pieces
}

/// What one piece holds, with indices still relative where the file made them so.
#[derive(Default)]
struct Piece {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    texcoords: usize,
    /// Per face corner: the position and normal index, 0-based; a negative (relative) index is
    /// stored as count-in-this-piece + index and fixed up once the counts before are known.
    corners: Vec<[u32; 2]>,
    /// Corners whose position (0) or normal (1) index is relative: (corner, which, value).
    relative: Vec<(u32, u8, i64)>,
    /// The end (into `corners`) of each face.
    face_ends: Vec<u32>,
    /// Faces parsed before each `o` or `g` line of the piece.
    model_breaks: Vec<u32>,
    /// For the range check once the counts of the earlier pieces are known, per kind
    /// (v, vt, vn): the largest positive index minus the count defined so far in this piece
    /// (must be <= the count before the piece), and the smallest count-so-far + negative
    /// index (must be >= -the count before the piece).
    forward: [i64; 3],
    backward: [i64; 3],
}

/// A cursor over a piece of the text that yields the words of the current line (split at
/// spaces and tabs; a `\r` is a separator only just before the line end, as the general
/// path's `lines()` strips it there). Every byte of a word must be printable ASCII (what the
/// fast path accepts; the general path reads anything else): `plain` turns false at the
/// first that is not. One pass over the bytes, with no separate search for line ends.
struct Words<'a> {
    text: &'a [u8],
    at: usize,
    plain: bool,
}

impl<'a> Words<'a> {
    fn new(text: &'a [u8]) -> Words<'a> {
        Words {
            text,
            at: 0,
            plain: true,
        }
    }

    fn at_end(&self) -> bool {
        self.at >= self.text.len()
    }

    /// Moves past the spaces and tabs (and a `\r`, plain only just before the line end)
    /// before the next word or the line end.
    fn skip_separators(&mut self) {
        let b = self.text;
        while self.at < b.len() {
            match b[self.at] {
                b' ' | b'\t' => self.at += 1,
                b'\r' => {
                    self.plain &= matches!(b.get(self.at + 1), None | Some(b'\n'));
                    self.at += 1;
                }
                _ => break,
            }
        }
    }

    /// The next word as a number: read in place when it is a plain decimal (`decimal`), else
    /// through `float`. None at the line's end or if it does not parse.
    fn float(&mut self) -> Option<f32> {
        self.skip_separators();
        if let Some((value, end)) = decimal(self.text, self.at)
            && ends_word(self.text, end)
        {
            self.at = end;
            return Some(value);
        }
        float(self.next()?)
    }

    /// The next word of the current line; None at its end (the cursor stays on the `\n`).
    fn next(&mut self) -> Option<&'a [u8]> {
        let b = self.text;
        self.skip_separators();
        if self.at >= b.len() || b[self.at] == b'\n' {
            return None;
        }
        let start = self.at;
        while self.at < b.len() {
            let c = b[self.at];
            if c == b' ' || c == b'\t' || c == b'\n' || c == b'\r' {
                break;
            }
            self.plain &= (0x21..0x7f).contains(&c);
            self.at += 1;
        }
        Some(&b[start..self.at])
    }

    /// Moves past the current line's end, ignoring what is left on it.
    fn skip_line(&mut self) {
        let b = self.text;
        while self.at < b.len() && b[self.at] != b'\n' {
            self.at += 1;
        }
        self.at += 1;
    }

    /// The current line has no more words: move past its end. False if it has more.
    fn end_line(&mut self) -> bool {
        let done = self.next().is_none();
        self.at += 1;
        done
    }

    /// Reads the rest of the line's words (they must still be plain) and moves past its end.
    fn rest_of_line(&mut self) {
        while self.next().is_some() {}
        self.at += 1;
    }
}

/// Whether a word may end at `at`: the text's end or a separator.
fn ends_word(text: &[u8], at: usize) -> bool {
    matches!(text.get(at), None | Some(b' ' | b'\t' | b'\r' | b'\n'))
}

/// Powers of ten exact in f64.
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A number `[+-]digits[.digits][(e|E)[+-]digits]` at `text[start..]`, and where it ends,
/// when it can be read exactly here: at most 19 significant digits forming a mantissa below
/// 2^53, a decimal exponent within +-22, and a value in f32's normal range. Then the mantissa
/// and the power of ten are exact in f64 and one multiplication or division rounds correctly
/// (Clinger's fast path); rounding that f64 to f32 is the correct rounding of the decimal
/// unless the f64 falls exactly halfway between two f32 (then the decimal may lie on either
/// side), which is refused. Everything refused goes to the standard parser: the same value
/// either way, bit for bit (tested against it).
fn decimal(text: &[u8], start: usize) -> Option<(f32, usize)> {
    let mut i = start;
    let negative = match text.get(i) {
        Some(b'-') => {
            i += 1;
            true
        }
        Some(b'+') => {
            i += 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let mut significant = 0u32;
    let mut exponent: i32 = 0;
    let mut digits = 0u32;
    let mut fraction = false;
    while let Some(&c) = text.get(i) {
        if c.is_ascii_digit() {
            if mantissa != 0 || c != b'0' {
                significant += 1;
                // 19 digits stay below 2^64.
                if significant > 19 {
                    return None;
                }
            }
            mantissa = mantissa * 10 + (c - b'0') as u64;
            if fraction {
                exponent -= 1;
            }
            digits += 1;
        } else if c == b'.' && !fraction {
            fraction = true;
        } else {
            break;
        }
        i += 1;
    }
    if digits == 0 {
        return None;
    }
    if let Some(b'e' | b'E') = text.get(i) {
        i += 1;
        let sign = match text.get(i) {
            Some(b'-') => {
                i += 1;
                -1
            }
            Some(b'+') => {
                i += 1;
                1
            }
            _ => 1,
        };
        let mut e: i32 = 0;
        let mut e_digits = 0;
        while let Some(&c) = text.get(i).filter(|c| c.is_ascii_digit()) {
            e = e * 10 + (c - b'0') as i32;
            e_digits += 1;
            if e_digits > 4 {
                return None;
            }
            i += 1;
        }
        if e_digits == 0 {
            return None;
        }
        exponent += sign * e;
    }
    if mantissa == 0 {
        return Some((if negative { -0.0 } else { 0.0 }, i));
    }
    if mantissa >= 1 << 53 || !(-22..=22).contains(&exponent) {
        return None;
    }
    let m = mantissa as f64;
    let power = EXACT_POWERS_OF_TEN[exponent.unsigned_abs() as usize];
    let value = if exponent < 0 { m / power } else { m * power };
    // The 29 bits an f32 drops, exactly half: a tie the f64 rounding may have made.
    let halfway = value.to_bits() & ((1 << 29) - 1) == 1 << 28;
    if halfway || !(f32::MIN_POSITIVE as f64..=f32::MAX as f64).contains(&value) {
        return None;
    }
    let value = value as f32;
    Some((if negative { -value } else { value }, i))
}

/// A positive index (1 to 18 digits) at `text[start..]`, and where it ends.
fn positive_index(text: &[u8], start: usize) -> Option<(i64, usize)> {
    let mut i = start;
    let mut value: i64 = 0;
    while let Some(&c) = text.get(i).filter(|c| c.is_ascii_digit()) {
        if i - start == 18 {
            return None;
        }
        value = value * 10 + (c - b'0') as i64;
        i += 1;
    }
    (value > 0).then_some((value, i))
}

fn float(word: &[u8]) -> Option<f32> {
    if !word.is_ascii() {
        return None;
    }
    // SAFETY: ASCII (checked just above) is valid UTF-8.
    unsafe { std::str::from_utf8_unchecked(word) }.parse().ok()
}

/// An index as tobj reads it (isize::from_str: an optional sign, then digits).
fn integer(word: &[u8]) -> Option<i64> {
    let (negative, digits) = match word.first()? {
        b'-' => (true, &word[1..]),
        b'+' => (false, &word[1..]),
        _ => (false, word),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut value: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        value = value * 10 + (d - b'0') as i64;
    }
    Some(if negative { -value } else { value })
}

fn parse_piece(text: &[u8]) -> Option<Piece> {
    let mut p = Piece {
        forward: [i64::MIN; 3],
        backward: [i64::MAX; 3],
        ..Piece::default()
    };
    let mut w = Words::new(text);
    while !w.at_end() {
        let plain_so_far = w.plain;
        let Some(key) = w.next() else {
            // Blank, or spaces and tabs only.
            w.at += 1;
            continue;
        };
        if key[0] == b'#' {
            // A comment may hold any text.
            w.plain = plain_so_far;
            w.skip_line();
            continue;
        }
        match key {
            b"v" => {
                let xyz = [w.float()?, w.float()?, w.float()?];
                if !w.end_line() || !xyz.iter().all(|c| c.is_finite()) {
                    return None;
                }
                p.positions.push(xyz);
            }
            b"vn" => {
                p.normals.push([w.float()?, w.float()?, w.float()?]);
                w.rest_of_line();
            }
            b"vt" => {
                w.float()?;
                w.float()?;
                w.rest_of_line();
                p.texcoords += 1;
            }
            b"f" => {
                if !plain_face(&mut p, &mut w) {
                    face(&mut p, &mut w)?;
                }
                w.at += 1;
            }
            b"o" | b"g" => {
                p.model_breaks.push(p.face_ends.len() as u32);
                w.rest_of_line();
            }
            b"s" => w.rest_of_line(),
            _ => return None,
        }
        if !w.plain {
            return None;
        }
    }
    if !w.plain {
        return None;
    }
    Some(p)
}

/// Most faces: up to `PLAIN_CORNERS` corners `v`, `v//vn`, `v/vt/vn` or `v/vt` with positive
/// indices, read in place. Anything else (or a face that `face` would refuse) leaves the
/// piece and the cursor as they were and returns false, for `face` to read.
fn plain_face(p: &mut Piece, w: &mut Words) -> bool {
    const PLAIN_CORNERS: usize = 8;
    let (start_at, start_plain) = (w.at, w.plain);
    let mut corners = [[0i64; 3]; PLAIN_CORNERS];
    let mut n = 0;
    let text = w.text;
    let read =
        |w: &mut Words, corners: &mut [[i64; 3]; PLAIN_CORNERS], n: &mut usize| -> Option<()> {
            loop {
                w.skip_separators();
                if matches!(text.get(w.at), None | Some(b'\n')) {
                    return Some(());
                }
                if *n == PLAIN_CORNERS {
                    return None;
                }
                let (v, mut i) = positive_index(text, w.at)?;
                let (mut vt, mut vn) = (0, 0);
                if text.get(i) == Some(&b'/') {
                    i += 1;
                    if text.get(i) == Some(&b'/') {
                        (vn, i) = positive_index(text, i + 1)?;
                    } else {
                        (vt, i) = positive_index(text, i)?;
                        if text.get(i) == Some(&b'/') {
                            (vn, i) = positive_index(text, i + 1)?;
                        }
                    }
                }
                if !ends_word(text, i) {
                    return None;
                }
                corners[*n] = [v, vt, vn];
                *n += 1;
                w.at = i;
            }
        };
    let counts = [p.positions.len(), p.texcoords, p.normals.len()].map(|c| c as i64);
    let indices_fit = |c: &[i64; 3]| c.iter().all(|&x| x - 1 <= u32::MAX as i64);
    if read(w, &mut corners, &mut n).is_none() || n < 3 || !corners[..n].iter().all(indices_fit) {
        w.at = start_at;
        w.plain = start_plain;
        return false;
    }
    for c in &corners[..n] {
        for (which, &x) in c.iter().enumerate() {
            if x > 0 {
                p.forward[which] = p.forward[which].max(x - counts[which]);
            }
        }
        p.corners.push([
            (c[0] - 1) as u32,
            if c[2] > 0 { (c[2] - 1) as u32 } else { NONE },
        ]);
    }
    p.face_ends.push(p.corners.len() as u32);
    true
}

fn face(p: &mut Piece, words: &mut Words) -> Option<()> {
    let start = p.corners.len();
    while let Some(word) = words.next() {
        let mut parts = word.split(|&b| b == b'/');
        let v = parts.next()?;
        let vt = parts.next().filter(|s| !s.is_empty());
        let vn = parts.next().filter(|s| !s.is_empty());
        if parts.next().is_some() || v.is_empty() {
            return None;
        }
        let corner = p.corners.len() as u32;
        let counts = [p.positions.len(), p.texcoords, p.normals.len()];
        let mut resolve = |which: usize, word: &[u8]| -> Option<u32> {
            let x = integer(word)?;
            let here = counts[which] as i64;
            if x > 0 {
                p.forward[which] = p.forward[which].max(x - here);
                u32::try_from(x - 1).ok()
            } else if x < 0 {
                let local = here + x;
                p.backward[which] = p.backward[which].min(local);
                if which != 1 {
                    p.relative.push((corner, (which / 2) as u8, local));
                }
                Some(0)
            } else {
                None
            }
        };
        let position = resolve(0, v)?;
        if let Some(vt) = vt {
            resolve(1, vt)?;
        }
        let normal = match vn {
            Some(vn) => resolve(2, vn)?,
            None => NONE,
        };
        p.corners.push([position, normal]);
    }
    if p.corners.len() - start < 3 {
        return None;
    }
    p.face_ends.push(p.corners.len() as u32);
    Some(())
}

/// Every index names an element defined before it (counting the earlier pieces), and the
/// relative ones are resolved.
fn indices_in_range(pieces: &[Piece]) -> bool {
    let mut before = [0i64; 3];
    for p in pieces {
        let outside = (0..3).any(|k| p.forward[k] > before[k] || p.backward[k] < -before[k]);
        if outside {
            return false;
        }
        before[0] += p.positions.len() as i64;
        before[1] += p.texcoords as i64;
        before[2] += p.normals.len() as i64;
    }
    before[0] <= u32::MAX as i64 && before[2] < u32::MAX as i64
}

fn assemble(mut pieces: Vec<Piece>) -> RawMesh {
    // Absolute indices everywhere: add the counts of the earlier pieces.
    let mut before = [0u32; 2];
    for p in &mut pieces {
        for (corner, which, local) in std::mem::take(&mut p.relative) {
            let offset = before[which as usize] as i64;
            p.corners[corner as usize][which as usize] = (offset + local) as u32;
        }
        before[0] += p.positions.len() as u32;
        before[1] += p.normals.len() as u32;
    }
    let positions: Vec<[f32; 3]> = pieces
        .iter()
        .flat_map(|p| p.positions.iter().copied())
        .collect();
    let normals: Vec<[f32; 3]> = pieces
        .iter()
        .flat_map(|p| p.normals.iter().copied())
        .collect();

    let triangle_count: usize = pieces
        .iter()
        .map(|p| {
            let mut start = 0;
            p.face_ends
                .iter()
                .map(|&e| {
                    let n = (e - start) as usize;
                    start = e;
                    n - 2
                })
                .sum::<usize>()
        })
        .sum();
    let mut raw = RawMesh {
        positions: Vec::new(),
        triangles: Vec::with_capacity(triangle_count),
        corner_normals: None,
        triangle_materials: vec![0; triangle_count],
        materials: vec![Material::default()],
        ..RawMesh::default()
    };
    let mut corner_normals: Vec<[f32; 3]> = Vec::with_capacity(3 * triangle_count);
    // tobj gives each model its own vertex list, in the order its faces first use them.
    let mut local = vec![u32::MAX; positions.len()];
    let mut touched: Vec<u32> = Vec::new();
    let mut faces_in_model = 0usize;
    let normal_of = |i: u32| -> [f32; 3] {
        match normals.get(i as usize) {
            Some(&n) if n.iter().all(|c| c.is_finite()) && n != [0.0; 3] => n,
            _ => [f32::NAN; 3],
        }
    };
    for p in &pieces {
        let mut breaks = p.model_breaks.iter().peekable();
        let mut start = 0usize;
        for (f, &end) in p.face_ends.iter().enumerate() {
            // An `o` or `g` line before this face ends the model, if it has faces.
            while breaks.next_if(|&&b| b as usize <= f).is_some() {
                if faces_in_model > 0 {
                    faces_in_model = 0;
                    for v in touched.drain(..) {
                        local[v as usize] = u32::MAX;
                    }
                }
            }
            let face = &p.corners[start..end as usize];
            start = end as usize;
            faces_in_model += 1;
            let mut id = |v: u32| -> u32 {
                let slot = &mut local[v as usize];
                if *slot == u32::MAX {
                    *slot = raw.positions.len() as u32;
                    raw.positions.push(positions[v as usize]);
                    touched.push(v);
                }
                *slot
            };
            let first = id(face[0][0]);
            let mut previous = id(face[1][0]);
            for k in 2..face.len() {
                let current = id(face[k][0]);
                raw.triangles.push([first, previous, current]);
                previous = current;
                for c in [face[0], face[k - 1], face[k]] {
                    corner_normals.push(if c[1] == NONE {
                        [f32::NAN; 3]
                    } else {
                        normal_of(c[1])
                    });
                }
            }
        }
    }
    raw.corner_normals = corner_normals
        .iter()
        .any(|n| !n[0].is_nan())
        .then_some(corner_normals);
    raw
}

#[cfg(test)]
mod tests {
    use std::fmt::Write as _;
    use std::path::Path;

    use super::*;
    use crate::mesh::obj::load_obj_bytes;

    /// The fast path takes `text` and gives what the general path gives.
    #[track_caller]
    fn same(text: &str) {
        let general = load_obj_bytes(Path::new("test.obj"), text.as_bytes())
            .unwrap_or_else(|e| panic!("general path: {e}"));
        match parse(text.as_bytes().to_vec()) {
            Ok(fast) => {
                // NaN != NaN: compare the corner normals by bits.
                assert_same_mesh(&fast, &general, text);
            }
            Err(_) => panic!("the fast path refused:\n{text}"),
        }
    }

    /// The two paths' meshes are the same (the corner normals by bits: NaN != NaN).
    #[track_caller]
    fn assert_same_mesh(fast: &RawMesh, general: &RawMesh, what: &str) {
        let bits = |r: &RawMesh| {
            r.corner_normals
                .as_ref()
                .map(|n| n.iter().map(|c| c.map(f32::to_bits)).collect::<Vec<_>>())
        };
        assert_eq!(fast.positions, general.positions, "{what}");
        assert_eq!(fast.triangles, general.triangles, "{what}");
        assert_eq!(
            fast.triangle_materials, general.triangle_materials,
            "{what}"
        );
        assert_eq!(fast.materials, general.materials, "{what}");
        assert_eq!(bits(fast), bits(general), "{what}");
    }

    /// The fast path hands `text` to the general path.
    #[track_caller]
    fn refused(text: &str) {
        assert!(parse(text.as_bytes().to_vec()).is_err(), "{text}");
    }

    #[test]
    fn plain_files_give_the_general_paths_mesh() {
        same("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        // Unused and out-of-order vertices: tobj keeps them in first-use order.
        same("v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 5 3 4\nf 2 3 4\n");
        // A quad and a pentagon, fanned from their first corner.
        same("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\nf 1 2 3 4\nf 1 2 3 4 5\n");
        // Normals (one zero, one missing on a corner), texture coordinates, relative indices.
        same(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\nvn 0 0 0\n\
             f 1/1/1 2/2/1 3//2\nf -3//-2 -1 4/-1/1\n",
        );
        // Models (o, g) that share vertices: each gets its own copy, in its own order.
        same(
            "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\ng b\ns 1\nf 4 3 2\nf 3 2 1\n\
             o c\no d\nf 2 4 3\n",
        );
        // Comments (non-ASCII in them), CRLF, blank lines, tabs, a missing final newline.
        same("# caf\u{e9}\r\n#x\u{e9}\n\n   \nv\t0 0 0\r\nv 1 0 0\nv 0  1 0\n\tf 1 2 3\r\nf 3 2 1");
        // Exponents, signs, a normal with no file normal used.
        same("v 1e-3 +2.5 -0\nv 1E2 0 0\nv 0 1 0\nvn 1 0 0\nf 1 2 3\n");
    }

    #[test]
    fn anything_else_goes_to_the_general_path() {
        for text in [
            "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n",
            "v 0 0 0 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 x\n",
            "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n",
            "v 0 0 0\nv 1 0 0\nv 0 \u{a0}1 0\nf 1 2 3\n",
            "v 0 0 0\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\r3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\x0b\n",
        ] {
            refused(text);
        }
    }

    /// `decimal` gives the standard parser's f32, bit for bit, wherever it accepts a number.
    #[test]
    fn in_place_decimals_equal_the_standard_parser() {
        let accepted = std::cell::Cell::new(0usize);
        let check = |text: &str| {
            let std = text.parse::<f32>().ok();
            // Refused or stopped early: the word goes to the standard parser.
            if let Some((value, end)) = decimal(text.as_bytes(), 0)
                && end == text.len()
            {
                assert_eq!(Some(value.to_bits()), std.map(f32::to_bits), "{text}");
                accepted.set(accepted.get() + 1);
            }
        };
        for text in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.000",
            "1",
            "-1",
            "00012",
            "1.",
            ".5",
            "-.5",
            "+.5e-3",
            "1e5",
            "1E+5",
            "1e-5",
            "2.5e0",
            "0.00314158749",
            "0.999995065",
            "-3.94773136e-05",
            "3.4028235e38",
            "3.4028236e38",
            "1e38",
            "1.17549435e-38",
            "1e-38",
            "1e-45",
            "16777217",
            "16777219",
            "9007199254740993",
            "1234567890123456789",
            "12345678901234567890",
            "0.1",
            "0.2",
            "0.3",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            // f32 ties between neighbours: 2^24 + 1 and (2^24 + 1) * 2^k.
            "33554434",
            "33554435",
            "0.50000002980232238769531",
            "1.00000005960464477539",
        ] {
            check(text);
        }
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..200_000 {
            let r = next();
            let digits = 1 + (r % 19) as usize;
            let mantissa = next() % 10u64.pow(digits as u32);
            let mut text = format!("{mantissa:0digits$}");
            let point = (next() % (digits as u64 + 1)) as usize;
            if point < digits {
                text.insert(point, '.');
            }
            if r & (1 << 40) != 0 {
                text.insert(0, '-');
            }
            if r & (1 << 41) != 0 {
                let e = (next() % 61) as i32 - 30;
                text.push_str(&format!("e{e}"));
            }
            check(&text);
        }
        // The in-place path takes most of them (not all: long mantissas, far exponents).
        assert!(accepted.get() > 100_000, "{}", accepted.get());
        for typical in ["0.00314158749", "-3.94773136e-05", "0.999995065", "-0", "1"] {
            assert!(decimal(typical.as_bytes(), 0).is_some(), "{typical}");
        }
        // Midpoints between neighbouring f32, written exactly and a hair to either side.
        for _ in 0..20_000 {
            let bits = (next() % 0x7f00_0000) as u32 + 0x0080_0000;
            let a = f32::from_bits(bits) as f64;
            let b = f32::from_bits(bits + 1) as f64;
            let mid = (a + b) / 2.0;
            for v in [mid, mid * (1.0 + 1e-16), mid * (1.0 - 1e-16)] {
                check(&format!("{v:e}"));
                check(&format!("{v}"));
            }
        }
    }

    /// Mutated plain files (bytes changed, inserted, removed, lines doubled): whenever the
    /// fast path takes one, the general path takes it too and gives the same mesh.
    #[test]
    fn mutated_files_the_fast_path_takes_give_the_general_paths_mesh() {
        let seeds = [
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0.6 0 0.8\nf 1//1 2//1 3//2\nf 4//2 3//1 2//1\n",
            "v 0.5 -1.25e-3 3\nv 1E2 +0.0 -0\nv .5 5. 7\nvt 0 1\nf 1/1 2/1 3/1\ng x\nf -1 -2 -3\n",
            "o a\nv 1 2 3\nv 4 5 6\nv 7 8 10\nv 1 1 1\ns off\nf 1 2 3 4\n# done\n",
        ];
        let alphabet = b"0123456789.-+eE/ \t\r\n#vfntgos x\x00\xc3\xa9";
        let mut state = 0x2545f4914f6cdd1du64;
        let mut next = |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        let (mut taken, mut compared) = (0, 0);
        for round in 0..30_000 {
            let mut text = seeds[round % seeds.len()].as_bytes().to_vec();
            for _ in 0..1 + next(3) {
                let at = next(text.len());
                match next(4) {
                    0 => text[at] = alphabet[next(alphabet.len())],
                    1 => text.insert(at, alphabet[next(alphabet.len())]),
                    2 => {
                        text.remove(at);
                    }
                    _ => {
                        let start = text[..at]
                            .iter()
                            .rposition(|&b| b == b'\n')
                            .map_or(0, |i| i + 1);
                        let end = text[at..]
                            .iter()
                            .position(|&b| b == b'\n')
                            .map_or(text.len(), |i| at + i + 1);
                        let line = text[start..end].to_vec();
                        text.splice(end..end, line);
                    }
                }
                if text.is_empty() {
                    text.push(b'\n');
                }
            }
            let general = load_obj_bytes(Path::new("m.obj"), &text);
            if let Ok(fast) = parse(text.clone()) {
                taken += 1;
                let general = general.unwrap_or_else(|e| {
                    panic!(
                        "fast took what general refuses ({e}):\n{}",
                        String::from_utf8_lossy(&text)
                    )
                });
                assert_same_mesh(&fast, &general, &String::from_utf8_lossy(&text));
                compared += 1;
            }
        }
        // The mutations leave many files plain: the comparison is not empty.
        assert!(taken > 3_000 && compared == taken, "{taken} taken");
    }

    /// Faces read in place and faces read by `face` give the same mesh.
    #[test]
    fn plain_and_general_faces_agree() {
        same(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf 1/1 2/1 3/1\nf 4//1 3//1 2//1\n",
        );
        // Nine corners: more than the in-place path holds.
        same(
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 1 0\nv -1 0 0\nv -1 -1 0\nv 0 -1 0\nv 1 -1 0\nf 1 2 3 4 5 6 7 8 9\n",
        );
        // Mixed relative and absolute, a trailing slash, CR before the line end.
        same("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 -2 3/\r\nf 3 2 1//\n");
        refused("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 4\n");
        refused("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n");
        refused("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n");
    }

    /// A large file cut into pieces: relative indices and models across piece boundaries.
    #[test]
    fn pieces_join_into_the_general_paths_mesh() {
        same(&large_text());
    }

    /// Read from a file in chunks of any size (a line cut by a chunk's end, lines longer
    /// than a chunk, no final newline, a comment last): the general path's mesh.
    #[test]
    fn chunks_of_any_size_give_the_general_paths_mesh() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.obj");
        let large = large_text();
        let small = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 4 3 2";
        for (text, chunks) in [
            (large.as_str(), &[PARALLEL_BYTES / 3, 4096, 1 << 30][..]),
            (small, &[1, 2, 5, 7, 100][..]),
            (&format!("{small}\n# the end"), &[3, 64][..]),
        ] {
            std::fs::write(&path, text).unwrap();
            let general = load_obj_bytes(&path, text.as_bytes()).unwrap();
            for &chunk in chunks {
                let mut reader = LimitedReader::open(&path, 1 << 30, "a test").unwrap();
                let fast = parse_chunks(&mut reader, chunk)
                    .unwrap()
                    .unwrap_or_else(|| panic!("refused in chunks of {chunk}"));
                assert_same_mesh(&fast, &general, &format!("chunks of {chunk}"));
            }
        }
        // Not plain in a later chunk: refused, for the general path.
        std::fs::write(&path, format!("{small}\nusemtl m\n")).unwrap();
        let mut reader = LimitedReader::open(&path, 1 << 30, "a test").unwrap();
        assert!(parse_chunks(&mut reader, 8).unwrap().is_none());
    }

    fn large_text() -> String {
        let mut text = String::new();
        let (rows, cols) = (120, 200);
        let mut state = 12345u64;
        let mut noise = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            (state >> 40) as f64 / (1u64 << 24) as f64
        };
        for r in 0..rows {
            for c in 0..cols {
                let (x, y) = (c as f64 / 7.0, r as f64 / 5.0);
                writeln!(text, "v {x} {y} {:.7}", noise()).unwrap();
                writeln!(text, "vn {:.6} {:.6} 1", noise() - 0.5, noise() - 0.5).unwrap();
            }
        }
        let at = |r: usize, c: usize| r * cols + c + 1;
        for r in 0..rows - 1 {
            if r % 17 == 0 {
                writeln!(text, "g band{r}").unwrap();
            }
            for c in 0..cols - 1 {
                let (a, b, d) = (at(r, c), at(r, c + 1), at(r + 1, c));
                if (r + c) % 3 == 0 {
                    // Relative indices, counted back from the last vertex.
                    let n = (rows * cols) as i64;
                    let rel = |i: usize| i as i64 - n - 1;
                    writeln!(
                        text,
                        "f {}//{} {} {}//{}",
                        rel(a),
                        rel(a),
                        rel(b),
                        rel(d),
                        rel(d)
                    )
                    .unwrap();
                } else {
                    writeln!(text, "f {a}//{a} {b}//{b} {d}//{d} {}", at(r + 1, c + 1)).unwrap();
                }
            }
        }
        assert!(text.len() > 2 * PARALLEL_BYTES);
        text
    }
}
