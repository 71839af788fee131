//! Reading input files with a size cap, so that a huge or endless file (a 2 GB mistake, a
//! sparse file, `/dev/zero`) is refused at once with a message instead of being read into
//! memory. The caps are far above any real scene, OBJ or MTL (the 1M-triangle benchmark
//! sphere is an 86 MB OBJ) and well below what would exhaust a machine's memory.

use std::fs::File;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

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
    /// A model file or a file a model names: only a regular file, checked before it is opened
    /// (`require_regular`).
    pub fn open_file(path: &Path, limit: u64, what: &str) -> Result<LimitedReader, String> {
        require_regular(path)?;
        LimitedReader::open(path, limit, what)
    }

    /// Any file, a pipe or a device too (a scene file may come from a pipe).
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
            size: metadata.is_file().then_some(metadata.len()),
            ..LimitedReader::from_reader(Box::new(file), limit, what)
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

/// `read_limited` of a regular file only (`require_regular`): models and the files they name.
pub fn read_file_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, String> {
    require_regular(path)?;
    read_limited(path, limit, what)
}

/// Refuses, by what it is and before it is opened (opening a FIFO waits for a writer), a path
/// that is not a regular file: a device (`/dev/zero` would give 1 GiB of zeros to the cap), a
/// FIFO, a socket or a folder. Symbolic links are followed. Err: the message for the caller to
/// put after the file's name.
pub fn require_regular(path: &Path) -> Result<(), String> {
    let metadata = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if metadata.is_file() {
        return Ok(());
    }
    if metadata.is_dir() {
        return Err("is a directory".to_string());
    }
    Err(format!(
        "is {}, not a regular file (models and the files they name are read from files only)",
        special_kind(&metadata)
    ))
}

/// Whether a file that is not regular takes a stream written into it (a character device or
/// a FIFO), for the writer (`output`).
#[cfg(unix)]
pub(crate) fn takes_a_stream(metadata: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::FileTypeExt as _;
    metadata.file_type().is_char_device() || metadata.file_type().is_fifo()
}

#[cfg(not(unix))]
pub(crate) fn takes_a_stream(_: &std::fs::Metadata) -> bool {
    false
}

#[cfg(unix)]
pub(crate) fn special_kind(metadata: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let kind = metadata.file_type();
    if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else if kind.is_fifo() {
        "a FIFO (named pipe)"
    } else {
        "a socket"
    }
}

#[cfg(not(unix))]
pub(crate) fn special_kind(_: &std::fs::Metadata) -> &'static str {
    "a device"
}

/// Where the files a model names (glTF buffers, OBJ `mtllib`) may be.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum References {
    /// In the model's folder and below, and nowhere else (the default): a model from
    /// elsewhere cannot make gouraud read `/etc/passwd` or `/dev/zero`.
    #[default]
    Confined,
    /// Anywhere (`--allow-outside`, `allow_outside = true`).
    Anywhere,
}

/// The file that `written` (a path as a model file names it: relative to the model's folder,
/// or absolute) is, if `references` lets the model name it. Confined, it must stay in the
/// model's folder and below: no absolute path outside it, no `..` above it, and no symbolic
/// link out of it (checked where the file exists). Err: the message for the caller, after
/// the reference.
pub fn resolve_reference(
    model: &Path,
    written: &Path,
    references: References,
) -> Result<PathBuf, String> {
    let base = model.parent().unwrap_or(Path::new(""));
    // Joined to the folder as written (a model in the current folder names `x.bin`, not
    // `./x.bin`); checked against "." there.
    let path = base.join(written);
    let folder = if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    };
    if references == References::Anywhere {
        return Ok(path);
    }
    let outside = |how: &str| {
        format!(
            "is outside the model's folder ({}){how}: a model may name files in its own \
             folder and below; --allow-outside (or allow_outside = true in the scene) lets it \
             name others",
            folder.display()
        )
    };
    if !written.is_absolute() {
        let mut depth = 0usize;
        for component in written.components() {
            match component {
                Component::Normal(_) => depth += 1,
                Component::CurDir => {}
                Component::ParentDir => {
                    depth = depth.checked_sub(1).ok_or_else(|| outside(""))?;
                }
                Component::RootDir | Component::Prefix(_) => return Err(outside("")),
            }
        }
    }
    // Where it really is, through any link; a file that is not there is for the reader to
    // report.
    if let (Ok(real_folder), Ok(real)) =
        (std::fs::canonicalize(folder), std::fs::canonicalize(&path))
        && !real.starts_with(&real_folder)
    {
        let how = if written.is_absolute() {
            String::new()
        } else {
            format!(" (it leads to {})", real.display())
        };
        return Err(outside(&how));
    }
    if written.is_absolute() && std::fs::canonicalize(&path).is_err() {
        // Not there: an absolute path is inside only where it can be shown to be.
        let real_folder = std::fs::canonicalize(folder).unwrap_or_else(|_| folder.to_path_buf());
        if !path.starts_with(&real_folder) && !path.starts_with(folder) {
            return Err(outside(""));
        }
    }
    Ok(path)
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
    // The largest unit that is at most `bytes`: each is 2^10 of the one before.
    let unit = (bytes.checked_ilog2().unwrap_or(0) as usize / 10).min(units.len() - 1);
    let value = bytes as f64 / (1u64 << (10 * unit)) as f64;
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
    fn references_stay_in_the_models_folder_unless_allowed() {
        let dir = tempfile::tempdir().unwrap();
        let model = dir.path().join("models/m.gltf");
        std::fs::create_dir(dir.path().join("models")).unwrap();
        let resolve = |written: &str, r| resolve_reference(&model, Path::new(written), r);
        let confined = References::Confined;
        for inside in [
            "a.bin",
            "./a.bin",
            "sub/a.bin",
            "sub/../a.bin",
            "sub/./b/../../a.bin",
        ] {
            assert_eq!(
                resolve(inside, confined).unwrap(),
                dir.path().join("models").join(inside),
                "{inside}"
            );
        }
        let absolute_inside = dir.path().join("models/a.bin").display().to_string();
        assert!(resolve(&absolute_inside, confined).is_ok());
        for outside in [
            "../a.bin",
            "sub/../../a.bin",
            "/etc/passwd",
            "/dev/zero",
            "..",
        ] {
            let err = resolve(outside, confined).unwrap_err();
            assert!(
                err.starts_with("is outside the model's folder"),
                "{outside}: {err}"
            );
            assert!(resolve(outside, References::Anywhere).is_ok(), "{outside}");
        }
        // A model in the current folder names its files as written.
        assert_eq!(
            resolve_reference(Path::new("m.obj"), Path::new("m.mtl"), confined).unwrap(),
            Path::new("m.mtl")
        );
    }

    #[test]
    fn only_regular_files_are_models() {
        assert_eq!(
            require_regular(Path::new("/")).unwrap_err(),
            "is a directory"
        );
        #[cfg(unix)]
        assert!(
            require_regular(Path::new("/dev/null"))
                .unwrap_err()
                .starts_with("is a character device, not a regular file")
        );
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
