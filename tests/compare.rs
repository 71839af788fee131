//! `gouraud compare A.png B.png`: a golden-image gate with exit status 0 (within the
//! thresholds), 1 (not) and 2 (bad input), on real PNG files.

mod common;

use std::path::Path;

use common::*;
use gouraud::render::RgbImage;

fn save(dir: &Path, name: &str, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) {
    RgbImage::from_fn(w, h, |x, y| image::Rgb(f(x, y)))
        .save(dir.join(name))
        .unwrap();
}

/// A folder with: a.png, a copy, b.png (one 8x8 block off by 40 levels in green), black and
/// white fields, and a picture of another size.
fn pictures() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = |x: u32, y: u32| [(x * 2) as u8, (y * 3) as u8, 90];
    save(d, "a.png", 96, 64, base);
    save(d, "a-copy.png", 96, 64, base);
    save(d, "b.png", 96, 64, |x, y| {
        let mut p = base(x, y);
        if (40..48).contains(&x) && (20..28).contains(&y) {
            p[1] += 40;
        }
        p
    });
    save(d, "black.png", 96, 64, |_, _| [0, 0, 0]);
    save(d, "white.png", 96, 64, |_, _| [255, 255, 255]);
    save(d, "small.png", 64, 48, base);
    dir
}

fn compare(dir: &Path, args: &[&str]) -> std::process::Output {
    let mut all = vec!["compare"];
    all.extend_from_slice(args);
    gouraud(&all, dir)
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn identical_pictures_pass_and_different_ones_fail_without_a_threshold() {
    let dir = pictures();
    let d = dir.path();
    let same = compare(d, &["a.png", "a-copy.png"]);
    assert_eq!(same.status.code(), Some(0), "{}", stderr(&same));
    for metric in ["flip", "rmse", "max"] {
        let differ = compare(d, &["a.png", "b.png", "--metric", metric]);
        assert_eq!(
            differ.status.code(),
            Some(1),
            "{metric}: {}",
            stderr(&differ)
        );
        assert!(
            stderr(&differ).contains("b.png against a.png: not within the threshold"),
            "{}",
            stderr(&differ)
        );
    }
}

#[test]
fn thresholds_gate_by_mean_percentile_and_max() {
    let dir = pictures();
    let d = dir.path();
    // 64 of 6144 pixels off by 40 levels in one channel: max 40, RMSE 40 sqrt(64 / 18432)
    // / 255.
    let max = compare(
        d,
        &["a.png", "b.png", "--metric", "max", "--threshold", "40"],
    );
    assert_eq!(max.status.code(), Some(0), "{}", stderr(&max));
    let max = compare(
        d,
        &["a.png", "b.png", "--metric", "max", "--threshold", "39"],
    );
    assert_eq!(max.status.code(), Some(1));
    let rmse = compare(d, &["a.png", "b.png", "--metric", "rmse", "--json"]);
    let expected = 40.0 * (64.0f64 / 18432.0).sqrt() / 255.0;
    let value = json(&rmse)["value"].as_f64().unwrap();
    assert!((value - expected).abs() < 1e-12, "{value} vs {expected}");

    // FLIP, wgpu style: the mean passes a loose bound, the 99th percentile (in the block)
    // does not pass a tight one.
    let flip = compare(
        d,
        &[
            "a.png",
            "b.png",
            "--threshold",
            "0.05",
            "--percentile",
            "0.99:0.01",
            "--json",
        ],
    );
    assert_eq!(flip.status.code(), Some(1), "{}", stderr(&flip));
    let j = json(&flip);
    assert_eq!(j["checks"][0]["kind"], "mean");
    assert_eq!(j["checks"][0]["passed"], true);
    assert_eq!(j["checks"][1]["kind"], "percentile");
    assert_eq!(j["checks"][1]["passed"], false);
    assert_eq!(j["passed"], false);
    let mean = j["flip_mean"].as_f64().unwrap();
    assert!(mean > 0.0 && mean < 0.05, "{mean}");
    let loose = compare(
        d,
        &[
            "a.png",
            "b.png",
            "--threshold",
            "0.05",
            "--percentile",
            "0.99:1",
        ],
    );
    assert_eq!(loose.status.code(), Some(0), "{}", stderr(&loose));
}

#[test]
fn black_against_white_is_flip_evaluator_s_figure() {
    // flip-evaluator 1.7 (tests/flip.rs has the provenance): 0.967325 for a 96x64 black
    // reference and white test.
    let dir = pictures();
    let o = compare(
        dir.path(),
        &["black.png", "white.png", "--threshold", "1", "--json"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mean = json(&o)["value"].as_f64().unwrap();
    assert!((mean - 0.967325).abs() < 1e-3, "{mean}");
}

#[test]
fn the_heat_map_is_written() {
    let dir = pictures();
    let d = dir.path();
    for (metric, name) in [("flip", "flip.png"), ("max", "levels.png")] {
        let o = compare(
            d,
            &[
                "a.png",
                "b.png",
                "--metric",
                metric,
                "--threshold",
                "255",
                "--heat",
                name,
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let heat = image::open(d.join(name)).unwrap().into_rgb8();
        assert_eq!(heat.dimensions(), (96, 64));
        // Where the pictures agree the two maps are dark; inside the block they are not.
        let (inside, outside) = (heat.get_pixel(44, 24).0, heat.get_pixel(5, 5).0);
        let sum = |p: [u8; 3]| p.iter().map(|&c| c as u32).sum::<u32>();
        assert!(
            sum(inside) > sum(outside) + 60,
            "{metric}: {inside:?} vs {outside:?}"
        );
    }
}

#[test]
fn bad_input_exits_2_and_says_why() {
    let dir = pictures();
    let d = dir.path();
    let sizes = compare(d, &["a.png", "small.png"]);
    assert_eq!(sizes.status.code(), Some(2));
    let e = stderr(&sizes);
    assert!(
        e.contains("a.png is 96x64") && e.contains("small.png is 64x48"),
        "{e}"
    );
    std::fs::write(d.join("broken.png"), b"not a png").unwrap();
    for missing in ["nowhere.png", "broken.png"] {
        let o = compare(d, &["a.png", missing]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("{missing}: cannot read the picture")),
            "{}",
            stderr(&o)
        );
    }
    for bad in [
        &[
            "a.png",
            "b.png",
            "--metric",
            "rmse",
            "--percentile",
            "0.5:0.1",
        ][..],
        &["a.png", "b.png", "--percentile", "1.5:0.1"][..],
        &["a.png", "b.png", "--percentile", "0.5"][..],
        &["a.png", "b.png", "--threshold", "-1"][..],
    ] {
        let o = compare(d, bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
}
