//! `gouraud assemble` and `render --turntable --shard auto`, as a user runs them: frames on
//! disk, the animation decoded again here frame by frame (the png crate's APNG reader, the gif
//! crate's decoder) and compared with the source files.

mod common;

use std::path::Path;

use common::{gouraud, stderr};

/// A deterministic pseudo-random byte stream (a 64-bit LCG): frames no encoder can
/// flatter.
fn noise(seed: u64, len: usize) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..len)
        .map(|_| {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (x >> 56) as u8
        })
        .collect()
}

/// Writes `frames` PNGs `dir/fNN.png` of the colour type `color` (1: grey, 3: RGB, 4: RGBA).
fn write_noise_frames(dir: &Path, frames: usize, (w, h): (u32, u32), channels: usize) {
    for i in 0..frames {
        let bytes = noise(i as u64 + 1, w as usize * h as usize * channels);
        let path = dir.join(format!("f{i:02}.png"));
        let kind = match channels {
            1 => image::ExtendedColorType::L8,
            3 => image::ExtendedColorType::Rgb8,
            _ => image::ExtendedColorType::Rgba8,
        };
        image::save_buffer(&path, &bytes, w, h, kind).unwrap();
    }
}

/// A PNG's header and pixels, read by the png crate without any transformation.
fn decode_png(path: &Path) -> (png::ColorType, u32, u32, Vec<u8>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.color_type, info.width, info.height, buf)
}

struct Apng {
    plays: u32,
    color: png::ColorType,
    size: (u32, u32),
    /// Each frame: its fcTL (offset, size, delay) and pixels.
    frames: Vec<(png::FrameControl, Vec<u8>)>,
    /// Whether the first frame (IDAT) is part of the animation.
    first_is_frame: bool,
}

fn decode_apng(path: &Path) -> Apng {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let info = reader.info();
    let actl = info.animation_control.expect("an acTL chunk: animated");
    let (color, size) = (info.color_type, info.size());
    let first_is_frame = info.frame_control.is_some();
    let mut frames = Vec::new();
    for _ in 0..actl.num_frames {
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let out = reader.next_frame(&mut buf).unwrap();
        buf.truncate(out.buffer_size());
        let fctl = reader.info().frame_control.expect("an fcTL per frame");
        frames.push((fctl, buf));
    }
    assert!(
        reader.next_frame(&mut [0; 16]).is_err(),
        "more frames than acTL says"
    );
    Apng {
        plays: actl.num_plays,
        color,
        size,
        frames,
        first_is_frame,
    }
}

/// Checks the APNG holds exactly the frames `dir/fNN.png`, 0..n, whole, in order, with the
/// given delay.
fn assert_apng_is_frames(apng: &Path, dir: &Path, n: usize, delay: (u16, u16)) {
    let a = decode_apng(apng);
    assert_eq!(a.plays, 0, "loops forever");
    assert!(a.first_is_frame, "the default image is frame 0");
    assert_eq!(a.frames.len(), n);
    for (i, (fctl, pixels)) in a.frames.iter().enumerate() {
        let (color, w, h, source) = decode_png(&dir.join(format!("f{i:02}.png")));
        assert_eq!((a.color, a.size), (color, (w, h)), "frame {i}");
        assert_eq!(
            (fctl.x_offset, fctl.y_offset, fctl.width, fctl.height),
            (0, 0, w, h),
            "frame {i} covers the image"
        );
        assert_eq!((fctl.delay_num, fctl.delay_den), delay, "frame {i}");
        assert_eq!(fctl.blend_op, png::BlendOp::Source, "frame {i}");
        assert!(pixels == &source, "frame {i}: pixels differ from its PNG");
    }
}

#[test]
fn an_apng_holds_every_frame_exactly_in_every_colour_type() {
    for (channels, delay_args, delay) in [
        (3, vec![], (1, 25)),
        (4, vec!["--fps", "12"], (1, 12)),
        (1, vec!["--delay", "70"], (70, 1000)),
    ] {
        let dir = tempfile::tempdir().unwrap();
        write_noise_frames(dir.path(), 5, (13, 7), channels);
        let mut args = vec!["assemble", "f%02d.png", "-o", "anim.png"];
        args.extend(delay_args);
        let out = gouraud(&args, dir.path());
        assert!(out.status.success(), "{}", stderr(&out));
        assert_apng_is_frames(&dir.path().join("anim.png"), dir.path(), 5, delay);
    }
}

