//! The OBJ reader: one set of rules (`statements`) for every file, a regular file or a pipe.
//!
//! The file is read in chunks of `CHUNK_BYTES`, each cut where a statement ends into one piece
//! per core; the pieces are read in parallel (numbers in place), then checked and joined in
//! order. Only one chunk of the text is held at a time: the file's bytes never sit in memory
//! beside the mesh read from them. A piece that has an error, or an index that the pieces
//! before it do not define, is read again with their counts known, which finds the file's
//! first error with its line. Material libraries are read once the whole OBJ has been read
//! (through tobj, `mtl`).

mod assemble;
mod cursor;
mod mtl;
mod number;
mod statements;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_errors;
#[cfg(test)]
mod tests_generated;

use std::path::Path;

use rayon::prelude::*;

use self::statements::{Event, Piece, in_range, read_piece};
use super::{MeshError, RawMesh};
use crate::input::{LimitedReader, MAX_OBJ_BYTES, References};

/// How the file is cut for reading.
#[derive(Clone, Copy, Debug)]
struct Cuts {
    /// The text read at a time (plus the part of a statement carried over).
    chunk: usize,
    /// Pieces per chunk.
    threads: usize,
    /// Below this size a chunk is one piece: a thread costs more than it saves.
    parallel_bytes: usize,
}

impl Cuts {
    fn for_this_machine() -> Cuts {
        Cuts {
            chunk: 16 << 20,
            threads: rayon::current_num_threads().min(16),
            parallel_bytes: 1 << 20,
        }
    }
}

/// Loads every model and material group of an OBJ file into one mesh, with the materials of
/// its MTL files (relative to the OBJ's folder).
#[cfg(test)]
pub fn load_obj(path: &Path) -> Result<RawMesh, MeshError> {
    load_obj_with(path, References::Confined)
}

/// `load_obj`, its libraries confined to the OBJ's folder or not.
pub fn load_obj_with(path: &Path, references: References) -> Result<RawMesh, MeshError> {
    load_cut(path, Cuts::for_this_machine(), references)
}

#[cfg(test)]
fn load_with(path: &Path, cuts: Cuts) -> Result<RawMesh, MeshError> {
    load_cut(path, cuts, References::Confined)
}

fn load_cut(path: &Path, cuts: Cuts, references: References) -> Result<RawMesh, MeshError> {
    let reader = LimitedReader::open_file(path, MAX_OBJ_BYTES, "an OBJ file")
        .map_err(MeshError::io(path))?;
    read_from(reader, path, cuts, references)
}

/// An OBJ read from a stream (standard input), named `name` in messages; its material
/// libraries are looked for beside `name` (the current folder for a bare name), and must be
/// there or below.
pub fn load_obj_from(
    reader: Box<dyn std::io::Read + Send>,
    name: &Path,
) -> Result<RawMesh, MeshError> {
    let reader = LimitedReader::from_reader(reader, MAX_OBJ_BYTES, "an OBJ file");
    read_from(reader, name, Cuts::for_this_machine(), References::Confined)
}

fn read_from(
    mut reader: LimitedReader,
    path: &Path,
    cuts: Cuts,
    references: References,
) -> Result<RawMesh, MeshError> {
    let pieces = crate::trace::timed("obj: read", || read_pieces(&mut reader, path, cuts))?;
    crate::trace::timed("obj: assemble", || {
        assemble::assemble(path, pieces, references)
    })
}

/// What the pieces joined so far define.
#[derive(Default)]
struct Joined {
    /// v, vt, vn.
    counts: [i64; 3],
    /// Line breaks.
    lines: u32,
    /// Bytes of the file before the next piece.
    bytes: u64,
}

