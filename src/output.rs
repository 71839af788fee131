//! Files written atomically: a temporary file in the target's folder, flushed to disk and
//! renamed over the target only once complete, so a failed write never damages what is
//! already on disk. PNG frames, reports, plots and saved scenes all go through `write_atomic`.
//!
//! What the target is decides how (docs/reliability.md, "Outputs"): a regular file or a new
//! name is replaced by the rename; a symbolic link keeps its link and the file it points to
//! is replaced (the temporary in that file's folder); a character device or a FIFO
//! (`/dev/null`, a pipe) is opened and written into, never replaced; a folder, a block device
//! or a socket is refused. The temporary is `.gouraud-XXXXXXXX.tmp` (8 random letters and
//! digits: 21 bytes, whatever the target's name is); one left by a killed process is removed
//! by the next write into that folder once it is `STALE_AFTER` old.

use std::collections::BTreeSet;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use crate::Error;
use crate::render::RgbImage;
use image::RgbaImage;

/// The temporary's name: `TEMP_PREFIX`, `TEMP_RANDOM` letters and digits, `TEMP_SUFFIX`.
const TEMP_PREFIX: &str = ".gouraud-";
const TEMP_RANDOM: usize = 8;
const TEMP_SUFFIX: &str = ".tmp";

/// A temporary of ours not modified for this long is one a killed process left: a live writer
/// writes into it as it encodes and renames it as soon as it is synced.
pub const STALE_AFTER: Duration = Duration::from_secs(600);

/// Symbolic links followed from an output path at most (Linux's own limit).
const MAX_LINKS: usize = 40;

/// Encodes an RGB8 PNG to `writer` (fast compression: lossless, and ~15x cheaper than the
/// default level on 1080p frames; the Paeth filter on every row: on rendered frames 20-30%
/// faster than adaptive filtering and the files no larger, docs/performance.md).
pub fn encode_png<W: Write>(image: &RgbImage, writer: W) -> Result<(), image::ImageError> {
    image.write_with_encoder(png_encoder(writer))
}

/// Encodes an RGBA8 PNG (straight alpha) to `writer`, with `encode_png`'s settings.
pub fn encode_png_rgba<W: Write>(image: &RgbaImage, writer: W) -> Result<(), image::ImageError> {
    image.write_with_encoder(png_encoder(writer))
}

fn png_encoder<W: Write>(writer: W) -> PngEncoder<W> {
    PngEncoder::new_with_quality(writer, CompressionType::Fast, FilterType::Paeth)
}

/// Writes `image` as an RGBA PNG at `path`, atomically.
pub fn write_png_rgba(image: &RgbaImage, path: &Path) -> Result<(), Error> {
    write_atomic_with(path, |w| {
        encode_png_rgba(image, w).map_err(|e| e.to_string())
    })
}

/// Writes `image` as a PNG at `path`, atomically.
pub fn write_png(image: &RgbImage, path: &Path) -> Result<(), Error> {
    write_atomic_with(path, |w| encode_png(image, w).map_err(|e| e.to_string()))
}

/// Writes `bytes` to `path`, atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic_with(path, |w| w.write_all(bytes).map_err(|e| e.to_string()))
}

/// Writes each image as a PNG at its path, all or nothing: every file is written to its
/// temporary and synced before any is renamed, so a disk that fills (or any failure) on the
/// third leaves none of the new files and every previous one as it was.
pub fn write_pngs(images: &[(PathBuf, RgbImage)]) -> Result<(), Error> {
    let mut staged = Vec::with_capacity(images.len());
    for (path, image) in images {
        // On an error the files staged so far are dropped: their temporaries removed.
        staged.push(stage(path, &mut |w| {
            encode_png(image, w).map_err(|e| e.to_string())
        })?);
    }
    staged.into_iter().try_for_each(Staged::commit)
}

/// Writes what `fill` writes to `path`, atomically: into a temporary file beside the file
/// `path` names (tempfile's, removed on any failure), synced to disk, then renamed over it.
/// A character device or FIFO is written into instead. An error names `path`.
pub fn write_atomic_with(
    path: &Path,
    mut fill: impl FnMut(&mut dyn Write) -> Result<(), String>,
) -> Result<(), Error> {
    let fail = failure(path);
    match resolve(path).map_err(&fail)? {
        Target::Into(device) => {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(&device)
                .map_err(|e| fail(e.to_string()))?;
            let mut writer = BufWriter::new(file);
            fill(&mut writer).map_err(&fail)?;
            writer.flush().map_err(|e| fail(e.to_string()))
        }
        Target::Replace(target) => stage_replacing(path, &target, &mut fill)?.commit(),
    }
}

