//! `--lang` as a student in the lecture's course uses it: `gouraud probe --lang ca` prints the
//! lecture's own Catalan terms, the locale's environment picks the language where `--lang`
//! is not given (English otherwise), JSON keys stay English, tiny values print in scientific
//! notation, and `render --split --labels --lang ca` changes only the labels' strip.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `gouraud ARGS` in the crate's folder with the locale variables given (and no others).
fn run(args: &[&str], locale: &[(&str, &str)]) -> String {
    let mut command = Command::new(env!("CARGO_BIN_EXE_gouraud"));
    command
        .args(args)
        .current_dir(root())
        .env("GOURAUD_VALIDATION", "1");
    for name in ["LC_ALL", "LC_MESSAGES", "LANG"] {
        command.env_remove(name);
    }
    for (name, value) in locale {
        command.env(name, value);
    }
    let out = command.output().expect("run gouraud");
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    String::from_utf8(out.stdout).unwrap()
}

const SCENE: &str = "examples/large-face-highlight-coarse.toml";

#[test]
fn the_probe_speaks_the_lectures_catalan() {
    let smooth = run(&["probe", SCENE, "--pixel", "160,160", "--lang", "ca"], &[]);
    for term in [
        "llum ambient",
        "reflexió difosa",
        "especular",
        "focus 0",
        "sombreig de Gouraud",
        "normal per vèrtex",
        "vèrtex 2, l'últim",
    ] {
        assert!(smooth.contains(term), "{term:?} in:\n{smooth}");
    }
    let flat = run(
        &[
            "probe",
            "examples/flat.toml",
            "--pixel",
            "100,100",
            "--lang",
            "ca",
        ],
        &[],
    );
    assert!(flat.contains("sombreig pla"), "{flat}");
    let faces = run(
        &[
            "probe",
            "examples/cube-face-normals.toml",
            "--pixel",
            "160,160",
            "--lang",
            "ca",
        ],
        &[],
    );
    assert!(faces.contains("normal per cara"), "{faces}");
    // The lecture's 0.5 · 0.2955⁵⁰ is 1.7·10⁻²⁷ (docs/teaching.md), not 0.000000.
    assert!(smooth.contains("1.7e-27"), "{smooth}");
    let spanish = run(&["probe", SCENE, "--pixel", "160,160", "--lang", "es"], &[]);
    for term in [
        "luz ambiente",
        "reflexión difusa",
        "foco 0",
        "sombreado de Gouraud",
    ] {
        assert!(spanish.contains(term), "{term:?} in:\n{spanish}");
    }
}

#[test]
fn the_locale_picks_the_language_and_json_stays_english() {
    let args = ["probe", SCENE, "--pixel", "160,160"];
    let english = run(&args, &[]);
    assert!(english.contains("light 0: L = "), "{english}");
    assert_eq!(run(&args, &[("LANG", "fr_FR.UTF-8")]), english);
    assert_eq!(run(&args, &[("LANG", "C")]), english);
    let catalan = run(&args, &[("LANG", "ca_ES.UTF-8")]);
    assert!(catalan.contains("focus 0: L = "), "{catalan}");
    // LC_ALL before LC_MESSAGES before LANG; --lang before all of them.
    assert_eq!(
        run(&args, &[("LC_ALL", "ca_ES.UTF-8"), ("LANG", "es_ES.UTF-8")]),
        catalan
    );
    assert_eq!(
        run(&args, &[("LC_MESSAGES", "ca"), ("LANG", "es_ES.UTF-8")]),
        catalan
    );
    let mut forced = args.to_vec();
    forced.extend(["--lang", "en"]);
    assert_eq!(run(&forced, &[("LC_ALL", "ca_ES.UTF-8")]), english);
    let mut json = args.to_vec();
    json.push("--json");
    assert_eq!(
        run(&json, &[("LC_ALL", "ca_ES.UTF-8")]),
        run(&json, &[]),
        "JSON is the same in every language"
    );
}

#[test]
fn catalan_labels_change_only_the_strip() {
    let dir = tempfile::tempdir().unwrap();
    let png = |lang: &str| {
        let out = dir.path().join(format!("{lang}.png"));
        run(
            &[
                "render",
                SCENE,
                "--split",
                "flat,smooth,diff",
                "--labels",
                "--width",
                "96",
                "--height",
                "64",
                "--lang",
                lang,
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        image::open(out).unwrap().to_rgb8()
    };
    let (en, ca) = (png("en"), png("ca"));
    assert_eq!(en.dimensions(), ca.dimensions());
    let strip = en.height() - 64;
    let mut strip_differs = false;
    for (x, y, p) in ca.enumerate_pixels() {
        if y >= strip {
            assert_eq!(p, en.get_pixel(x, y), "pane pixel {x},{y}");
        } else {
            strip_differs |= p != en.get_pixel(x, y);
        }
    }
    assert!(
        strip_differs,
        "the Catalan labels differ from the English ones"
    );
}
