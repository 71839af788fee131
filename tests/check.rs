//! `gouraud check STUDENT.vert`: a student's own GLSL 330 vertex shader, written here in the
//! course's style, against the lecture on lavapipe with the validation layer on (the CLI is
//! run with GOURAUD_VALIDATION=1: any message, in this process's device or the worker's,
//! fails the command). A correct shader passes every built-in scene; each classic mistake
//! exits 1 naming the term it breaks; bad input exits 2 naming the file, line and column.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::lab::{CORRECT, endless_loop, mistake};
use common::*;

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .display()
        .to_string()
}

struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// `gouraud check student.vert ARGS...` with `shader` written as student.vert.
fn check(shader: &str, args: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("student.vert"), shader).unwrap();
    let mut all = vec!["check", "student.vert"];
    all.extend_from_slice(args);
    let out = gouraud(&all, dir.path());
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: stderr(&out),
    }
}

fn json(run: &Run) -> serde_json::Value {
    serde_json::from_str(&run.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}\n{}", run.stdout, run.stderr))
}

#[test]
fn a_correct_lab_shader_passes_every_builtin_scene() {
    let run = check(CORRECT, &["--json"]);
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    assert!(!run.stderr.contains("alidation"), "{}", run.stderr);
    let v = json(&run);
    assert_eq!(v["pass"], true);
    let scenes = v["scenes"].as_array().unwrap();
    let names: Vec<&str> = scenes
        .iter()
        .map(|s| s["scene"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "exercise-1",
            "exercise-48-plastic",
            "exercise-48-metal",
            "exercise-6",
            "light-behind",
            "close-light",
            "non-uniform-scale",
            "flat",
            "smooth"
        ]
    );
    for s in scenes {
        assert_eq!(s["pass"], true, "{s}");
        for term in ["ambient", "diffuse", "specular"] {
            assert_eq!(s["terms"][term], "ok", "{s}");
        }
        // Within the tolerance: float32 rounding of a shader written otherwise.
        assert!(s["max_diff"].as_u64().unwrap() <= 1, "{s}");
        assert!(s["flip_mean"].as_f64().unwrap() < 1e-3, "{s}");
        assert_eq!(s["worst"]["pixel"].as_array().unwrap().len(), 2, "{s}");
    }
    assert_eq!(v["tolerance"]["levels"], 1);
    // The text says the tolerance and the verdict.
    let run = check(CORRECT, &[&example("flat.toml")]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout.contains("tolerance: every pixel within 1 level"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("flat: pass"), "{}", run.stdout);
    assert!(run.stdout.contains("1 of 1 scenes pass"), "{}", run.stdout);
}

#[test]
fn the_material_as_uniforms_and_a_fragment_shader_of_the_students_own_pass_too() {
    let uniforms = CORRECT
        .replace("in vec3 matamb;", "uniform vec3 matamb;")
        .replace("in vec3 matdiff;", "uniform vec3 matdiff;")
        .replace("in vec3 matspec;", "uniform vec3 matspec;")
        .replace("in float matshin;", "uniform float matshin;")
        // An output the fragment shader does not read, and views by the other names.
        .replace("out vec3 fcolor;", "out vec3 normalSCO;\nout vec3 fcolor;")
        .replace(
            "gl_Position = proj * vertSCO;",
            "gl_Position = PM * vertSCO; normalSCO = NormSCO;",
        )
        .replace("uniform mat4 proj;", "uniform mat4 PM;");
    let dir = tempfile::tempdir().unwrap();
    let frag = dir.path().join("student.frag");
    std::fs::write(
        &frag,
        "#version 330 core\nin vec3 fcolor;\nout vec4 FragColor;\nuniform vec3 llumAmbient;\n\
         void main() {\n    FragColor = vec4(fcolor, 1.0);\n}\n",
    )
    .unwrap();
    let frag = frag.display().to_string();
    let run = check(
        &uniforms,
        &[
            "--frag",
            &frag,
            &example("exercise-6-two-cubes.toml"),
            &example("flat.toml"),
            "--json",
        ],
    );
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    let v = json(&run);
    assert_eq!(v["pass"], true, "{v}");
    assert_eq!(v["scenes"].as_array().unwrap().len(), 2);
}

/// Each classic mistake, the scene that shows it, and the term it breaks.
const MISTAKES: [(&str, &str, &str, &str, &str); 7] = [
    (
        "no max(0, N.L)",
        "if (dot(L, NormSCO) > 0)\n        colRes",
        "colRes",
        "check/light-behind.toml",
        "diffuse",
    ),
    (
        "L with the wrong sign",
        "normalize(posFocusSCO.xyz - vertSCO.xyz)",
        "normalize(vertSCO.xyz - posFocusSCO.xyz)",
        "smooth.toml",
        "diffuse",
    ),
    (
        "R with the wrong sign",
        "reflect(-L, NormSCO)",
        "reflect(L, NormSCO)",
        "smooth.toml",
        "specular",
    ),
    (
        "the normal multiplied by view * TG",
        "inverse(transpose(mat3(view * TG)))",
        "mat3(view * TG)",
        "check/non-uniform-scale.toml",
        "diffuse",
    ),
    (
        "the light position used as if in eye space",
        "view * vec4(posFocus, 1.0)",
        "vec4(posFocus, 1.0)",
        "check/close-light.toml",
        "diffuse",
    ),
    (
        "the exponent on N.L",
        "pow(max(0.0, dot(R, V)), matshin)",
        "pow(max(0.0, dot(NormSCO, L)), matshin)",
        "exercise-48-red-plastic.toml",
        "specular",
    ),
    (
        "the exponent on N.H",
        "pow(max(0.0, dot(R, V)), matshin)",
        "pow(max(0.0, dot(NormSCO, normalize(L + V))), matshin)",
        "exercise-48-red-plastic.toml",
        "specular",
    ),
];

#[test]
fn each_classic_mistake_exits_1_naming_the_term_it_breaks() {
    for (what, from, to, scene, term) in MISTAKES {
        let shader = mistake(from, to);
        let scene = example(scene);
        let run = check(&shader, &[&scene, "--json"]);
        assert_eq!(run.code, Some(1), "{what}: {}\n{}", run.stdout, run.stderr);
        let v = json(&run);
        assert_eq!(v["pass"], false, "{what}");
        let s = &v["scenes"][0];
        assert_eq!(s["first_difference"], term, "{what}: {s}");
        assert_eq!(s["terms"][term], "differs", "{what}: {s}");
        // Every term before it still matches the lecture.
        for earlier in ["ambient", "diffuse", "specular"]
            .into_iter()
            .take_while(|t| *t != term)
        {
            assert_eq!(s["terms"][earlier], "ok", "{what}: {s}");
        }
        assert!(s["max_diff"].as_u64().unwrap() > 8, "{what}: {s}");
        // The worst pixel, and the lecture's numbers there from the probe.
        let w = &s["worst"];
        assert_ne!(w["yours"], w["lecture"], "{what}");
        assert!(w["probe"].is_object(), "{what}: {w}");
        assert_eq!(w["probe"]["rgb8"], w["lecture"], "{what}: {w}");

        let run = check(&shader, &[&scene]);
        assert_eq!(run.code, Some(1), "{what}");
        assert!(
            run.stdout.contains(&format!("the {term} term differs")),
            "{what}: {}",
            run.stdout
        );
        assert!(
            run.stderr.contains("differ from the lecture"),
            "{what}: {}",
            run.stderr
        );
    }
}

#[test]
fn heat_maps_are_written_one_per_scene() {
    let shader = mistake("reflect(-L, NormSCO)", "reflect(L, NormSCO)");
    let dir = tempfile::tempdir().unwrap();
    let heat = dir.path().join("heat");
    let heat_arg = heat.display().to_string();
    let run = check(
        &shader,
        &[
            &example("smooth.toml"),
            &example("flat.toml"),
            "--heat",
            &heat_arg,
        ],
    );
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    let mut names: Vec<String> = std::fs::read_dir(&heat)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["flat.png", "smooth.png"]);
    let map = image::open(heat.join("smooth.png")).unwrap().to_rgb8();
    assert_eq!(map.dimensions(), (320, 320));
    // Black where the pictures agree (the background), coloured where the highlight moved.
    assert_eq!(map.get_pixel(0, 0).0, [0, 0, 0]);
    assert!(map.pixels().any(|p| p.0 != [0, 0, 0]));
}

