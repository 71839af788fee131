//! `gouraud assemble 'frames/%04d.png' -o turntable.png|turntable.gif`: numbered frames, as
//! `render --turntable` writes them, into one animation.
//!
//! Every frame is checked before anything is written: the numbering has no gap (the first
//! missing file is named), all frames are PNGs of one size and one 8-bit colour type. The
//! animation is then written atomically, decoding one frame at a time (a turntable of 1080p
//! frames is never held in memory whole).
//! - `.png`: an animated PNG, lossless: each frame's pixels exactly as in its file, in the
//!   frames' own colour type.
//! - `.gif`: 256 colours, one palette for the whole animation (NeuQuant, trained on pixels of
//!   every frame), so that a colour does not shift from frame to frame; no dithering, which
//!   would crawl as the object turns.

mod gif_out;

use std::fs::File;
use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};

use super::turntable::Pattern;
use super::{Failure, bad_input};

#[derive(clap::Args)]
pub struct AssembleArgs {
    /// The frames: a path with one frame number, %d or %0Nd (e.g. 'frames/%04d.png'), in the
    /// file name.
    pattern: String,
    /// The animation, by its extension: NAME.png (animated PNG, lossless) or NAME.gif (256
    /// colours). Written atomically.
    #[arg(short, long)]
    output: PathBuf,
    /// Expect exactly frames 0 to N-1, as `render --turntable N` numbers them (without it: the
    /// lowest to the highest number found, with no gap).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    frames: Option<u32>,
    /// Frames per second [default: 25]. A GIF counts in hundredths of a second, so 30 fps
    /// plays as 33.3; it cannot go faster than 50.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1000))]
    fps: Option<u16>,
    /// Milliseconds each frame is shown, instead of --fps.
    #[arg(long, value_name = "MS", conflicts_with = "fps",
          value_parser = clap::value_parser!(u16).range(1..))]
    delay: Option<u16>,
}

/// How long each frame is shown: numerator / denominator seconds (APNG's own form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delay {
    pub num: u16,
    pub den: u16,
}

impl Delay {
    fn from_args(fps: Option<u16>, delay_ms: Option<u16>) -> Delay {
        match (fps, delay_ms) {
            (_, Some(ms)) => Delay { num: ms, den: 1000 },
            (Some(fps), None) => Delay { num: 1, den: fps },
            (None, None) => Delay { num: 1, den: 25 },
        }
    }

    fn seconds(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

/// The frames' common header.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameKind {
    pub width: u32,
    pub height: u32,
    pub color: png::ColorType,
}

pub fn run(args: AssembleArgs) -> Result<(), Failure> {
    let (gif, format_name) = match args
        .output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("png") | Some("apng") => (false, "animated PNG"),
        Some("gif") => (true, "GIF"),
        _ => {
            return Err(bad_input(format!(
                "-o {}: the animation's name must end in .png (animated PNG) or .gif",
                args.output.display()
            )));
        }
    };
    let pattern = Pattern::parse(&args.pattern).map_err(bad_input)?;
    if let Some(frame) = args.output.to_str().and_then(|o| pattern.frame_of(o)) {
        return Err(bad_input(format!(
            "-o {}: is frame {frame} of '{}'; write the animation elsewhere",
            args.output.display(),
            args.pattern
        )));
    }
    let frames = find_frames(&pattern, args.frames.map(|n| n as usize)).map_err(bad_input)?;
    let kind = check_frames(&frames).map_err(bad_input)?;
    let delay = Delay::from_args(args.fps, args.delay);

    // A frame that cannot be decoded is bad input, not a failure to write: the encoders say
    // which through this.
    let mut bad_frame: Option<String> = None;
    let (written, fps) = if gif {
        let centis = gif_out::centiseconds(delay).map_err(bad_input)?;
        let palette = gif_out::palette(&frames, kind).map_err(bad_input)?;
        let written = gouraud::output::write_atomic_with(&args.output, |w| {
            gif_out::write(w, &frames, kind, centis, &palette, &mut bad_frame)
        });
        (written, 100.0 / centis as f64)
    } else {
        let written = gouraud::output::write_atomic_with(&args.output, |w| {
            write_apng(w, &frames, kind, delay, &mut bad_frame)
        });
        (written, 1.0 / delay.seconds())
    };
    if let Some(message) = bad_frame {
        return Err(bad_input(message));
    }
    written?;
    let bytes = std::fs::metadata(&args.output).map_or(0, |m| m.len());
    eprintln!(
        "gouraud: {} frames {}x{} ('{}', {} to {}) -> {} ({}, {:.2} fps, {:.1} KiB)",
        frames.len(),
        kind.width,
        kind.height,
        args.pattern,
        frames[0].0,
        frames[frames.len() - 1].0,
        args.output.display(),
        format_name,
        fps,
        bytes as f64 / 1024.0
    );
    Ok(())
}

