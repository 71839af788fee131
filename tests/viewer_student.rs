//! `gouraud-view --shader STUDENT.vert` under Xvfb (tests/xvfb has the harness), the
//! validation layer on in the viewer and in its worker: a correct lab shader draws the
//! lecture's picture within `gouraud check`'s tolerance, with the same (orbited) camera, and
//! the difference pane is |lecture − yours| × 16 of the two panes, worked out here; a wrong
//! one differs where its mistake says; a syntax error or a refusal is a grey pane and the
//! student's FILE:LINE:COL message (standard error is the panel's text for a script); a
//! rewrite of the file while the viewer runs is picked up both ways; an endless loop is
//! stopped at --shader-timeout with the viewer going on.

mod common;
mod xvfb;

use std::path::Path;
use std::time::{Duration, Instant};

use common::lab::{CORRECT, endless_loop, mistake};
use image::RgbImage;
use xvfb::*;

/// A sphere lit from the upper right (its left side in shadow: where N·L < 0), a cube
/// beside it, the light in world space so that the orbit moves the highlight.
const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 320
height = 240
background = [0.05, 0.1, 0.15]
[camera]
eye = [0.0, 0.8, 5.0]
target = [0.3, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 40.0
near = 0.5
far = 50.0
[shading]
normals = "vertex"
[[light]]
position = [3.0, 2.0, 1.0]
space = "world"
color = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
stacks = 12
slices = 16
material = { ka = [0.3, 0.1, 0.1], kd = [0.7, 0.2, 0.2], ks = [0.8, 0.8, 0.8], shininess = 40.0 }
[[object]]
shape = "cube"
translate = [1.6, 0.0, -0.5]
rotate = [15.0, 30.0, 0.0]
scale = [0.5, 0.5, 0.5]
material = { ka = [0.1, 0.1, 0.3], kd = [0.2, 0.3, 0.8], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
"#;

/// The window: three panes of 200 x 300.
const W: u32 = 600;
const H: u32 = 300;
const PANE: u32 = W / 3;
/// The rows the panes' labels may cover.
const LABELS: u32 = 24;
/// What a pane without the student's picture shows (student.rs NO_PICTURE_GREY).
const GREY: u8 = 96;

/// Pane `i` of the window, below the labels.
fn pane(image: &RgbImage, i: u32) -> RgbImage {
    image::imageops::crop_imm(image, i * PANE, LABELS, PANE, H - LABELS).to_image()
}

/// Pixels more than one level apart in some channel, and the largest difference.
fn beyond_one_level(a: &RgbImage, b: &RgbImage) -> (usize, u8) {
    assert_eq!(a.dimensions(), b.dimensions());
    let mut beyond = 0;
    let mut max = 0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = channel_diff(p, q);
        max = max.max(d);
        if d > 1 {
            beyond += 1;
        }
    }
    (beyond, max)
}

/// `gouraud check`'s tolerance (docs/shaders.md): every pixel within one level except at
/// most 0.25% of them.
fn within_check_tolerance(a: &RgbImage, b: &RgbImage) -> bool {
    let (beyond, _) = beyond_one_level(a, b);
    beyond as f64 <= 0.0025 * f64::from(a.width() * a.height())
}

/// Whether every pixel of `image` is the no-picture grey.
fn is_grey(image: &RgbImage) -> bool {
    image
        .pixels()
        .all(|p| p.0.iter().all(|&c| c.abs_diff(GREY) <= 1))
}

struct Setup {
    dir: common::SceneDir,
    shader: std::path::PathBuf,
}

fn setup(shader: &str) -> Setup {
    let dir = common::write_scene(SCENE, &[("student.vert", shader)]);
    let shader = dir.dir.path().join("student.vert");
    Setup { dir, shader }
}

/// The viewer with `--shader` for `frames` frames, its screenshot and standard error.
fn shot(x: &Xvfb, s: &Setup, extra: &[&str]) -> (RgbImage, String) {
    let out_png = s.dir.dir.path().join("shot.png");
    let mut cmd = x.viewer();
    cmd.arg(&s.dir.scene)
        .arg("--shader")
        .arg(&s.shader)
        .args(["--size", &format!("{W}x{H}"), "--position", "0,0"])
        .arg("--screenshot")
        .arg(&out_png)
        .args(extra);
    let out = run_to_end(cmd);
    let image = load(&out_png);
    assert_eq!(image.dimensions(), (W, H));
    (image, String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_correct_shader_draws_the_lecture_s_picture_and_a_black_difference() {
    let Some(x) = Xvfb::start() else { return };
    let s = setup(CORRECT);
    // Orbited: the student's pane must follow the one camera.
    let (image, stderr) = shot(&x, &s, &["--frames", "3", "--orbit", "40"]);
    assert!(
        stderr.contains("loaded the student's shader") && !stderr.contains("no picture"),
        "{stderr}"
    );
    let (lecture, yours, diff) = (pane(&image, 0), pane(&image, 1), pane(&image, 2));
    let bg = background(&lecture);
    assert!(
        coverage(&lecture, bg) > 5000,
        "the lecture's pane shows the scene"
    );
    assert!(
        coverage(&yours, bg) > 5000,
        "the student's pane shows the scene"
    );
    let (beyond, max) = beyond_one_level(&lecture, &yours);
    assert!(
        within_check_tolerance(&lecture, &yours),
        "the student's pane is the lecture's within the check's tolerance: {beyond} pixels \
         beyond one level, up to {max}"
    );
    // The difference pane: |lecture − yours| × 16 of the two panes, clamped.
    let mut off = 0;
    for ((l, y), d) in lecture.pixels().zip(yours.pixels()).zip(diff.pixels()) {
        for c in 0..3 {
            let expected = (u16::from(l[c].abs_diff(y[c])) * 16).min(255) as u8;
            if d[c].abs_diff(expected) > 1 {
                off += 1;
            }
        }
    }
    assert!(
        off <= 12,
        "{off} channels of the difference pane are not |a − b| × 16"
    );
    let lit = diff
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c > 16))
        .count();
    assert!(
        lit as f64 <= 0.0025 * f64::from(PANE * (H - LABELS)),
        "the difference pane is black but for rounding: {lit} pixels above one level"
    );
}

#[test]
fn a_shader_without_max_0_n_dot_l_darkens_the_side_in_shadow_only() {
    let Some(x) = Xvfb::start() else { return };
    let wrong = mistake("if (dot(L, NormSCO) > 0)\n        colRes", "colRes");
    let s = setup(&wrong);
    let (image, _) = shot(&x, &s, &["--frames", "2"]);
    let (lecture, yours, diff) = (pane(&image, 0), pane(&image, 1), pane(&image, 2));
    let bg = background(&lecture);
    let mut differing = 0;
    for (l, y) in lecture.pixels().zip(yours.pixels()) {
        if channel_diff(l, y) > 1 {
            differing += 1;
            // A negative diffuse term only takes light away.
            assert!(
                (0..3).all(|c| y[c] <= l[c].saturating_add(1)),
                "yours {y:?} is brighter than the lecture's {l:?}"
            );
        }
    }
    assert!(
        differing > 1000,
        "the shadowed side differs: {differing} pixels"
    );
    // The lit side, where N·L > 0, is the lecture's: most of the scene still matches.
    let matching = coverage(&lecture, bg) - differing;
    assert!(matching > 1000, "the lit side matches: {matching} pixels");
    let bright = diff
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c >= 64))
        .count();
    assert!(
        bright > 1000,
        "the difference pane shows it: {bright} pixels"
    );
}

