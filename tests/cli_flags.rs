//! The flags people bring from model viewers (issue 26), through the `gouraud` command on
//! lavapipe with validation on: a bare model's camera (`--up`, `--azimuth`, `--elevation`,
//! `--zoom`, `--fit`, `--margin`), `--background`, `--transparent`, `--msaa`, pipes (`-` and
//! `-o -`), `gouraud formats`, and bad values exiting 2 naming their flag. Expected extents
//! come from the pinhole camera worked out here in f64.

mod common;

#[path = "common/models.rs"]
mod models;

use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

use common::{gouraud, stderr};
use image::RgbImage;
use models::Model;

/// An axis-aligned box of half sizes `h`, 12 triangles counter-clockwise from outside.
fn box_obj(h: [f64; 3]) -> String {
    let mut s = String::new();
    for i in 0..8 {
        let c = |bit: usize, k: usize| if i & bit == 0 { -h[k] } else { h[k] };
        s += &format!("v {} {} {}\n", c(1, 0), c(2, 1), c(4, 2));
    }
    // Faces as quads of corner numbers (1-based), outward.
    for q in [
        [1, 3, 4, 2], // -z
        [5, 6, 8, 7], // +z
        [1, 2, 6, 5], // -y
        [3, 7, 8, 4], // +y
        [1, 5, 7, 3], // -x
        [2, 4, 8, 6], // +x
    ] {
        s += &format!(
            "f {} {} {}\nf {} {} {}\n",
            q[0], q[1], q[2], q[0], q[2], q[3]
        );
    }
    s
}

const TRIANGLE: &str = "v -1 -1 0\nv 1 -1 0\nv 0.2 1 0\nf 1 2 3\n";

fn dir_with(files: &[(&str, &[u8])]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    dir
}

fn render_ok(dir: &Path, args: &[&str]) {
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    let out = gouraud(&all, dir);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    assert!(!stderr(&out).contains("validation"), "{}", stderr(&out));
}

fn rgb(dir: &Path, name: &str) -> RgbImage {
    image::open(dir.join(name)).unwrap().to_rgb8()
}

/// Rows and columns holding a pixel other than `bg`: (rows, columns).
fn extent(img: &RgbImage, bg: [u8; 3]) -> (u32, u32) {
    let (mut rows, mut cols) = (Vec::new(), Vec::new());
    for (x, y, p) in img.enumerate_pixels() {
        if p.0 != bg {
            rows.push(y);
            cols.push(x);
        }
    }
    let span = |v: &[u32]| v.iter().max().unwrap() - v.iter().min().unwrap() + 1;
    (span(&rows), span(&cols))
}

const WHITE: [u8; 3] = [255, 255, 255];
/// White background, the ambient term only: every covered pixel one colour, never white.
const FLAT: [&str; 4] = ["--background", "1,1,1", "--terms", "ambient"];

fn tan_half_fovy() -> f64 {
    (22.5f64).to_radians().tan()
}

#[test]
fn a_box_fit_fills_the_height_the_margin_leaves_and_the_sphere_fit_less() {
    let dir = dir_with(&[("cube.obj", box_obj([1.0; 3]).as_bytes())]);
    let mut args = vec![
        "cube.obj", "-o", "box.png", "--width", "300", "--height", "200",
    ];
    args.extend(FLAT);
    args.extend(["--fit", "box", "--elevation", "0", "--margin", "0.1"]);
    render_ok(dir.path(), &args);
    // Seen straight from the front only the near face shows; the fit puts its edges at
    // 80 % of the height: 160 rows, and as many columns (a square at one depth).
    let (rows, cols) = extent(&rgb(dir.path(), "box.png"), WHITE);
    assert!(rows.abs_diff(160) <= 1, "rows {rows}");
    assert!(cols.abs_diff(160) <= 1, "cols {cols}");

    // The default (the bounding sphere, radius sqrt 3, at 90 % of the height) is smaller:
    // the near face at depth d - 1 with d = sqrt 3 / (0.9 sin 22.5°) spans
    // 200 / (d - 1) / tan 22.5° rows (straight on; the default looks from a little above,
    // which changes it by under two rows here).
    let mut args = vec![
        "cube.obj",
        "-o",
        "sphere.png",
        "--width",
        "300",
        "--height",
        "200",
    ];
    args.extend(FLAT);
    args.extend(["--elevation", "0"]);
    render_ok(dir.path(), &args);
    let d = 3f64.sqrt() / (0.9 * (22.5f64).to_radians().sin());
    let expected = 200.0 / (d - 1.0) / tan_half_fovy();
    let (rows, _) = extent(&rgb(dir.path(), "sphere.png"), WHITE);
    assert!(
        (rows as f64 - expected).abs() <= 1.0,
        "rows {rows}, expected {expected:.1}"
    );
}