fn failure(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |message: String| Error::Output {
        path: path.display().to_string(),
        message,
    }
}

/// What a write does at a path, worked out before anything is written.
enum Target {
    /// A regular file, or no file yet: this path (through any symbolic links) is replaced.
    Replace(PathBuf),
    /// A character device or a FIFO: written into.
    Into(PathBuf),
}

/// Follows `path` through its symbolic links to what is written. Err: why it cannot be.
fn resolve(path: &Path) -> Result<Target, String> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        // Anything but a file that exists (no such file, a folder that is not one) is left
        // to creating the temporary, whose error says what is wrong.
        let Ok(metadata) = std::fs::symlink_metadata(&at) else {
            return Ok(Target::Replace(at));
        };
        let kind = metadata.file_type();
        if kind.is_symlink() {
            let link = std::fs::read_link(&at).map_err(|e| e.to_string())?;
            at = match at.parent() {
                Some(folder) if link.is_relative() => folder.join(link),
                _ => link,
            };
        } else if kind.is_dir() {
            return Err("is a directory".to_string());
        } else if kind.is_file() {
            return Ok(Target::Replace(at));
        } else if crate::input::takes_a_stream(&metadata) {
            // A device that takes a stream (a character device, a FIFO) is written into.
            return Ok(Target::Into(at));
        } else {
            return Err(format!(
                "is {}: gouraud writes into files, character devices and FIFOs",
                crate::input::special_kind(&metadata)
            ));
        }
    }
    Err("too many levels of symbolic links".to_string())
}

/// A file written and synced, not yet in place.
enum Staged {
    Temp {
        temp: tempfile::NamedTempFile,
        target: PathBuf,
        shown: PathBuf,
    },
    /// For a device or FIFO, the bytes, written into it on commit.
    Into {
        device: PathBuf,
        bytes: Vec<u8>,
        shown: PathBuf,
    },
}

impl Staged {
    fn commit(self) -> Result<(), Error> {
        match self {
            Staged::Temp {
                temp,
                target,
                shown,
            } => temp
                .persist(&target)
                .map(drop)
                .map_err(|e| failure(&shown)(e.error.to_string())),
            Staged::Into {
                device,
                bytes,
                shown,
            } => std::fs::OpenOptions::new()
                .write(true)
                .open(&device)
                .and_then(|mut f| f.write_all(&bytes))
                .map_err(|e| failure(&shown)(e.to_string())),
        }
    }
}

fn stage(
    path: &Path,
    fill: &mut dyn FnMut(&mut dyn Write) -> Result<(), String>,
) -> Result<Staged, Error> {
    match resolve(path).map_err(failure(path))? {
        Target::Into(device) => {
            let mut bytes = Vec::new();
            fill(&mut bytes).map_err(failure(path))?;
            Ok(Staged::Into {
                device,
                bytes,
                shown: path.to_path_buf(),
            })
        }
        Target::Replace(target) => stage_replacing(path, &target, fill),
    }
}

/// The temporary for `target` (`path` through its links), filled and synced.
fn stage_replacing(
    path: &Path,
    target: &Path,
    fill: &mut dyn FnMut(&mut dyn Write) -> Result<(), String>,
) -> Result<Staged, Error> {
    let fail = failure(path);
    let folder = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder
        .prefix(TEMP_PREFIX)
        .suffix(TEMP_SUFFIX)
        .rand_bytes(TEMP_RANDOM);
    // The file gets the mode a plain `File::create` would give it, not tempfile's private
    // 0600: a new file 0666 less the umask (which open applies), a replaced one its own.
    #[cfg(unix)]
    let existing = std::fs::metadata(target).ok().map(|m| m.permissions());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let temp = builder
        .tempfile_in(folder)
        .map_err(|e| fail(e.to_string()))?;
    remove_stale_temporaries(folder, &temp);
    #[cfg(unix)]
    if let Some(permissions) = existing {
        temp.as_file()
            .set_permissions(permissions)
            .map_err(|e| fail(e.to_string()))?;
    }
    let mut writer = BufWriter::new(temp);
    fill(&mut writer).map_err(&fail)?;
    let temp = writer
        .into_inner()
        .map_err(|e| fail(e.error().to_string()))?;
    temp.as_file().sync_all().map_err(|e| fail(e.to_string()))?;
    Ok(Staged::Temp {
        temp,
        target: target.to_path_buf(),
        shown: path.to_path_buf(),
    })
}