#[test]
fn a_turntable_assembles_into_an_apng_and_a_gif() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let out = gouraud(
        &[
            "render",
            "--turntable",
            "12",
            "--width",
            "48",
            "--height",
            "40",
            "-o",
            "frames/f%02d.png",
        ],
        root,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let frames = root.join("frames");
    let out = gouraud(
        &[
            "assemble",
            "frames/f%02d.png",
            "--frames",
            "12",
            "-o",
            "turntable.png",
        ],
        root,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_apng_is_frames(&root.join("turntable.png"), &frames, 12, (1, 25));

    let out = gouraud(
        &[
            "assemble",
            "frames/f%02d.png",
            "--frames",
            "12",
            "--fps",
            "20",
            "-o",
            "turntable.gif",
        ],
        root,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let file = std::fs::File::open(root.join("turntable.gif")).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::io::BufReader::new(file)).unwrap();
    assert_eq!((decoder.width(), decoder.height()), (48, 40));
    assert_eq!(decoder.repeat(), gif::Repeat::Infinite);
    let mut count = 0;
    let mut worst_mean = 0.0f64;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height, frame.delay), (48, 40, 5));
        let source = image::open(frames.join(format!("f{count:02}.png")))
            .unwrap()
            .to_rgb8();
        // Quantised, so close rather than equal: the mean error of a channel, in 8-bit
        // levels, against the frame's PNG.
        let mut sum = 0u64;
        for (q, s) in frame.buffer.chunks_exact(4).zip(source.pixels()) {
            assert_eq!(q[3], 255, "opaque");
            for c in 0..3 {
                sum += (q[c] as i32 - s[c] as i32).unsigned_abs() as u64;
            }
        }
        worst_mean = worst_mean.max(sum as f64 / (48.0 * 40.0 * 3.0));
        count += 1;
    }
    assert_eq!(count, 12);
    assert!(
        worst_mean < 1.0,
        "mean error {worst_mean:.2} levels: the palette does not fit"
    );
}

/// Names in `dir`, sorted, hidden (temporary) files included.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn gaps_mixed_sizes_no_frames_and_bad_files_are_refused_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    write_noise_frames(root, 4, (8, 8), 3);
    // An animation already there stays as it was through every refusal.
    std::fs::write(root.join("anim.png"), b"the previous animation").unwrap();
    let refuse = |args: &[&str], says: &str| {
        let before = names(root);
        let out = gouraud(args, root);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
        assert_eq!(names(root), before, "{args:?} left a file behind");
        assert_eq!(
            std::fs::read(root.join("anim.png")).unwrap(),
            b"the previous animation"
        );
    };
    std::fs::rename(root.join("f02.png"), root.join("spare.png")).unwrap();
    refuse(
        &["assemble", "f%02d.png", "-o", "anim.png"],
        "f02.png is missing",
    );
    refuse(
        &["assemble", "f%02d.png", "-o", "anim.gif"],
        "f02.png is missing",
    );
    std::fs::rename(root.join("spare.png"), root.join("f02.png")).unwrap();
    refuse(
        &["assemble", "f%02d.png", "--frames", "5", "-o", "anim.png"],
        "f04.png is missing",
    );
    refuse(
        &["assemble", "g%02d.png", "-o", "anim.png"],
        "no file in . matches",
    );
    refuse(
        &["assemble", "f%02d.png", "-o", "anim.webp"],
        "must end in .png",
    );
    refuse(&["assemble", "f%02d.png", "-o", "f03.png"], "is frame 3 of");
    refuse(&["assemble", "f.png", "-o", "anim.png"], "no frame number");
    refuse(
        &["assemble", "f%02d.png", "--fps", "80", "-o", "anim.gif"],
        "faster than 50",
    );
    // A frame of another size.
    image::save_buffer(
        root.join("f04.png"),
        &[0; 9 * 8 * 3],
        9,
        8,
        image::ExtendedColorType::Rgb8,
    )
    .unwrap();
    refuse(
        &["assemble", "f%02d.png", "-o", "anim.png"],
        "f04.png is 9x8 RGB",
    );
    // A frame of another colour type.
    image::save_buffer(
        root.join("f04.png"),
        &[0; 8 * 8 * 4],
        8,
        8,
        image::ExtendedColorType::Rgba8,
    )
    .unwrap();
    refuse(
        &["assemble", "f%02d.png", "-o", "anim.png"],
        "f04.png is 8x8 RGBA",
    );
    // A file that is not a PNG; one whose pixel data is cut short (found only while
    // encoding: the animation is still not written).
    std::fs::write(root.join("f04.png"), b"not a png").unwrap();
    refuse(
        &["assemble", "f%02d.png", "-o", "anim.png"],
        "f04.png: not a readable PNG",
    );
    let whole = std::fs::read(root.join("f03.png")).unwrap();
    std::fs::write(root.join("f04.png"), &whole[..whole.len() - 40]).unwrap();
    for output in ["anim.png", "anim.gif"] {
        refuse(&["assemble", "f%02d.png", "-o", output], "f04.png");
    }
    // RGBA frames cannot make a GIF.
    let alpha = tempfile::tempdir().unwrap();
    write_noise_frames(alpha.path(), 2, (4, 4), 4);
    let out = gouraud(&["assemble", "f%02d.png", "-o", "a.gif"], alpha.path());
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("have alpha"), "{}", stderr(&out));
}