/// 1-based line and column of `needle`'s first occurrence.
fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).expect("needle");
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = at - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

#[test]
fn a_syntax_error_and_a_refusal_are_a_grey_pane_and_the_message() {
    let Some(x) = Xvfb::start() else { return };
    let typo = CORRECT.replace("vec3 L = normalize(", "vec3 L = normalise(");
    let (line, col) = line_col(&typo, "normalise(");
    let s = setup(&typo);
    let (image, stderr) = shot(&x, &s, &["--frames", "2"]);
    let at = format!("student.vert:{line}:{col}:");
    assert!(
        stderr.contains(&at) && stderr.contains("normalise"),
        "the message names {at}: {stderr}"
    );
    let lecture = pane(&image, 0);
    assert!(
        coverage(&lecture, background(&lecture)) > 5000,
        "the lecture's pane keeps drawing"
    );
    // Below the message's lines, the student's pane and the difference are grey.
    let bottom =
        |i: u32| image::imageops::crop_imm(&image, i * PANE, H - 100, PANE, 100).to_image();
    assert!(
        is_grey(&bottom(1)),
        "the student's pane shows it has no picture"
    );
    assert!(is_grey(&bottom(2)), "so does the difference pane");

    // A shader without the specular names, for a scene whose materials have ks: refused by
    // name, as `gouraud check` refuses it.
    let no_specular = CORRECT
        .replace("in vec3 matspec;\n", "")
        .replace("in float matshin;\n", "")
        .replace(
            " + Especular(NormSCO, L, vertSCO, colorFocus)",
            "",
        )
        .replace(
            "vec3 Especular(vec3 NormSCO, vec3 L, vec4 vertSCO, vec3 colFocus) {",
            "vec3 Unused(vec3 NormSCO, vec3 L, vec4 vertSCO, vec3 colFocus, vec3 matspec, float matshin) {",
        );
    std::fs::write(&s.shader, no_specular).unwrap();
    let (image, stderr) = shot(&x, &s, &["--frames", "2"]);
    assert!(
        stderr.contains("it needs `matspec`") && stderr.contains("student.vert"),
        "the refusal names what is missing: {stderr}"
    );
    // The message's lines cover much of the student's pane here; the difference is grey.
    assert!(is_grey(&pane(&image, 2)), "no difference is shown");
    let yours = pane(&image, 1);
    let grey = yours
        .pixels()
        .filter(|p| p.0.iter().all(|&c| c.abs_diff(GREY) <= 1))
        .count();
    assert!(
        grey as f64 > 0.6 * f64::from(PANE * (H - LABELS)),
        "{grey} grey pixels"
    );
}

