//! PNG output, written atomically: a temporary file in the target's folder, renamed over the
//! target only once complete, so a failed render never damages what is already on disk.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use crate::Error;
use crate::render::RgbImage;

/// Encodes an RGB8 PNG to `writer` (fast compression: lossless, and ~15x cheaper than the
/// default level on 1080p frames; the Paeth filter on every row: on rendered frames 20-30%
/// faster than adaptive filtering and the files no larger, docs/performance.md).
pub fn encode_png<W: Write>(image: &RgbImage, writer: W) -> Result<(), image::ImageError> {
    PngEncoder::new_with_quality(writer, CompressionType::Fast, FilterType::Paeth).write_image(
        &image.pixels,
        image.width,
        image.height,
        image::ExtendedColorType::Rgb8,
    )
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Writes `image` as a PNG at `path`, atomically.
pub fn write_png(image: &RgbImage, path: &Path) -> Result<(), Error> {
    let fail = |message: String| Error::Output {
        path: path.display().to_string(),
        message,
    };
    if path.is_dir() {
        return Err(fail("is a directory".to_string()));
    }
    let tmp = temp_path(path);
    let result = (|| -> Result<(), String> {
        let file = std::fs::File::create(&tmp).map_err(|e| e.to_string())?;
        let mut writer = BufWriter::new(file);
        encode_png(image, &mut writer).map_err(|e| e.to_string())?;
        let file = writer.into_inner().map_err(|e| e.to_string())?;
        file.sync_all().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, path).map_err(|e| e.to_string())
    })();
    if let Err(message) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(message));
    }
    Ok(())
}
