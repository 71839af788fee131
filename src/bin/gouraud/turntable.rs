//! `gouraud render SCENE --turntable N -o 'frames/%04d.png' [--shard I/N]`: the camera orbits
//! the target about the up axis (through the target) in N steps; frame i is seen from the eye
//! rotated by i * 360 / N degrees, counter-clockwise looking down the up axis (right-handed).
//!
//! Rendering, readback and PNG encoding overlap: several frames are in flight on the device
//! (`BatchRenderer`), and encoder threads turn finished frames into PNG files (each written
//! atomically) while the next ones render. `--shard I/N` renders frames I, I+N, I+2N, ... so
//! that a batch scheduler can spread one turntable over machines.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::DVec3;
use gouraud::Settings;
use gouraud::render::{self, BatchOptions, BatchRenderer, RgbImage};
use gouraud::scene::{Camera, Scene};
use gouraud::vk::{Gpu, GpuOptions};
use indicatif::ProgressBar;

/// An output pattern with one printf-style frame number: `%d` or `%0Nd` (`%%` is a literal
/// percent sign).
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// The pattern as given.
    pub text: String,
    prefix: String,
    width: usize,
    suffix: String,
}

impl Pattern {
    pub fn parse(text: &str) -> Result<Pattern, String> {
        let mut parts: Vec<String> = vec![String::new()];
        let mut width = None;
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            // A character of the name, or `%%`: a literal percent sign.
            if c != '%' || chars.next_if_eq(&'%').is_some() {
                parts.last_mut().expect("never empty").push(c);
                continue;
            }
            let digits: String =
                std::iter::from_fn(|| chars.next_if(char::is_ascii_digit)).collect();
            if chars.next() != Some('d') {
                return Err(format!(
                    "output pattern '{text}': '%' must be followed by d, 0Nd or % \
                     (e.g. frames/%04d.png)"
                ));
            }
            if width.is_some() {
                return Err(format!(
                    "output pattern '{text}' has more than one frame number (%d)"
                ));
            }
            if !digits.is_empty() && !digits.starts_with('0') {
                // %4d pads with spaces in printf; file names want zeros: refuse rather than
                // guess.
                return Err(format!(
                    "output pattern '{text}': use %0{digits}d (zero padding), not %{digits}d"
                ));
            }
            let n: usize = match digits.as_str() {
                "" => 0,
                d => d
                    .parse()
                    .map_err(|_| format!("output pattern '{text}': bad width '{d}'"))?,
            };
            if n > 32 {
                return Err(format!(
                    "output pattern '{text}': frame number width {n} is more than 32"
                ));
            }
            width = Some(n);
            parts.push(String::new());
        }
        let Some(width) = width else {
            return Err(format!(
                "output pattern '{text}' has no frame number: with --turntable, -o needs %d or \
                 %0Nd, e.g. -o 'frames/%04d.png'"
            ));
        };
        let [prefix, suffix]: [String; 2] = parts.try_into().expect("two parts");
        if prefix.is_empty() && suffix.is_empty() {
            return Err(format!("output pattern '{text}' names no file"));
        }
        Ok(Pattern {
            text: text.to_string(),
            prefix,
            width,
            suffix,
        })
    }

    /// The frame number of `path` when this pattern writes exactly that path for it.
    pub fn frame_of(&self, path: &str) -> Option<usize> {
        let digits = path
            .strip_prefix(&self.prefix)?
            .strip_suffix(&self.suffix)?;
        // Written back, the number must give `path` again: `+7` or `7` are not `%04d`'s 0007.
        let frame = digits.parse().ok()?;
        (self.path(frame).to_str() == Some(path)).then_some(frame)
    }

    pub fn path(&self, frame: usize) -> PathBuf {
        let (prefix, width, suffix) = (&self.prefix, self.width, &self.suffix);
        PathBuf::from(format!("{prefix}{frame:0width$}{suffix}"))
    }
}

