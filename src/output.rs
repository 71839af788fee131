//! Files written atomically: a temporary file in the target's folder, flushed to disk and
//! renamed over the target only once complete, so a failed write never damages what is
//! already on disk. PNG frames, reports, plots and saved scenes all go through `write_atomic`.

use std::io::{BufWriter, Write};
use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use crate::Error;
use crate::render::RgbImage;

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
    let temp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(folder)
        .map_err(|e| fail(e.to_string()))?;
    let mut writer = BufWriter::new(temp);
    fill(&mut writer).map_err(fail)?;
    let temp = writer
        .into_inner()
        .map_err(|e| fail(e.error().to_string()))?;
    temp.as_file().sync_all().map_err(|e| fail(e.to_string()))?;
    temp.persist(path).map_err(|e| fail(e.error.to_string()))?;
    Ok(())
}