#[test]
fn a_rewritten_file_is_reloaded_broken_then_fixed() {
    let Some(x) = Xvfb::start() else { return };
    let s = setup(CORRECT);
    let first = s.dir.dir.path().join("first.png");
    let mut cmd = x.viewer();
    cmd.arg(&s.dir.scene)
        .arg("--shader")
        .arg(&s.shader)
        .args(["--size", &format!("{W}x{H}"), "--position", "0,0"])
        .args(["--frames", "2", "--hold", "--screenshot"])
        .arg(&first);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the first frame", |_| first.exists());
    let first_img = load(&first);
    assert!(within_check_tolerance(
        &pane(&first_img, 0),
        &pane(&first_img, 1)
    ));

    let broken = CORRECT.replace(
        "gl_Position = proj * vertSCO;",
        "gl_Position = proj * vertSCO",
    );
    std::fs::write(&s.shader, &broken).unwrap();
    viewer.wait_for("the error", |v| {
        v.has_line("reloaded") || v.has_line("the student's pane has no picture")
    });
    viewer.wait_for("the error's place", |v| {
        v.stderr().lines().any(|l| {
            l.contains("student.vert:")
                && l.split(':')
                    .nth(2)
                    .is_some_and(|n| n.parse::<u32>().is_ok())
        })
    });
    window_until(&x, s.dir.dir.path(), "the grey pane", |w| {
        is_grey(&image::imageops::crop_imm(w, PANE, H - 100, PANE, 100).to_image())
    });

    std::fs::write(&s.shader, CORRECT).unwrap();
    viewer.wait_for("the reload", |v| {
        v.has_line("reloaded the student's shader")
    });
    window_until(&x, s.dir.dir.path(), "the student's picture again", |w| {
        within_check_tolerance(&pane(w, 0), &pane(w, 1)) && !is_grey(&pane(w, 1))
    });
    viewer.finish();
}