#[test]
fn up_azimuth_and_zoom_move_the_camera_as_stated() {
    // 2 x 2 x 6, long along z.
    let dir = dir_with(&[
        ("long.obj", box_obj([1.0, 1.0, 3.0]).as_bytes()),
        ("cube.obj", box_obj([1.0; 3]).as_bytes()),
    ]);
    let shot = |model: &str, name: &str, extra: &[&str]| {
        let mut args = vec![model, "-o", name, "--width", "240", "--height", "240"];
        args.extend(FLAT);
        args.extend(["--fit", "box", "--elevation", "0"]);
        args.extend_from_slice(extra);
        render_ok(dir.path(), &args);
        extent(&rgb(dir.path(), name), WHITE)
    };
    // y up, from the front: the end of the bar, a square.
    let (rows, cols) = shot("long.obj", "front.png", &[]);
    assert!(rows.abs_diff(cols) <= 1, "{rows} x {cols}");
    // z up: seen from -y, the bar stands: three times as tall as wide (its near face at one
    // depth).
    let (rows, cols) = shot("long.obj", "z-up.png", &["--up", "z"]);
    assert!(
        (rows as f64 / cols as f64 - 3.0).abs() < 0.05,
        "{rows} x {cols}"
    );
    assert!(rows.abs_diff(216) <= 1, "the tall side fills 90 %: {rows}");
    // Azimuth 90 with y up: from +x, the bar lies across: three times as wide as tall.
    let (rows, cols) = shot("long.obj", "side.png", &["--azimuth", "90"]);
    assert!(
        (cols as f64 / rows as f64 - 3.0).abs() < 0.05,
        "{rows} x {cols}"
    );

    // Zoom 0.5 doubles the distance d = 1 + 1 / (0.9 tan 22.5°) of the box fit: the near
    // face (half side 1, at depth 2d - 1) spans 240 / (2d - 1) / tan 22.5° rows.
    let (rows, _) = shot("cube.obj", "far.png", &["--zoom", "0.5"]);
    let d = 1.0 + 1.0 / (0.9 * tan_half_fovy());
    let expected = 240.0 / (2.0 * d - 1.0) / tan_half_fovy();
    assert!(
        (rows as f64 - expected).abs() <= 1.0,
        "rows {rows}, expected {expected:.1}"
    );
}

#[test]
fn the_background_is_the_colour_given_either_way() {
    let dir = dir_with(&[("t.obj", TRIANGLE.as_bytes())]);
    for (value, expected) in [
        ("0.2,0.4,0.6", [51, 102, 153]),
        ("#ff8000", [255, 128, 0]),
        ("#0A0b0C", [10, 11, 12]),
    ] {
        render_ok(
            dir.path(),
            &["t.obj", "-o", "bg.png", "--background", value],
        );
        let img = rgb(dir.path(), "bg.png");
        for (x, y) in [(0, 0), (799, 0), (0, 599), (799, 599)] {
            assert_eq!(img.get_pixel(x, y).0, expected, "{value} at {x},{y}");
        }
    }
    // A scene file's background too.
    std::fs::write(
        dir.path().join("s.toml"),
        "[[object]]\nshape = \"sphere\"\n",
    )
    .unwrap();
    render_ok(
        dir.path(),
        &["s.toml", "-o", "s.png", "--background", "#102030"],
    );
    assert_eq!(rgb(dir.path(), "s.png").get_pixel(0, 0).0, [16, 32, 48]);
}

#[test]
fn transparent_writes_rgba_alpha_0_off_the_model_and_255_on_it() {
    let dir = dir_with(&[("t.obj", TRIANGLE.as_bytes())]);
    let size = ["--width", "160", "--height", "120"];
    let mut args = vec!["t.obj", "-o", "clear.png", "--transparent"];
    args.extend(size);
    render_ok(dir.path(), &args);
    let mut args = vec!["t.obj", "-o", "magenta.png", "--background", "1,0,1"];
    args.extend(size);
    render_ok(dir.path(), &args);
    let clear = image::open(dir.path().join("clear.png")).unwrap();
    assert_eq!(clear.color(), image::ColorType::Rgba8);
    let clear = clear.to_rgba8();
    let opaque = rgb(dir.path(), "magenta.png");
    let (mut on, mut off) = (0, 0);
    for (x, y, p) in clear.enumerate_pixels() {
        let o = opaque.get_pixel(x, y).0;
        match p.0[3] {
            255 => {
                on += 1;
                assert_eq!(p.0[..3], o, "{x},{y}: the surface's colour");
            }
            0 => {
                off += 1;
                assert_eq!(o, [255, 0, 255], "{x},{y}: background in the opaque render");
            }
            a => panic!("{x},{y}: alpha {a} without --msaa"),
        }
    }
    assert!(on > 1000 && off > 1000, "{on} on, {off} off");
}