/// Every piece of the file, read, checked and with absolute indices.
fn read_pieces(
    reader: &mut LimitedReader,
    path: &Path,
    cuts: Cuts,
) -> Result<Vec<Piece>, MeshError> {
    let chunk = cuts.chunk;
    let first = reader.size.map_or(chunk, |s| (s as usize).min(chunk));
    let mut buffer: Vec<u8> = Vec::with_capacity(first + 1);
    let mut pieces = Vec::new();
    let mut joined = Joined::default();
    let mut first_read = true;
    loop {
        let at_end = reader
            .read_into(&mut buffer, chunk)
            .map_err(MeshError::io(path))?
            == 0;
        // A UTF-8 byte-order mark (some Windows editors write one) is not part of the first
        // statement.
        if std::mem::take(&mut first_read) && buffer.starts_with(b"\xEF\xBB\xBF") {
            buffer.drain(..3);
            joined.bytes = 3;
        }
        // Whole statements only, but for the file's last.
        let cut = if at_end {
            buffer.len()
        } else {
            match cursor::last_statement_boundary(&buffer) {
                Some(cut) => cut,
                None => continue,
            }
        };
        let text = &buffer[..cut];
        let n = if cut < cuts.parallel_bytes {
            1
        } else {
            cuts.threads
        };
        let texts = split_at_statements(text, n);
        let mut read: Vec<Piece> = texts.par_iter().map(|t| read_piece(t, None)).collect();
        for (p, text) in read.iter_mut().zip(&texts) {
            join(p, text, &mut joined).map_err(|(line, message)| {
                MeshError::invalid(path, Some(line as usize), message)
            })?;
        }
        pieces.extend(read);
        buffer.drain(..cut);
        if at_end {
            return Ok(pieces);
        }
    }
}

/// Up to `n` pieces of about equal size, each of whole statements.
fn split_at_statements(text: &[u8], n: usize) -> Vec<&[u8]> {
    let mut pieces = Vec::with_capacity(n);
    let mut start = 0;
    for k in 1..n {
        let target = (text.len() * k / n).max(start);
        let end = cursor::statement_boundary_after(text, target).unwrap_or(text.len());
        if end > start {
            pieces.push(&text[start..end]);
            start = end;
        }
    }
    pieces.push(&text[start..]);
    pieces
}

/// Checks piece `p` (read from `text`) against what the pieces before it define, and makes its
/// indices absolute. Err: the file's first error (its line, its message), if it is in this
/// piece.
fn join(p: &mut Piece, text: &[u8], joined: &mut Joined) -> Result<(), (u32, String)> {
    if let Some(at) = p.nul {
        // The NUL, unless an error of an earlier line comes first.
        let newlines = text[..at].iter().filter(|&&b| b == b'\n').count() as u32;
        let line = joined.lines + newlines + 1;
        let again = read_piece(text, Some(joined.counts));
        if let Some((earlier, message)) = again.error
            && joined.lines + earlier + 1 < line
        {
            return Err((joined.lines + earlier + 1, message));
        }
        let at = joined.bytes + at as u64;
        return Err((
            line,
            format!("a NUL byte (byte {at} of the file): an OBJ file is text"),
        ));
    }
    if p.error.is_some() || !in_range(p, joined.counts) {
        let again = read_piece(text, Some(joined.counts));
        let (line, message) = again.error.unwrap_or_else(|| {
            (
                0,
                "internal error: an index out of range that a second reading did not find".into(),
            )
        });
        return Err((joined.lines + line + 1, message));
    }
    let before = [joined.counts[0], joined.counts[2]];
    for (corner, which, local) in std::mem::take(&mut p.relative) {
        p.corners[corner as usize][which as usize] = (before[which as usize] + local) as u32;
    }
    for (_, event) in &mut p.events {
        if let Event::Library { line, .. } | Event::Material { line, .. } = event {
            *line += joined.lines + 1;
        }
    }
    joined.counts[0] += p.positions.len() as i64;
    joined.counts[1] += i64::from(p.texcoords);
    joined.counts[2] += p.normals.len() as i64;
    joined.lines += p.newlines;
    joined.bytes += text.len() as u64;
    Ok(())
}
