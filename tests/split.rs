//! `gouraud render --split` as a user runs it: each pane is byte for byte the PNG
//! `gouraud render --mode M` writes at the pane's size, the difference pane is
//! |smooth − fragment| × 16 of those two, worked here, and `--labels` adds a strip above the
//! panes without touching them.

mod common;

use common::*;
use gouraud::figure::split::{LABEL, STRIP};
use gouraud::figure::text::OUTLINE;
use image::RgbImage;

/// A coarse sphere with a sharp highlight: the three modes differ.
const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 320
height = 240
[camera]
eye = [0.3, 0.4, 3.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
[[light]]
position = [2.0, 2.0, 3.0]
color = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
stacks = 8
slices = 12
material = { ka = [0.1, 0.1, 0.4], kd = [0.2, 0.2, 0.6], ks = [0.8, 0.8, 0.8], shininess = 60.0 }
"#;

fn render(dir: &std::path::Path, args: &[&str]) -> RgbImage {
    let mut all = vec!["render", "scene.toml", "-o", "out.png"];
    all.extend_from_slice(args);
    let o = gouraud(&all, dir);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let image = image::open(dir.join("out.png")).unwrap().to_rgb8();
    std::fs::remove_file(dir.join("out.png")).unwrap();
    image
}

fn crop(image: &RgbImage, x: u32, y: u32, w: u32, h: u32) -> RgbImage {
    image::imageops::crop_imm(image, x, y, w, h).to_image()
}

#[test]
fn each_pane_is_the_single_render_of_its_mode_and_labels_sit_above_them() {
    let dir = write_scene(SCENE, &[]);
    let root = dir.dir.path();
    let (w, h) = (72u32, 54u32);
    let size = ["--width", "72", "--height", "54"];
    let single = |mode: &str| {
        let mut args = size.to_vec();
        args.extend_from_slice(&["--mode", mode]);
        render(root, &args)
    };
    let (flat, smooth, fragment) = (single("flat"), single("smooth"), single("fragment"));
    let mut args = size.to_vec();
    args.extend_from_slice(&["--split", "fragment,flat,diff,smooth"]);
    let split = render(root, &args);
    assert_eq!(split.dimensions(), (4 * w, h), "no gap, no strip");
    assert_eq!(crop(&split, 0, 0, w, h), fragment);
    assert_eq!(crop(&split, w, 0, w, h), flat);
    assert_eq!(crop(&split, 3 * w, 0, w, h), smooth);
    let diff = crop(&split, 2 * w, 0, w, h);
    for (x, y, p) in diff.enumerate_pixels() {
        let (a, b) = (smooth.get_pixel(x, y), fragment.get_pixel(x, y));
        for c in 0..3 {
            let want = (u32::from(a[c].abs_diff(b[c])) * 16).min(255) as u8;
            assert_eq!(p[c], want, "diff at {x},{y}");
        }
    }
    assert!(
        diff.pixels().any(|p| p.0 != [0, 0, 0]),
        "the highlight differs"
    );
    // Labelled: the same panes under a strip holding only the strip, its text and outline.
    args.push("--labels");
    let labelled = render(root, &args);
    let strip = labelled.height() - h;
    assert!(strip >= 10, "a strip of {strip} rows");
    assert_eq!(crop(&labelled, 0, strip, 4 * w, h), split);
    for (x, y, p) in labelled.enumerate_pixels().filter(|&(_, y, _)| y < strip) {
        assert!([STRIP, LABEL, OUTLINE].contains(&p.0), "{x},{y}: {:?}", p.0);
    }
    for pane in 0..4 {
        assert!(
            (pane * w..(pane + 1) * w)
                .any(|x| (0..strip).any(|y| labelled.get_pixel(x, y).0 == LABEL)),
            "pane {pane} has a label"
        );
    }
}

#[test]
fn bad_splits_are_bad_input_and_write_nothing() {
    let dir = write_scene(SCENE, &[]);
    let root = dir.dir.path();
    for (args, says) in [
        (
            vec!["--split", "flat,gouraud"],
            "flat, smooth, fragment, diff",
        ),
        (vec!["--split", "flat,flat"], "each at most once"),
        (vec!["--split", "flat,smooth", "--mode", "flat"], "--mode"),
        (vec!["--labels"], "--split"),
    ] {
        let mut all = vec!["render", "scene.toml", "-o", "out.png"];
        all.extend_from_slice(&args);
        let o = gouraud(&all, root);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!root.join("out.png").exists());
    }
}