/// X screenshots of the window until `ok` holds of one (presentation is asynchronous).
fn window_until(x: &Xvfb, dir: &Path, what: &str, ok: impl Fn(&RgbImage) -> bool) {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let area = window_area(&x.screenshot(dir), W, H);
        if ok(&area) {
            return;
        }
        if Instant::now() > deadline {
            area.save(dir.join("last-window.png")).unwrap();
            panic!(
                "the window never showed {what} (last: {})",
                dir.join("last-window.png").display()
            );
        }
        std::thread::sleep(Duration::from_millis(250));
    }
}

#[test]
fn an_endless_loop_is_stopped_at_the_timeout_and_the_viewer_goes_on() {
    let Some(x) = Xvfb::start() else { return };
    // lavapipe bounds a loop's iterations, so the endless loop is one that takes too long
    // (tests/check.rs): the bound's worth at each of a fine sphere's 130,000 vertices.
    let looping = endless_loop();
    let fine = SCENE
        .replace("stacks = 12", "stacks = 256")
        .replace("slices = 16", "slices = 512");
    let dir = common::write_scene(&fine, &[("student.vert", &looping)]);
    let s = Setup {
        shader: dir.dir.path().join("student.vert"),
        dir,
    };
    let started = Instant::now();
    let (image, stderr) = shot(&x, &s, &["--frames", "3", "--shader-timeout", "1"]);
    let took = started.elapsed();
    assert!(
        stderr.contains("did not finish drawing a frame in 1 s"),
        "the pane says why: {stderr}"
    );
    // Stopped once, not waited for at every frame.
    assert_eq!(stderr.matches("did not finish").count(), 1, "{stderr}");
    assert!(took < Duration::from_secs(60), "took {took:?}");
    let lecture = pane(&image, 0);
    assert!(coverage(&lecture, background(&lecture)) > 5000);
    let bottom = image::imageops::crop_imm(&image, PANE, H - 100, PANE, 100).to_image();
    assert!(is_grey(&bottom), "the student's pane has no picture");
}

/// The processes whose parent is `pid` (from /proc), and whether each is still alive (not
/// gone, not a zombie).
#[cfg(target_os = "linux")]
fn children(pid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: comm may hold spaces, so read after its ')'.
        let Some(after) = stat.rfind(')').map(|i| &stat[i + 2..]) else {
            continue;
        };
        let mut fields = after.split(' ');
        let (state, ppid) = (fields.next(), fields.next());
        if ppid == Some(&pid.to_string()) && state != Some("Z") {
            out.push(entry.file_name().to_string_lossy().parse().unwrap());
        }
    }
    out
}

#[cfg(target_os = "linux")]
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|s| s.rfind(')').is_some_and(|i| !s[i + 2..].starts_with('Z')))
}