/// The frames the pattern names, in order: with `expected`, exactly 0 to expected-1;
/// otherwise the lowest to the highest number found. Refuses a gap, naming the first missing
/// file.
pub fn find_frames(
    pattern: &Pattern,
    expected: Option<usize>,
) -> Result<Vec<(usize, PathBuf)>, String> {
    let text = &pattern.text;
    let (first, second) = (pattern.path(0), pattern.path(1));
    if first.parent() != second.parent() {
        return Err(format!(
            "frames '{text}': the frame number must be in the file name, not a folder's"
        ));
    }
    // The path up to the file name, as the pattern writes it.
    let (first_text, file) = (first.to_string_lossy(), first.file_name());
    let Some(stem) = file.and_then(|file| first_text.strip_suffix(&*file.to_string_lossy())) else {
        return Err(format!("frames '{text}': names no file"));
    };
    let folder = match first.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let shown = folder.display();
    let entries = std::fs::read_dir(&folder)
        .map_err(|e| format!("frames '{text}': cannot read {shown}: {e}"))?;
    let mut found: Vec<(usize, PathBuf)> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("frames '{text}': reading {shown}: {e}"))?;
        let Ok(name) = entry.file_name().into_string() else {
            continue;
        };
        let candidate = format!("{stem}{name}");
        if let Some(frame) = pattern.frame_of(&candidate) {
            found.push((frame, PathBuf::from(candidate)));
        }
    }
    found.sort();
    if found.is_empty() {
        return Err(format!("frames '{text}': no file in {shown} matches it"));
    }
    let (low, high) = expected.map_or((found[0].0, found[found.len() - 1].0), |n| (0, n - 1));
    let beyond = found.iter().filter(|(f, _)| *f > high).count();
    found.retain(|(f, _)| *f <= high);
    for (k, want) in (low..=high).enumerate() {
        if found.get(k).map(|(f, _)| *f) != Some(want) {
            let present = found.len();
            return Err(format!(
                "frames '{text}': {} is missing ({present} of the {} frames {low} to {high} are \
                 there)",
                pattern.path(want).display(),
                high - low + 1
            ));
        }
    }
    if beyond > 0 {
        eprintln!(
            "gouraud: assemble: leaving out {beyond} file(s) numbered beyond frame {high} \
             (--frames {})",
            high + 1
        );
    }
    Ok(found)
}

/// Opens a frame for decoding, palette and low bit depths expanded to 8 bits per sample.
fn open_frame(path: &Path) -> Result<png::Reader<BufReader<File>>, String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    // Room for the largest frame gouraud renders (16384 x 16384, RGBA).
    let limits = png::Limits { bytes: 1 << 31 };
    let mut decoder = png::Decoder::new_with_limits(BufReader::new(file), limits);
    decoder.set_transformations(png::Transformations::EXPAND);
    decoder
        .read_info()
        .map_err(|e| format!("{}: not a readable PNG: {e}", path.display()))
}

/// `640x480 RGB`.
impl std::fmt::Display for FrameKind {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let color = match self.color {
            png::ColorType::Grayscale => "grey",
            png::ColorType::GrayscaleAlpha => "grey with alpha",
            png::ColorType::Rgb => "RGB",
            png::ColorType::Rgba => "RGBA",
            png::ColorType::Indexed => "indexed",
        };
        write!(f, "{}x{} {color}", self.width, self.height)
    }
}

/// Reads every frame's header: one size, one 8-bit colour type.
pub fn check_frames(frames: &[(usize, PathBuf)]) -> Result<FrameKind, String> {
    let mut kind: Option<(FrameKind, &Path)> = None;
    for (_, path) in frames {
        let reader = open_frame(path)?;
        let (color, depth) = reader.output_color_type();
        if depth != png::BitDepth::Eight {
            return Err(format!(
                "{}: {}-bit samples; frames must have 8 (as gouraud writes them)",
                path.display(),
                depth as u8
            ));
        }
        let (width, height) = reader.info().size();
        let this = FrameKind {
            width,
            height,
            color,
        };
        let (first, first_path) = *kind.get_or_insert((this, path));
        if first != this {
            return Err(format!(
                "frames differ: {} is {first}, {} is {this}",
                first_path.display(),
                path.display()
            ));
        }
    }
    Ok(kind.ok_or("no frames")?.0)
}

