//! `gouraud report` on a mesh: the level-of-detail ladder (1/64 ... full) of a generated torus
//! knot across the three modes, against the full mesh shaded per fragment in f64, on lavapipe
//! with validation on; the levels a mesh too small to simplify leaves out; and the benchmark
//! of the 70,000-triangle sweep (ignored: `cargo test --release --test mesh_report --
//! --ignored --nocapture`).

mod common;
#[path = "common/knot.rs"]
mod knot;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use common::*;
use serde_json::Value;

fn report(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .arg("report")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .args(extra)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn num(r: &Value, path: &[&str]) -> f64 {
    let mut v = r;
    for key in path {
        v = &v[*key];
    }
    v.as_f64()
        .unwrap_or_else(|| panic!("no number at {path:?} in {r}"))
}

#[test]
fn the_ladder_of_a_model_in_every_mode_with_rmse_and_flip() {
    let (along, around) = (96, 16);
    let full = 2 * along * around;
    let dir = write_scene(
        knot::KNOT_SCENE,
        &[("knot.obj", &knot::torus_knot_obj(along, around))],
    );
    let out = dir.dir.path().join("report");
    let run = report(
        &dir.scene,
        &out,
        &[
            "--quick", "--width", "64", "--height", "64", "--frames", "2",
        ],
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");

    let json = read_json(&out.join("report.json"));
    assert_eq!(json["reference"], "full_mesh_per_fragment");
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 15, "5 levels x 3 modes: {json}");
    let labels = ["1/64", "1/16", "1/4", "1/2", "full"];
    for (level, label) in labels.iter().enumerate() {
        let at: Vec<&Value> = runs.iter().filter(|r| r["level"] == level).collect();
        assert_eq!(at.len(), 3);
        let [flat, smooth, fragment] = [at[0], at[1], at[2]];
        assert_eq!(
            [&flat["mode"], &smooth["mode"], &fragment["mode"]],
            ["flat", "smooth", "fragment"]
        );
        for r in &at {
            assert_eq!(r["tessellation"], *label);
            // The ladder keeps about 1/d of the model's triangles (the simplifier may stop
            // a little above its target).
            let d = [64, 16, 4, 2, 1][level] as f64;
            let t = num(r, &["triangles"]);
            assert!(
                t >= 1.0 && t <= full as f64 / d * 1.1 + 8.0,
                "{label}: {t} triangles of {full}"
            );
            // The geometry a level lost is the same whatever the mode shades it with.
            assert_eq!(r["geometry"], flat["geometry"], "{label}");
            for key in ["heat_map", "flip_map", "image"] {
                let png = out.join(r[key].as_str().unwrap());
                let img = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
                assert_eq!((img.width(), img.height()), (64, 64));
            }
        }
        // Per fragment, the shading against its own level per fragment in f64 is float32
        // alone, by construction: at most a pixel or two where depth or an edge rounds the
        // other way (a coarse level of a tube may cut through itself). Flat's shading is
        // worse than Gouraud's on a curved model.
        assert_eq!(fragment["shading"], fragment["float32"], "{label}");
        assert!(
            num(fragment, &["shading", "over_8"]) <= 2.0 / 4096.0,
            "{label}: {fragment}"
        );
        assert!(
            num(flat, &["shading", "rmse"]) > num(smooth, &["shading", "rmse"]),
            "{label}: flat {flat} smooth {smooth}"
        );
    }
    let of = |mode: &str, level: usize| {
        runs.iter()
            .find(|r| r["mode"] == mode && r["level"] == level)
            .unwrap()
    };
    // The full level is the model itself: no geometry lost, and per fragment the reference
    // up to float32.
    assert_eq!(num(of("flat", 4), &["triangles"]), full as f64);
    assert_eq!(num(of("flat", 4), &["geometry", "rmse"]), 0.0);
    assert!(num(of("fragment", 4), &["rmse"]) < 0.002);
    assert!(num(of("fragment", 4), &["flip_mean"]) < 0.01);
    // Coarser levels lose geometry, and every mode's error (RMSE and FLIP) falls up the
    // ladder.
    assert!(num(of("flat", 0), &["geometry", "rmse"]) > num(of("flat", 3), &["geometry", "rmse"]));
    for mode in ["flat", "smooth", "fragment"] {
        for key in ["rmse", "flip_mean"] {
            assert!(
                num(of(mode, 4), &[key]) < num(of(mode, 0), &[key]),
                "{mode}: {key} does not fall from 1/64 to full"
            );
        }
    }
    let reference = image::open(out.join("reference.png")).unwrap();
    assert_eq!((reference.width(), reference.height()), (64, 64));
    let plot = image::open(out.join("error_vs_time.png")).unwrap();
    assert!(plot.width() > 1000);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for part in [
        "a mesh has no exact surface",
        "| level | triangles |",
        "| 1/64 | 48 |",
        "| full | 3072 |",
        "shading RMSE <= 0.005",
        "| FLIP <= 0.05 |",
    ] {
        assert!(md.contains(part), "report.md lacks {part}:\n{md}");
    }
}

#[test]
fn a_mesh_too_small_to_simplify_reports_the_levels_it_can() {
    // The cube has 12 triangles: no 64th or 16th of them exists.
    let dir = write_scene(
        "[camera]\neye = [2.0, 2.5, 3.0]\ntarget = [0.0, 0.0, 0.0]\n[[light]]\nposition = [2.0, 3.0, 4.0]\n[[object]]\nshape = \"cube\"\n",
        &[],
    );
    let out = dir.dir.path().join("report");
    let run = report(
        &dir.scene,
        &out,
        &[
            "--quick", "--width", "32", "--height", "32", "--frames", "1",
        ],
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let json = read_json(&out.join("report.json"));
    let notes: Vec<&str> = json["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for level in ["1/64", "1/16"] {
        assert!(
            notes
                .iter()
                .any(|n| n.starts_with(&format!("{level} left out"))
                    && n.contains("has 12 triangles")),
            "{notes:?}"
        );
    }
    let runs = json["runs"].as_array().unwrap();
    let labels: Vec<&str> = runs
        .iter()
        .map(|r| r["tessellation"].as_str().unwrap())
        .collect();
    assert_eq!(labels.len() % 3, 0);
    assert_eq!(labels.last(), Some(&"full"));
    assert!(
        !labels.contains(&"1/64") && !labels.contains(&"1/16"),
        "{labels:?}"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("- 1/64 left out: object[0] (cube) has 12 triangles"),
        "{md}"
    );
}

/// The speed target: the 70,000-triangle model's full sweep at 256x256 in under two
/// minutes on lavapipe, `--quick` under 15 s (a benchmark, not a timed test). With
/// GOURAUD_DOCS_IMG=DIR it also writes the plot docs/accuracy.md shows.
#[test]
#[ignore]
fn benchmark_the_sweep_of_a_70k_triangle_model() {
    let dir = write_scene(
        &knot::KNOT_SCENE
            .replace("width = 64", "width = 256")
            .replace("height = 64", "height = 256"),
        &[("knot.obj", &knot::torus_knot_obj(700, 50))],
    );
    for (name, extra) in [("quick", &["--quick"][..]), ("full", &[][..])] {
        let out = dir.dir.path().join(name);
        let started = Instant::now();
        let run = Command::new(env!("CARGO_BIN_EXE_gouraud"))
            .arg("report")
            .arg(&dir.scene)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        let seconds = started.elapsed().as_secs_f64();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        println!("{name}: {seconds:.1} s");
        if let Ok(docs) = std::env::var("GOURAUD_DOCS_IMG")
            && name == "full"
        {
            std::fs::copy(
                out.join("error_vs_time.png"),
                Path::new(&docs).join("accuracy-knot.png"),
            )
            .unwrap();
            std::fs::copy(
                out.join("report.md"),
                Path::new(&docs).join("accuracy-knot.md"),
            )
            .unwrap();
        }
    }
}