/// A shader path that is not a shader file is refused by name, before anything is drawn: a
/// device (read to the 1 MiB cap, not to the end of memory), a folder, a file that is not
/// UTF-8 text.
#[test]
fn a_shader_that_is_a_device_a_folder_or_not_text_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("binary.vert"), [0xff, 0xfe, 0x00, 0x80]).unwrap();
    let cases = [
        (
            "/dev/zero",
            "holds more than 1048576 bytes (1 MiB), gouraud's limit for a shader",
        ),
        (".", "is a directory"),
        ("binary.vert", "binary.vert: is not UTF-8 text"),
    ];
    for (path, says) in cases {
        let out = gouraud(&["check", path], dir.path());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{path}: {stderr}");
        assert!(stderr.contains(says), "{path}: {stderr}");
        assert!(stderr.contains(path), "{path}: {stderr}");
    }
}

/// Two scene files of one name in different folders get a verdict and a heat map each: the
/// second is `NAME-2`.
#[test]
fn scenes_of_one_file_name_keep_a_heat_map_each() {
    let shader = mistake("reflect(-L, NormSCO)", "reflect(L, NormSCO)");
    let dir = tempfile::tempdir().unwrap();
    let smooth = std::fs::read_to_string(example("smooth.toml")).unwrap();
    for folder in ["a", "b"] {
        std::fs::create_dir(dir.path().join(folder)).unwrap();
        std::fs::write(dir.path().join(folder).join("scene.toml"), &smooth).unwrap();
    }
    let path = |p: &str| dir.path().join(p).display().to_string();
    let (a, b, heat) = (path("a/scene.toml"), path("b/scene.toml"), path("heat"));
    let run = check(&shader, &[&a, &b, "--heat", &heat, "--json"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    let mut names: Vec<String> = std::fs::read_dir(&heat)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["scene-2.png", "scene.png"]);
    let json: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let scenes: Vec<&str> = json["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["scene"].as_str().unwrap())
        .collect();
    assert_eq!(scenes, ["scene", "scene-2"]);
}

/// The 1-based line and column of the first `needle` in `text`.
fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

#[test]
fn a_syntax_error_exits_2_at_the_students_line_and_column() {
    // A missing `;`: the compiler sees it at the next statement, `vec3 V = ...`.
    let shader = mistake(
        "vec3 R = reflect(-L, NormSCO);",
        "vec3 R = reflect(-L, NormSCO)",
    );
    let (line, col) = line_col(&shader, "vec3 V = normalize");
    let run = check(&shader, &[]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains(&format!("student.vert:{line}:{col}: ")),
        "expected student.vert:{line}:{col}: {}",
        run.stderr
    );
    // An unknown name, after the rewrite moved the uniforms: still the student's line.
    let shader = mistake(
        "return llumAmbient * matamb;",
        "return llumAmbent * matamb;",
    );
    let (line, col) = line_col(&shader, "llumAmbent");
    let run = check(&shader, &[]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains(&format!("student.vert:{line}:{col}: ")),
        "expected student.vert:{line}:{col}: {}",
        run.stderr
    );
    assert!(run.stdout.is_empty());
}

#[test]
fn a_shader_that_writes_no_position_or_no_colour_is_refused_with_that_reason() {
    let run = check(&mistake("    gl_Position = proj * vertSCO;\n", ""), &[]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("never writes `gl_Position`"),
        "{}",
        run.stderr
    );
    let run = check(
        &mistake("    fcolor = Ambient()", "    vec3 c = Ambient()"),
        &[],
    );
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("never writes `fcolor`"),
        "{}",
        run.stderr
    );
    // No `out vec3 fcolor` at all.
    let run = check(&CORRECT.replace("fcolor", "color"), &[]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("declares no `out vec3 fcolor`"),
        "{}",
        run.stderr
    );
}

#[test]
fn a_name_the_scene_needs_and_the_shader_does_not_declare_is_reported_by_name() {
    // llumAmbient as a constant of the shader, not a uniform the check can set.
    let shader = mistake(
        "uniform vec3 llumAmbient;",
        "const vec3 llumAmbient = vec3(0.2);",
    );
    let run = check(&shader, &[&example("smooth.toml")]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr
            .contains("smooth: cannot be checked with student.vert")
            && run
                .stderr
                .contains("it needs `llumAmbient` (Ia, the ambient light"),
        "{}",
        run.stderr
    );
    // Over the built-in set, the scenes refused for the same reasons are named together.
    let run = check(&shader, &[]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_eq!(
        run.stderr.matches("cannot be checked with").count(),
        1,
        "{}",
        run.stderr
    );
    assert!(
        run.stderr
            .contains("exercise-1, exercise-48-plastic, exercise-48-metal, exercise-6"),
        "{}",
        run.stderr
    );
    // A scene with two lights, a shader with one.
    let dir = write_scene(
        &std::fs::read_to_string(example("smooth.toml"))
            .unwrap()
            .replace(
                "[[light]]",
                "[[light]]\nposition = [-2.0, 1.0, 1.0]\ncolor = [0.3, 0.3, 0.3]\n\n[[light]]",
            ),
        &[],
    );
    let scene = dir.scene.display().to_string();
    let run = check(CORRECT, &[&scene]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("2 lights light it, more than the 1"),
        "{}",
        run.stderr
    );
}

#[test]
fn a_shader_with_light_arrays_receives_a_scene_of_two_lights() {
    let two = CORRECT
        .replace("uniform vec3 posFocus;  // world space", "uniform vec3 posFocus[2];")
        .replace("uniform vec3 colorFocus;", "uniform vec3 colorFocus[2];")
        .replace(
            "    vec4 posFocusSCO = view * vec4(posFocus, 1.0);\n    vec3 L = normalize(posFocusSCO.xyz - vertSCO.xyz);\n    fcolor = Ambient() + Difus(NormSCO, L, colorFocus) + Especular(NormSCO, L, vertSCO, colorFocus);",
            "    fcolor = Ambient();\n    for (int i = 0; i < 2; ++i) {\n        vec3 L = normalize((view * vec4(posFocus[i], 1.0)).xyz - vertSCO.xyz);\n        fcolor += Difus(NormSCO, L, colorFocus[i]) + Especular(NormSCO, L, vertSCO, colorFocus[i]);\n    }",
        );
    assert!(two.contains("posFocus[i]"));
    let dir = write_scene(
        &std::fs::read_to_string(example("smooth.toml"))
            .unwrap()
            .replace(
                "[[light]]",
                "[[light]]\nposition = [-2.0, 1.0, 1.0]\ncolor = [0.3, 0.2, 0.6]\n\n[[light]]",
            ),
        &[],
    );
    let scene = dir.scene.display().to_string();
    let run = check(&two, &[&scene, "--json"]);
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    assert_eq!(json(&run)["pass"], true);
    // With one light, the second slot's colour is zero: the same picture as the scene's.
    let run = check(&two, &[&example("smooth.toml")]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
}

#[test]
fn an_endless_loop_exits_1_within_the_timeout() {
    // lavapipe bounds the iterations of a shader's loops (three nested `while (true)` finish
    // at once there), so its endless loop is one that takes too long: the bound's worth of
    // iterations at each of a fine sphere's 130,000 vertices.
    let shader = endless_loop();
    let smooth = std::fs::read_to_string(example("smooth.toml")).unwrap();
    let fine = smooth
        .replace("stacks = 16", "stacks = 256")
        .replace("slices = 32", "slices = 512")
        .replace("width = 320", "width = 64")
        .replace("height = 320", "height = 64");
    assert_ne!(fine, smooth);
    let dir = write_scene(&fine, &[]);
    let scene = dir.scene.display().to_string();
    let started = Instant::now();
    let run = check(&shader, &[&scene, "--timeout", "2"]);
    let took = started.elapsed();
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(
        run.stderr.contains("the shader did not finish in 2 s"),
        "{}",
        run.stderr
    );
    assert!(took < Duration::from_secs(30), "took {took:?}");
    // The correct shader draws the same scene well within it.
    let run = check(CORRECT, &[&scene, "--timeout", "2"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
}