/// Decodes `path`'s pixels into `buf` (sized here), checking it is still of `kind`.
pub fn decode_frame(path: &Path, kind: FrameKind, buf: &mut Vec<u8>) -> Result<(), String> {
    let mut reader = open_frame(path)?;
    let (width, height) = reader.info().size();
    if (width, height, reader.output_color_type().0) != (kind.width, kind.height, kind.color) {
        return Err(format!("{}: changed while being assembled", path.display()));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| format!("{}: too large to decode", path.display()))?;
    buf.resize(size, 0);
    reader
        .next_frame(buf)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

/// An animated PNG: every frame whole, in the frames' colour type, looping forever.
fn write_apng(
    w: &mut dyn Write,
    frames: &[(usize, PathBuf)],
    kind: FrameKind,
    delay: Delay,
    bad_frame: &mut Option<String>,
) -> Result<(), String> {
    let count = u32::try_from(frames.len()).map_err(|_| "more than 2^32 frames".to_string())?;
    let mut encoder = png::Encoder::new(w, kind.width, kind.height);
    encoder.set_color(kind.color);
    encoder.set_depth(png::BitDepth::Eight);
    // Encoded once, then published and played many times: the default level (smaller files
    // than the fast one the frames are written with).
    encoder.set_compression(png::Compression::Balanced);
    encoder.set_animated(count, 0).map_err(|e| e.to_string())?;
    encoder
        .set_frame_delay(delay.num, delay.den)
        .map_err(|e| e.to_string())?;
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    let mut pixels = Vec::new();
    for (_, path) in frames {
        decode_frame(path, kind, &mut pixels).inspect_err(|e| *bad_frame = Some(e.clone()))?;
        writer
            .write_image_data(&pixels)
            .map_err(|e| e.to_string())?;
    }
    writer.finish().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(dir: &Path, names: &[&str]) {
        for n in names {
            std::fs::write(dir.join(n), b"").unwrap();
        }
    }

    fn frames_of(dir: &Path, text: &str, expected: Option<usize>) -> Result<Vec<usize>, String> {
        let text = format!("{}/{text}", dir.display());
        let pattern = Pattern::parse(&text).unwrap();
        find_frames(&pattern, expected).map(|f| f.into_iter().map(|(n, _)| n).collect())
    }

    #[test]
    fn frame_numbers_follow_the_pattern_exactly() {
        let dir = tempfile::tempdir().unwrap();
        // 0011.png is frame 11; 011.png, 11.png, x0011.png, 0011.png.tmp and the hidden
        // temporary files of an interrupted atomic write are not frames of '%04d.png'.
        touch(
            dir.path(),
            &[
                "0009.png",
                "0010.png",
                "0011.png",
                "011.png",
                "11.png",
                "x0011.png",
                "0011.png.tmp",
                ".0012.png.aBc123.tmp",
            ],
        );
        assert_eq!(frames_of(dir.path(), "%04d.png", None), Ok(vec![9, 10, 11]));
        // %d: 11.png is frame 11, 011.png is not.
        assert_eq!(frames_of(dir.path(), "%d.png", None), Ok(vec![11]));
    }

    #[test]
    fn a_gap_names_the_first_missing_file() {
        let dir = tempfile::tempdir().unwrap();
        touch(dir.path(), &["f00.png", "f01.png", "f03.png", "f05.png"]);
        let e = frames_of(dir.path(), "f%02d.png", None).unwrap_err();
        assert!(e.contains("f02.png is missing"), "{e}");
        assert!(e.contains("4 of the 6 frames 0 to 5"), "{e}");
        // --frames: a missing last frame and a missing frame 0 are gaps too.
        touch(dir.path(), &["f02.png", "f04.png"]);
        assert_eq!(
            frames_of(dir.path(), "f%02d.png", Some(6)),
            Ok(vec![0, 1, 2, 3, 4, 5])
        );
        let e = frames_of(dir.path(), "f%02d.png", Some(7)).unwrap_err();
        assert!(e.contains("f06.png is missing"), "{e}");
        std::fs::remove_file(dir.path().join("f00.png")).unwrap();
        assert_eq!(
            frames_of(dir.path(), "f%02d.png", None),
            Ok(vec![1, 2, 3, 4, 5])
        );
        let e = frames_of(dir.path(), "f%02d.png", Some(6)).unwrap_err();
        assert!(e.contains("f00.png is missing"), "{e}");
        // Frames beyond --frames are left out.
        touch(dir.path(), &["f00.png"]);
        assert_eq!(frames_of(dir.path(), "f%02d.png", Some(2)), Ok(vec![0, 1]));
    }

    #[test]
    fn no_frames_or_a_missing_folder_or_a_numbered_folder_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = frames_of(dir.path(), "%04d.png", None).unwrap_err();
        assert!(e.contains("no file in"), "{e}");
        let e = frames_of(&dir.path().join("absent"), "%04d.png", None).unwrap_err();
        assert!(e.contains("cannot read"), "{e}");
        let e = frames_of(dir.path(), "%04d/frame.png", None).unwrap_err();
        assert!(e.contains("must be in the file name"), "{e}");
    }

    #[test]
    fn delays() {
        assert_eq!(Delay::from_args(None, None), Delay { num: 1, den: 25 });
        assert_eq!(Delay::from_args(Some(30), None), Delay { num: 1, den: 30 });
        assert_eq!(
            Delay::from_args(None, Some(40)),
            Delay { num: 40, den: 1000 }
        );
    }
}