/// Writes one frame atomically, making its folder first if needed (a pattern may put the
/// frame number in a folder name).
fn write_frame(image: &RgbImage, path: &std::path::Path) -> Result<(), gouraud::Error> {
    if let Some(dir) = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty() && !d.exists())
    {
        std::fs::create_dir_all(dir).map_err(|e| gouraud::Error::Output {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    gouraud::output::write_png(image, path)
}

/// sin and cos of an angle in degrees, exact at multiples of 90 degrees (where the radian
/// route leaves 6e-17 instead of 0), so that quarter turns give exactly the eye one would
/// write by hand.
fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let quarter = deg / 90.0;
    if quarter == quarter.round() {
        match quarter.rem_euclid(4.0) as u32 {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        deg.to_radians().sin_cos()
    }
}

/// The camera of frame `i` of `n`: the eye rotated about the axis through the target along
/// `up` by i * 360 / n degrees (Rodrigues' formula, in f64).
pub fn orbit(camera: &Camera, i: usize, n: usize) -> Camera {
    let k = camera.up.normalize();
    let v: DVec3 = camera.eye - camera.target;
    let (s, c) = sin_cos_deg(i as f64 * 360.0 / n as f64);
    let rotated = v * c + k.cross(v) * s + k * k.dot(v) * (1.0 - c);
    Camera {
        eye: camera.target + rotated,
        ..camera.clone()
    }
}

/// The turntable asked for: its frame count, file-name pattern and shard.
pub struct Plan {
    pub frames: usize,
    pub pattern: Pattern,
    pub shard: (usize, usize),
    /// A plain loop: one frame at a time, encoded on this thread, all triangles drawn (the
    /// baseline the batch path is measured against).
    pub serial: bool,
}

/// Frames in flight on the device, unless the settings say (for measurements).
const FRAMES_IN_FLIGHT: usize = 3;

pub fn run(
    plan: &Plan,
    scene: &Scene,
    options: &GpuOptions,
    settings: &Settings,
) -> anyhow::Result<()> {
    let started = Instant::now();
    let frames: Vec<usize> = (plan.shard.0..plan.frames).step_by(plan.shard.1).collect();
    let mut prepared = render::prepare(scene)?;
    crate::source::print_notes(&prepared);
    let triangles = prepared.triangle_count();
    let (width, height) = (prepared.width, prepared.height);
    let gpu = Gpu::new(options)?;

    let template = "{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}";
    let progress = crate::progress_bar(frames.len(), template);
    let draw = if plan.serial { serial } else { pipelined };
    let result = draw(
        &gpu,
        scene,
        &mut prepared,
        &frames,
        plan,
        settings,
        &progress,
    );
    progress.finish_and_clear();
    let checked = crate::finish(gpu);
    let frames_s = result?;
    checked?;
    let seconds = started.elapsed().as_secs_f64();
    eprintln!(
        "gouraud: {} -> {} ({} of {} turntable frames{}, {}x{}, {} triangles, {:.2} s, {:.2} \
         frames/s; after setup {:.2} s, {:.2} frames/s{})",
        scene.display_name(),
        plan.pattern.text,
        frames.len(),
        plan.frames,
        if plan.shard.1 > 1 {
            format!(", shard {}/{}", plan.shard.0, plan.shard.1)
        } else {
            String::new()
        },
        width,
        height,
        triangles,
        seconds,
        frames.len() as f64 / seconds,
        frames_s,
        frames.len() as f64 / frames_s,
        if plan.serial { ", serial" } else { "" }
    );
    Ok(())
}

/// The plain loop: the batch renderer with one frame in flight, nothing culled, read back
/// through a copy, and each frame encoded and written on this thread before the next starts,
/// whatever the settings say. Returns the seconds from the first frame to the last file.
fn serial(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    prepared: &mut render::PreparedScene,
    frames: &[usize],
    plan: &Plan,
    _: &Settings,
    progress: &ProgressBar,
) -> anyhow::Result<f64> {
    let mut batch = BatchRenderer::new(
        gpu,
        prepared,
        BatchOptions {
            frames_in_flight: 1,
            cull_clusters: false,
            host_read: false,
            ..BatchOptions::default()
        },
    )?;
    let (width, height) = (prepared.width, prepared.height);
    let started = Instant::now();
    let mut image = RgbImage::new(0, 0);
    for &i in frames {
        prepared.set_camera(&orbit(&scene.camera, i, plan.frames), width, height)?;
        batch.submit(0, prepared)?;
        batch.finish_into(0, &mut image)?;
        write_frame(&image, &plan.pattern.path(i))?;
        progress.inc(1);
    }
    Ok(started.elapsed().as_secs_f64())
}

/// Frames in flight on the device, encoder threads behind them. Returns the seconds from
/// the first frame to the last file.
fn pipelined(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    prepared: &mut render::PreparedScene,
    frames: &[usize],
    plan: &Plan,
    settings: &Settings,
    progress: &ProgressBar,
) -> anyhow::Result<f64> {
    let frames_in_flight = settings.frames_in_flight.unwrap_or(FRAMES_IN_FLIGHT);
    let options = crate::batch_options(settings, frames_in_flight);
    let mut batch = BatchRenderer::new(gpu, prepared, options)?;
    let (width, height) = (prepared.width, prepared.height);
    let slots = batch.slot_count();
    // At most this many pictures exist at once (one per slot, two per encoder of rayon's
    // pool), which bounds memory; their pixel buffers come back from the encoders to be
    // filled again: no allocation and no page faults per frame.
    let pictures = slots + 2 * rayon::current_num_threads();
    let (recycle, recycled) = mpsc::channel::<Vec<u8>>();
    let failed = AtomicBool::new(false);
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let started = Instant::now();
    // Encoding runs on rayon's pool while this thread renders.
    let render = rayon::in_place_scope(|encoders| -> anyhow::Result<()> {
        let mut made = 0;
        let mut in_slot: Vec<Option<usize>> = vec![None; slots];
        // The slot's frame, converted to RGB here (the slot is then free to start the next
        // frame at once), goes to an encoder.
        let mut hand_over = |batch: &mut BatchRenderer, slot: usize, frame: usize| {
            let buffer = match recycled.try_recv() {
                Ok(buffer) => buffer,
                Err(_) if made < pictures => {
                    made += 1;
                    Vec::new()
                }
                // Every encoder sends its buffer back, so this waits for one at most.
                Err(_) => recycled.recv()?,
            };
            // Any size: finish_into sizes the buffer.
            let mut image =
                RgbImage::from_raw(0, 0, buffer).expect("an empty image takes any buffer");
            batch.finish_into(slot, &mut image)?;
            let (recycle, failed, first_error) = (recycle.clone(), &failed, &first_error);
            let path = plan.pattern.path(frame);
            encoders.spawn(move |_| {
                if !failed.load(Ordering::Relaxed) {
                    match write_frame(&image, &path) {
                        Ok(()) => progress.inc(1),
                        Err(e) => {
                            failed.store(true, Ordering::Relaxed);
                            if let Ok(mut first) = first_error.lock() {
                                first.get_or_insert(e.into());
                            }
                        }
                    }
                }
                let _ = recycle.send(image.into_raw());
            });
            anyhow::Ok(())
        };
        for (k, &i) in frames.iter().enumerate() {
            if failed.load(Ordering::Relaxed) {
                break;
            }
            let slot = k % slots;
            if let Some(frame) = in_slot[slot].take() {
                hand_over(&mut batch, slot, frame)?;
            }
            prepared.set_camera(&orbit(&scene.camera, i, plan.frames), width, height)?;
            batch.submit(slot, prepared)?;
            in_slot[slot] = Some(i);
        }
        // The frames still in flight, oldest first.
        let start = frames.len() % slots;
        for s in (0..slots).map(|s| (start + s) % slots) {
            if let Some(frame) = in_slot[s].take() {
                hand_over(&mut batch, s, frame)?;
            }
        }
        Ok(())
    });
    drop(batch);
    render?;
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(e);
    }
    Ok(started.elapsed().as_secs_f64())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns() {
        let p = Pattern::parse("frames/%04d.png").unwrap();
        assert_eq!(p.path(7), PathBuf::from("frames/0007.png"));
        assert_eq!(p.path(12345), PathBuf::from("frames/12345.png"));
        assert_eq!(
            Pattern::parse("f%d.png").unwrap().path(3),
            PathBuf::from("f3.png")
        );
        assert_eq!(
            Pattern::parse("100%%_%02d.png").unwrap().path(3),
            PathBuf::from("100%_03.png")
        );
        for bad in ["out.png", "a%s.png", "%d_%d.png", "%4d.png", "x%", "%%.png"] {
            assert!(Pattern::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn quarter_turns_are_exact() {
        let camera = Camera {
            eye: DVec3::new(0.3, 0.8, 3.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: gouraud::scene::Projection::Perspective { fovy_deg: 50.0 },
            near: 0.1,
            far: 100.0,
        };
        assert_eq!(orbit(&camera, 1, 4).eye, DVec3::new(3.0, 0.8, -0.3));
        assert_eq!(orbit(&camera, 2, 4).eye, DVec3::new(-0.3, 0.8, -3.0));
        let e = orbit(&camera, 1, 8).eye;
        assert!((e.length() - camera.eye.length()).abs() < 1e-12);
        assert!((e.y - 0.8).abs() < 1e-15);
    }
}