/// `gouraud info`'s sample counts for the first device.
fn device_sample_counts(dir: &Path) -> Vec<u32> {
    let out = gouraud(&["info"], dir);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let line = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("--msaa samples per pixel:"))
        .unwrap_or_else(|| panic!("no sample counts in: {text}"));
    line.split(',').map(|n| n.trim().parse().unwrap()).collect()
}

#[test]
fn msaa_blends_the_edges_by_coverage_and_leaves_the_interior_as_it_was() {
    let dir = dir_with(&[("t.obj", TRIANGLE.as_bytes())]);
    let counts = device_sample_counts(dir.path());
    assert!(counts.contains(&1), "{counts:?}");
    let size = ["--width", "160", "--height", "120"];
    let mut args = vec!["t.obj", "-o", "one.png"];
    args.extend(FLAT);
    args.extend(size);
    render_ok(dir.path(), &args);
    let one = rgb(dir.path(), "one.png");
    let surface = *one.get_pixel(80, 60);
    assert_ne!(surface.0, WHITE);
    let mut tried = 0;
    for n in [2u32, 4, 8] {
        let name = format!("msaa{n}.png");
        let flag = n.to_string();
        let mut all = vec!["render", "t.obj", "-o", &name, "--msaa", &flag];
        all.extend(FLAT);
        all.extend(size);
        let out = gouraud(&all, dir.path());
        if !counts.contains(&n) {
            assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
            assert!(
                stderr(&out).contains(&format!("--msaa {n}")),
                "{}",
                stderr(&out)
            );
            assert!(!dir.path().join(&name).exists());
            continue;
        }
        tried += 1;
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(!stderr(&out).contains("validation"), "{}", stderr(&out));
        let img = rgb(dir.path(), &name);
        let mut edges = 0;
        for (x, y, p) in img.enumerate_pixels() {
            let whole = |img: &RgbImage| {
                let v = img.get_pixel(x, y).0;
                (x.saturating_sub(1)..=(x + 1).min(159)).all(|i| {
                    (y.saturating_sub(1)..=(y + 1).min(119)).all(|j| img.get_pixel(i, j).0 == v)
                })
            };
            if whole(&one) {
                assert_eq!(
                    p.0,
                    one.get_pixel(x, y).0,
                    "{n}x at {x},{y}: an interior pixel"
                );
                continue;
            }
            // Between the surface and the background, at a multiple of 1/n of the way
            // (the samples covered), per channel, within rounding.
            let mut k_of = Vec::new();
            for c in 0..3 {
                let (s, w) = (surface.0[c] as f64, 255.0);
                if w > s {
                    k_of.push((p.0[c] as f64 - s) / (w - s) * n as f64);
                }
            }
            let k = k_of[0];
            assert!(
                (k - k.round()).abs() < 0.1 && (-0.05..=n as f64 + 0.05).contains(&k),
                "{n}x at {x},{y}: {:?} is not a coverage level between {:?} and white",
                p.0,
                surface.0
            );
            if k.round() as u32 != 0 && k.round() as u32 != n {
                edges += 1;
            }
        }
        assert!(edges > 50, "{n}x: {edges} edge pixels blended");
    }
    assert!(tried > 0, "no count above 1 on this device: {counts:?}");
}

#[test]
fn msaa_with_transparent_gives_the_edges_their_coverage_as_alpha() {
    let dir = dir_with(&[("t.obj", TRIANGLE.as_bytes())]);
    let counts = device_sample_counts(dir.path());
    let Some(n) = counts.iter().copied().find(|&n| n > 1) else {
        return;
    };
    let flag = n.to_string();
    render_ok(
        dir.path(),
        &[
            "t.obj",
            "-o",
            "a.png",
            "--transparent",
            "--msaa",
            &flag,
            "--terms",
            "ambient",
            "--width",
            "160",
            "--height",
            "120",
        ],
    );
    let img = image::open(dir.path().join("a.png")).unwrap().to_rgba8();
    let surface = img.get_pixel(80, 60).0;
    assert_eq!(surface[3], 255);
    let mut partial = 0;
    for p in img.pixels() {
        let a = p.0[3];
        if a != 0 && a != 255 {
            partial += 1;
            // Straight alpha: the colour is the surface's, only less opaque.
            for c in 0..3 {
                assert!(p.0[c].abs_diff(surface[c]) <= 3, "{:?} vs {surface:?}", p.0);
            }
        }
    }
    assert!(partial > 50, "{partial} partly covered pixels");
}

