//! Files written atomically: a temporary file in the target's folder, flushed to disk and
//! renamed over the target only once complete, so a failed write never damages what is
//! already on disk. PNG frames, reports, plots and saved scenes all go through `write_atomic`.

use std::io::{BufWriter, Write};
use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use crate::Error;
use crate::render::RgbImage;
use image::RgbaImage;

/// Encodes an RGB8 PNG to `writer` (fast compression: lossless, and ~15x cheaper than the
/// default level on 1080p frames; the Paeth filter on every row: on rendered frames 20-30%
/// faster than adaptive filtering and the files no larger, docs/performance.md).
pub fn encode_png<W: Write>(image: &RgbImage, writer: W) -> Result<(), image::ImageError> {
    PngEncoder::new_with_quality(writer, CompressionType::Fast, FilterType::Paeth).write_image(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgb8,
    )
}

/// Encodes an RGBA8 PNG (straight alpha) to `writer`, with `encode_png`'s settings.
pub fn encode_png_rgba<W: Write>(image: &RgbaImage, writer: W) -> Result<(), image::ImageError> {
    PngEncoder::new_with_quality(writer, CompressionType::Fast, FilterType::Paeth).write_image(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )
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

/// Writes what `fill` writes to `path`, atomically: into a temporary file beside `path`
/// (tempfile's, removed on any failure), synced to disk, then renamed over `path`. An error
/// names `path`.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), String>,
) -> Result<(), Error> {
    let fail = |message: String| Error::Output {
        path: path.display().to_string(),
        message,
    };
    if path.is_dir() {
        return Err(fail("is a directory".to_string()));
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // The file gets the mode a plain `File::create` would give it, not tempfile's private
    // 0600: a new file 0666 less the umask (which open applies), a replaced one its own.
    #[cfg(unix)]
    let existing = std::fs::metadata(path).ok().map(|m| m.permissions());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let temp = builder
        .tempfile_in(folder)
        .map_err(|e| fail(e.to_string()))?;
    #[cfg(unix)]
    if let Some(permissions) = existing {
        temp.as_file()
            .set_permissions(permissions)
            .map_err(|e| fail(e.to_string()))?;
    }
    let mut writer = BufWriter::new(temp);
    fill(&mut writer).map_err(fail)?;
    let temp = writer
        .into_inner()
        .map_err(|e| fail(e.error().to_string()))?;
    temp.as_file().sync_all().map_err(|e| fail(e.to_string()))?;
    temp.persist(path).map_err(|e| fail(e.error.to_string()))?;
    Ok(())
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
