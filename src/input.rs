//! Reading input files with a size cap, so that a huge or endless file (a 2 GB mistake, a
//! sparse file, `/dev/zero`) is refused at once with a message instead of being read into
//! memory. The caps are far above any real scene, OBJ or MTL (the 1M-triangle benchmark
//! sphere is an 86 MB OBJ) and well below what would exhaust a machine's memory.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// A scene file (TOML): a scene with 500 lights and 1000 objects is under 200 KB.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;
/// An OBJ file: about 12 million triangles in the usual `v`/`f` formatting. The mesh read
/// from it and the normal generation need several times the file's size in memory.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;
/// A material library.
pub const MAX_MTL_BYTES: u64 = 64 << 20;
/// A PLY, STL or glTF file (and each external glTF buffer): read whole, so the cap is what
/// one file may hold in memory; binary files hold about three times the triangles per byte
/// that OBJ text does (a binary STL of 1 GiB is 21 million triangles).
pub const MAX_MODEL_BYTES: u64 = 1 << 30;

/// A file read in chunks, refused as `read_limited` refuses it: a regular file's size is
/// checked at `open`, anything else (a pipe, a device) once it has given more than `limit`.
pub struct LimitedReader {
    file: std::io::Take<Box<dyn Read + Send>>,
    limit: u64,
    what: String,
    /// The file's size where it is a regular file (for the first buffer's capacity).
    pub size: Option<u64>,
    total: u64,
}

impl LimitedReader {
    pub fn open(path: &Path, limit: u64, what: &str) -> Result<LimitedReader, String> {
        let file = File::open(path).map_err(|e| e.to_string())?;
        let metadata = file.metadata().map_err(|e| e.to_string())?;
        if metadata.is_dir() {
            return Err("is a directory".to_string());
        }
        if metadata.is_file() && metadata.len() > limit {
            return Err(format!(
                "is {}, over gouraud's limit of {} for {what}",
                exact(metadata.len()),
                exact(limit)
            ));
        }
        Ok(LimitedReader {
            file: (Box::new(file) as Box<dyn Read + Send>).take(limit + 1),
            limit,
            what: what.to_string(),
            size: metadata.is_file().then_some(metadata.len()),
            total: 0,
        })
    }

    /// A stream of unknown size (standard input), refused once it has given more than
    /// `limit`.
    pub fn from_reader(reader: Box<dyn Read + Send>, limit: u64, what: &str) -> LimitedReader {
        LimitedReader {
            file: reader.take(limit + 1),
            limit,
            what: what.to_string(),
            size: None,
            total: 0,
        }
    }

    /// Appends up to `max` bytes to `buffer` (fewer only at the end of the file); Ok(0) at
    /// the end. Err: the message for the caller to put after the file's name.
    pub fn read_into(&mut self, buffer: &mut Vec<u8>, max: usize) -> Result<usize, String> {
        let start = buffer.len();
        (&mut self.file)
            .take(max as u64)
            .read_to_end(buffer)
            .map_err(|e| e.to_string())?;
        let n = buffer.len() - start;
        self.total += n as u64;
        if self.total > self.limit {
            return Err(format!(
                "holds more than {}, gouraud's limit for {}",
                exact(self.limit),
                self.what
            ));
        }
        Ok(n)
    }
}

/// The whole file, if it holds at most `limit` bytes. A regular file's size is checked before
/// anything is read; a pipe or device is read up to `limit + 1` bytes. Err: the message for
/// the caller to put after the file's name.
pub fn read_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, String> {
    let mut reader = LimitedReader::open(path, limit, what)?;
    let mut bytes = Vec::with_capacity(reader.size.unwrap_or(0) as usize);
    reader.read_into(&mut bytes, usize::MAX)?;
    Ok(bytes)
}

/// 1073741824 -> "1073741824 bytes (1 GiB)"; 12 -> "12 bytes".
fn exact(bytes: u64) -> String {
    if bytes < 1024 {
        format!("{bytes} bytes")
    } else {
        format!("{bytes} bytes ({})", human(bytes))
    }
}

/// 1073741824 -> "1 GiB", 1536 -> "1.5 KiB".
fn human(bytes: u64) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < units.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        let text = format!("{value:.1}");
        format!("{} {}", text.trim_end_matches(".0"), units[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(human(MAX_OBJ_BYTES), "1 GiB");
        assert_eq!(human(MAX_SCENE_BYTES), "16 MiB");
        assert_eq!(human(1536), "1.5 KiB");
        assert_eq!(human(12), "12 bytes");
        assert_eq!(human(2 << 30), "2 GiB");
    }

    #[test]
    fn a_device_without_end_is_cut_off_at_the_limit() {
        let started = std::time::Instant::now();
        let err = read_limited(Path::new("/dev/zero"), 1 << 20, "a test file").unwrap_err();
        assert_eq!(
            err,
            "holds more than 1048576 bytes (1 MiB), gouraud's limit for a test file"
        );
        assert!(started.elapsed().as_secs() < 5);
    }

    #[test]
    fn a_file_at_the_limit_is_read_whole() {
        let dir = std::env::temp_dir().join(format!("gouraud-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("exact");
        std::fs::write(&path, [7u8; 100]).unwrap();
        assert_eq!(read_limited(&path, 100, "x").unwrap(), vec![7u8; 100]);
        let err = read_limited(&path, 99, "x").unwrap_err();
        assert_eq!(err, "is 100 bytes, over gouraud's limit of 99 bytes for x");
        assert_eq!(read_limited(&dir, 100, "x").unwrap_err(), "is a directory");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