fn gouraud_piped(args: &[&str], dir: &Path, stdin: &[u8]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(args)
        .current_dir(dir)
        .env("GOURAUD_VALIDATION", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let bytes = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = input.write_all(&bytes);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

#[test]
fn models_come_from_standard_input_and_pngs_go_to_standard_output() {
    let model = Model::sphere(8, 16).with_colors();
    let files = [
        ("m.obj", model.obj().into_bytes(), "obj"),
        ("m.ply", model.ply("binary_little_endian"), "ply"),
        ("m.stl", model.stl_binary(), "stl"),
        ("m.glb", model.glb(), "glb"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes, format) in &files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
        render_ok(
            dir.path(),
            &[name, "-o", "file.png", "--width", "96", "--height", "72"],
        );
        let file_png = std::fs::read(dir.path().join("file.png")).unwrap();
        // The file to standard output: the same bytes as the file written.
        let out = gouraud_piped(
            &["render", name, "-o", "-", "--width", "96", "--height", "72"],
            dir.path(),
            b"",
        );
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(
            out.stdout, file_png,
            "{name}: -o - is the PNG the file holds"
        );
        // The model from standard input: the same picture.
        let out = gouraud_piped(
            &[
                "render", "-", "--format", format, "-o", "-", "--width", "96", "--height", "72",
            ],
            dir.path(),
            bytes,
        );
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        assert!(!stderr(&out).contains("validation"), "{}", stderr(&out));
        assert_eq!(out.stdout, file_png, "{name}: read from standard input");
    }
    // No file called "-" was written.
    assert!(!dir.path().join("-").exists());

    // Bad input from a pipe names <stdin> and exits 2.
    let out = gouraud_piped(
        &["render", "-", "--format", "ply", "-o", "x.png"],
        dir.path(),
        b"ply\nformat ascii 1.0\nelement vertex 1\nend_header\n1 2\n",
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("<stdin>"), "{}", stderr(&out));
}

#[test]
fn gouraud_formats_lists_every_reader_with_what_it_reads_and_ignores() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(&["formats"], dir.path());
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    // Every extension the test writers make a model in, and that render takes.
    for (name, _) in Model::sphere(4, 8).all_formats() {
        let ext = Path::new(&name)
            .extension()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        assert!(
            text.contains(&format!(".{ext}")),
            "{ext} missing from:\n{text}"
        );
    }
    for what in ["normals", "colours", "textures", "material"] {
        assert!(text.contains(what), "{what} missing from:\n{text}");
    }
    assert_eq!(text.matches("  reads:").count(), 4, "{text}");
    assert_eq!(text.matches("  ignores:").count(), 4, "{text}");
}

#[test]
fn a_bad_value_exits_2_naming_its_flag() {
    let dir = dir_with(&[
        ("t.obj", TRIANGLE.as_bytes()),
        ("s.toml", b"[[object]]\nshape = \"cube\"\n"),
    ]);
    let cases: &[(&[&str], &str)] = &[
        (&["t.obj", "--up", "w"], "--up"),
        (&["t.obj", "--azimuth", "nan"], "--azimuth"),
        (&["t.obj", "--elevation", "90"], "--elevation"),
        (&["t.obj", "--elevation", "-95"], "--elevation"),
        (&["t.obj", "--zoom", "0"], "--zoom"),
        (&["t.obj", "--zoom", "-2"], "--zoom"),
        (&["t.obj", "--fit", "cone"], "--fit"),
        (&["t.obj", "--margin", "0.5"], "--margin"),
        (&["t.obj", "--background", "255,128,0"], "--background"),
        (&["t.obj", "--background", "#ff80"], "--background"),
        (&["t.obj", "--msaa", "3"], "--msaa"),
        (
            &["t.obj", "--transparent", "--background", "1,1,1"],
            "--transparent",
        ),
        (&["s.toml", "--zoom", "2"], "--zoom"),
        (&["s.toml", "--up", "z"], "--up"),
        (&["-"], "--format"),
        (&["-", "--format", "xyz"], "--format"),
        (&["t.obj", "--format", "obj"], "--format"),
        (&["t.obj", "-o", "-", "--decompose"], "--decompose"),
        (&["t.obj", "-o", "-", "--explain"], "--explain"),
    ];
    for (args, flag) in cases {
        let mut all = vec!["render"];
        all.extend_from_slice(args);
        all.extend(["-o", "out.png"].iter().filter(|_| !args.contains(&"-o")));
        let out = gouraud_piped(&all, dir.path(), b"");
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains(flag),
            "{args:?} names {flag}: {}",
            stderr(&out)
        );
        assert!(
            !dir.path().join("out.png").exists(),
            "{args:?} wrote a file"
        );
        assert!(out.stdout.is_empty(), "{args:?} wrote to standard output");
    }
}