#[test]
fn an_unwritable_animation_is_a_runtime_failure_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    write_noise_frames(root, 2, (4, 4), 3);
    // A file where the animation's folder would be.
    std::fs::write(root.join("blocker"), b"not a folder").unwrap();
    let before = names(root);
    for output in ["blocker/anim.png", "blocker/anim.gif"] {
        let out = gouraud(&["assemble", "f%02d.png", "-o", output], root);
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        assert!(stderr(&out).contains(output), "{}", stderr(&out));
        assert_eq!(names(root), before);
    }
}

/// `render --turntable 12` of the built-in scene at 40x32 into `root/dir`, with `env` set for
/// the child alone (and any scheduler variables of the test's own environment removed).
fn turntable(root: &Path, dir: &str, extra: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let pattern = format!("{dir}/%02d.png");
    let mut args = vec![
        "render",
        "--turntable",
        "12",
        "--width",
        "40",
        "--height",
        "32",
        "-o",
        &pattern,
    ];
    args.extend_from_slice(extra);
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"));
    command
        .args(&args)
        .current_dir(root)
        .env("GOURAUD_VALIDATION", "1");
    for (key, _) in std::env::vars() {
        if key.starts_with("SLURM_") || key == "JOB_COMPLETION_INDEX" {
            command.env_remove(key);
        }
    }
    command.envs(env.iter().copied());
    command.output().expect("run gouraud")
}

#[test]
fn shard_auto_renders_the_array_tasks_share() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let out = turntable(root, "all", &[], &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    // Slurm --array=1-4 (one-based), task 3: shard 2 of 4, frames 2, 6, 10; as Slurm 22.05
    // sets the variables.
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_MAX", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("SLURM_ARRAY_TASK_STEP", "1"),
    ];
    let out = turntable(root, "slurm", &["--shard", "auto"], &slurm);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("shard 2/4"), "{}", stderr(&out));
    // Kubernetes: completion index 1 of 3: frames 1, 4, 7, 10.
    let out = turntable(
        root,
        "k8s",
        &["--shard", "auto", "--shard-count", "3"],
        &[("JOB_COMPLETION_INDEX", "1")],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    for (folder, frames) in [("slurm", vec![2, 6, 10]), ("k8s", vec![1, 4, 7, 10])] {
        let expected: Vec<String> = frames.iter().map(|f| format!("{f:02}.png")).collect();
        assert_eq!(names(&root.join(folder)), expected, "{folder}");
        for f in frames {
            let name = format!("{f:02}.png");
            assert_eq!(
                std::fs::read(root.join(folder).join(&name)).unwrap(),
                std::fs::read(root.join("all").join(&name)).unwrap(),
                "{folder}/{name}"
            );
        }
    }
}

#[test]
fn shard_auto_refuses_what_would_leave_frames_out_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    // (arguments, the child's environment, what the error says)
    type Case<'a> = (&'a [&'a str], &'a [(&'a str, &'a str)], &'a str);
    let cases: [Case; 6] = [
        // No scheduler at all.
        (
            &["--shard", "auto"],
            &[],
            "neither SLURM_ARRAY_TASK_ID (a Slurm job array task) nor JOB_COMPLETION_INDEX",
        ),
        // --array=0-15:2.
        (
            &["--shard", "auto"],
            &[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "14"),
                ("SLURM_ARRAY_TASK_COUNT", "8"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
            ],
            "step of 2",
        ),
        // --array=0-15 for a 12-frame turntable.
        (
            &["--shard", "auto"],
            &[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "15"),
                ("SLURM_ARRAY_TASK_COUNT", "16"),
                ("SLURM_ARRAY_TASK_STEP", "1"),
            ],
            "16 shards for 12 frames",
        ),
        // An index out of range.
        (
            &["--shard", "auto", "--shard-count", "4"],
            &[("JOB_COMPLETION_INDEX", "4")],
            "JOB_COMPLETION_INDEX=4",
        ),
        (&["--shard", "12/12"], &[], "expected I/N with 0 <= I < N"),
        (
            &["--shard", "1/4", "--shard-count", "4"],
            &[],
            "goes with --shard auto",
        ),
    ];
    for (args, env, says) in cases {
        let out = turntable(root, "frames", args, env);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
        assert!(names(root).is_empty(), "{args:?} wrote {:?}", names(root));
    }
}