/// Whether `name` is one of our temporaries' names.
fn is_temporary_name(name: &str) -> bool {
    name.strip_prefix(TEMP_PREFIX)
        .and_then(|rest| rest.strip_suffix(TEMP_SUFFIX))
        .is_some_and(|r| r.len() == TEMP_RANDOM && r.bytes().all(|b| b.is_ascii_alphanumeric()))
}

/// Removes, once per folder and process, the temporaries of ours that a killed process left
/// in `folder`: named as ours, regular files, not modified for `STALE_AFTER`, and (on Unix)
/// owned by the user `ours` (the temporary just made) is owned by. Failures are ignored: this
/// only tidies.
fn remove_stale_temporaries(folder: &Path, ours: &tempfile::NamedTempFile) {
    static TIDIED: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());
    let mut tidied = TIDIED.lock().unwrap_or_else(|e| e.into_inner());
    if !tidied.insert(folder.to_path_buf()) {
        return;
    }
    drop(tidied);
    let Ok(own) = ours.as_file().metadata() else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        if !name.to_str().is_some_and(is_temporary_name) || entry.path() == ours.path() {
            continue;
        }
        let Ok(metadata) = entry.metadata() else {
            continue;
        };
        let age = metadata.modified().ok().and_then(|m| m.elapsed().ok());
        if metadata.is_file()
            && age.is_some_and(|a| a >= STALE_AFTER)
            && same_owner(&metadata, &own)
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(unix)]
fn same_owner(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    a.uid() == b.uid()
}

#[cfg(not(unix))]
fn same_owner(_: &std::fs::Metadata, _: &std::fs::Metadata) -> bool {
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_are_named_in_21_bytes_whatever_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let long = format!("{}.png", "n".repeat(251));
        assert_eq!(long.len(), 255);
        let mut names = Vec::new();
        let staged = stage(&dir.path().join(&long), &mut |w| {
            w.write_all(b"x").map_err(|e| e.to_string())
        })
        .unwrap();
        if let Staged::Temp { temp, .. } = &staged {
            names.push(
                temp.path()
                    .file_name()
                    .unwrap()
                    .to_str()
                    .unwrap()
                    .to_string(),
            );
        }
        assert_eq!(names.len(), 1);
        assert_eq!(names[0].len(), 21, "{names:?}");
        assert!(is_temporary_name(&names[0]), "{names:?}");
        staged.commit().unwrap();
        assert_eq!(std::fs::read(dir.path().join(&long)).unwrap(), b"x");
        assert!(!is_temporary_name(".gouraud-abc.tmp"));
        assert!(!is_temporary_name(".gouraud-abcdefgh.png"));
    }
}

// The umask is read from /proc, so these run on Linux.
#[cfg(all(test, target_os = "linux"))]
mod permission_tests {
    use std::os::unix::fs::PermissionsExt as _;

    use super::write_atomic;

    /// This process's umask, from /proc (Linux).
    fn umask() -> Option<u32> {
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = status.lines().find(|l| l.starts_with("Umask:"))?;
        u32::from_str_radix(line["Umask:".len()..].trim(), 8).ok()
    }

    fn mode(path: &std::path::Path) -> u32 {
        std::fs::metadata(path).unwrap().permissions().mode() & 0o777
    }

    #[test]
    fn a_new_file_has_the_modes_of_file_create_and_a_replaced_one_keeps_its_own() {
        let Some(umask) = umask() else {
            eprintln!("no Umask in /proc/self/status: skipped");
            return;
        };
        let dir = tempfile::tempdir().unwrap();
        let new = dir.path().join("new.png");
        write_atomic(&new, b"bytes").unwrap();
        let plain = dir.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        assert_eq!(mode(&new), 0o666 & !umask);
        assert_eq!(mode(&new), mode(&plain));

        let kept = dir.path().join("kept.png");
        std::fs::write(&kept, b"old").unwrap();
        std::fs::set_permissions(&kept, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&kept, b"new").unwrap();
        assert_eq!(mode(&kept), 0o640);
        assert_eq!(std::fs::read(&kept).unwrap(), b"new");
    }
}