#[cfg(target_os = "linux")]
#[test]
fn a_viewer_killed_mid_frame_takes_its_worker_with_it() {
    let Some(x) = Xvfb::start() else { return };
    // The slow frame of the timeout test, with a timeout that does not end it: the worker is
    // drawing when the viewer is killed, so it reads no closed input for a while.
    let looping = endless_loop();
    let fine = SCENE
        .replace("stacks = 12", "stacks = 256")
        .replace("slices = 16", "slices = 512");
    let dir = common::write_scene(&fine, &[("student.vert", &looping)]);
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .arg("--shader")
        .arg(dir.dir.path().join("student.vert"))
        .args(["--size", &format!("{W}x{H}"), "--frames", "2"])
        .args(["--shader-timeout", "300"]);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the shader's load", |v| {
        v.has_line("loaded the student's shader")
    });
    let pid = viewer.pid();
    let deadline = Instant::now() + PATIENCE;
    let worker = loop {
        if let Some(&w) = children(pid).first() {
            break w;
        }
        assert!(Instant::now() < deadline, "no worker process");
        std::thread::sleep(Duration::from_millis(50));
    };
    // Killed by its pid should the test fail (an orphan would draw on for minutes).
    struct KillOnDrop(u32);
    impl Drop for KillOnDrop {
        fn drop(&mut self) {
            if alive(self.0) {
                let _ = std::process::Command::new("kill")
                    .args(["-9", &self.0.to_string()])
                    .status();
            }
        }
    }
    let _guard = KillOnDrop(worker);
    // Its scene prepared: the worker is drawing (the slow frame takes far longer).
    viewer.wait_for("the worker's preparation", |v| {
        v.has_line("the student's worker prepared the scene")
    });
    std::thread::sleep(Duration::from_millis(500));
    assert!(alive(worker));
    viewer.kill();
    let killed = Instant::now();
    while alive(worker) {
        assert!(
            killed.elapsed() < Duration::from_secs(2),
            "the worker outlived its viewer"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_shader_file_not_there_yet_is_said_then_drawn_once_it_is_written() {
    let Some(x) = Xvfb::start() else { return };
    let dir = common::write_scene(SCENE, &[]);
    let shader = dir.dir.path().join("later.vert");
    let first = dir.dir.path().join("first.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .arg("--shader")
        .arg(&shader)
        .args(["--size", &format!("{W}x{H}"), "--position", "0,0"])
        .args(["--frames", "2", "--hold", "--screenshot"])
        .arg(&first);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the first frame", |_| first.exists());
    assert!(
        viewer.has_line("later.vert: cannot read"),
        "{}",
        viewer.stderr()
    );
    assert!(is_grey(&pane(&load(&first), 2)));
    std::fs::write(&shader, CORRECT).unwrap();
    viewer.wait_for("the reload", |v| {
        v.has_line("reloaded the student's shader")
    });
    window_until(&x, dir.dir.path(), "the student's picture", |w| {
        within_check_tolerance(&pane(w, 0), &pane(w, 1)) && !is_grey(&pane(w, 1))
    });
    viewer.finish();
}

#[test]
fn a_fragment_shader_of_the_students_own_is_used_with_frag() {
    let Some(x) = Xvfb::start() else { return };
    let s = setup(CORRECT);
    // The colour's channels swapped: the student's pane is the lecture's, blue for red.
    let frag = s.dir.dir.path().join("student.frag");
    std::fs::write(
        &frag,
        "#version 330 core\nin vec3 fcolor;\nout vec4 FragColor;\nvoid main() {\n    \
         FragColor = vec4(fcolor.bgr, 1.0);\n}\n",
    )
    .unwrap();
    let (image, stderr) = shot(&x, &s, &["--frames", "2", "--frag", frag.to_str().unwrap()]);
    assert!(!stderr.contains("no picture"), "{stderr}");
    let lecture = pane(&image, 0);
    let bg = image::Rgb(background(&lecture));
    // The background is the render pass's clear, no fragment shader's.
    let mut swapped = pane(&image, 1);
    for p in swapped.pixels_mut() {
        if channel_diff(p, &bg) > 1 {
            p.0 = [p[2], p[1], p[0]];
        }
    }
    assert!(
        within_check_tolerance(&lecture, &swapped),
        "yours, its channels swapped back, is the lecture's: {:?}",
        beyond_one_level(&lecture, &swapped)
    );
    assert!(
        !within_check_tolerance(&lecture, &pane(&image, 1)),
        "the swap shows"
    );
}

#[test]
fn a_shader_timeout_too_long_for_a_duration_is_bad_input_naming_the_option() {
    let Some(x) = Xvfb::start() else { return };
    let s = setup(CORRECT);
    for timeout in ["1e20", "inf", "nan", "0", "-1", "1e-300"] {
        let out = x
            .viewer()
            .arg(&s.dir.scene)
            .arg("--shader")
            .arg(&s.shader)
            .args(["--frames", "1", &format!("--shader-timeout={timeout}")])
            .stdin(std::process::Stdio::null())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{timeout}: {stderr}");
        assert!(
            stderr.contains("--shader-timeout") && stderr.contains("must be a number of seconds"),
            "{timeout}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{timeout}: {stderr}");
    }
}

/// A box OBJ of half-sizes `(hx, hy, hz)` about the origin.
fn box_obj(hx: f64, hy: f64, hz: f64) -> String {
    let mut obj = String::new();
    for (px, py, pz) in [
        (-1.0, -1.0, -1.0),
        (1.0, -1.0, -1.0),
        (1.0, 1.0, -1.0),
        (-1.0, 1.0, -1.0),
        (-1.0, -1.0, 1.0),
        (1.0, -1.0, 1.0),
        (1.0, 1.0, 1.0),
        (-1.0, 1.0, 1.0),
    ] {
        obj.push_str(&format!("v {} {} {}\n", hx * px, hy * py, hz * pz));
    }
    obj.push_str("f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n");
    obj
}

#[test]
fn a_rewritten_mesh_file_reaches_the_student_s_pane_too() {
    let Some(x) = Xvfb::start() else { return };
    let scene = SCENE.replace(
        "shape = \"sphere\"\nstacks = 12\nslices = 16",
        "mesh = \"m.obj\"",
    );
    assert_ne!(scene, SCENE);
    let dir = common::write_scene(
        &scene,
        &[
            ("student.vert", CORRECT),
            ("m.obj", &box_obj(0.4, 0.4, 0.4)),
        ],
    );
    let s = Setup {
        shader: dir.dir.path().join("student.vert"),
        dir,
    };
    let first = s.dir.dir.path().join("first.png");
    let mut cmd = x.viewer();
    cmd.arg(&s.dir.scene)
        .arg("--shader")
        .arg(&s.shader)
        .args(["--size", &format!("{W}x{H}"), "--position", "0,0"])
        .args(["--frames", "2", "--hold", "--screenshot"])
        .arg(&first);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the first frame", |_| first.exists());
    let first_img = load(&first);
    assert!(within_check_tolerance(
        &pane(&first_img, 0),
        &pane(&first_img, 1)
    ));

    // The worker's standard output is its standard error: a stray line printed in it (a
    // driver's, a layer's) is not read as an answer.
    #[cfg(target_os = "linux")]
    {
        let worker = *children(viewer.pid()).first().expect("a worker process");
        let fd = |n: u32| std::fs::read_link(format!("/proc/{worker}/fd/{n}")).unwrap();
        assert_eq!(fd(1), fd(2));
    }

    // A box twice as wide and tall under the same scene text.
    std::fs::write(s.dir.dir.path().join("m.obj"), box_obj(0.9, 0.9, 0.4)).unwrap();
    viewer.wait_for("the reload", |v| v.has_line("gouraud-view: reloaded"));
    window_until(&x, s.dir.dir.path(), "the new box in both panes", |w| {
        let lecture = pane(w, 0);
        beyond_one_level(&lecture, &pane(&first_img, 0)).0 > 2000
            && within_check_tolerance(&lecture, &pane(w, 1))
    });
    viewer.finish();
}

#[test]
fn a_slow_preparation_is_not_counted_against_the_shader_timeout() {
    let Some(x) = Xvfb::start() else { return };
    // A box in an OBJ with a million vertices no face uses: reading the file takes the
    // worker far longer than the timeout, drawing the box far less.
    let mut obj = box_obj(0.5, 0.5, 0.5);
    obj.push_str(&"v 0 0 0\n".repeat(1_000_000));
    let scene = SCENE.replace(
        "shape = \"sphere\"\nstacks = 12\nslices = 16",
        "mesh = \"m.obj\"",
    );
    let dir = common::write_scene(&scene, &[("student.vert", CORRECT), ("m.obj", &obj)]);
    let s = Setup {
        shader: dir.dir.path().join("student.vert"),
        dir,
    };
    let (image, stderr) = shot(&x, &s, &["--frames", "2", "--shader-timeout", "0.5"]);
    assert!(!stderr.contains("did not finish"), "{stderr}");
    assert!(
        within_check_tolerance(&pane(&image, 0), &pane(&image, 1)),
        "{stderr}"
    );
}
