//! Every message the scene parser can give, word for word, with its file, line, key and value:
//! the contract that a change to the parser keeps (the unit tests in `src/scene/` check the
//! rules; these check the text a user reads). The expected strings are written by hand from
//! docs/scene-format.md and the parser's rules, not copied from its output.

use std::path::Path;

use gouraud::scene::{SceneError, parse_scene_str};

const FILE: &str = "scenes/a.toml";
/// The smallest valid scene: one object, everything else defaulted.
const CUBE: &str = "[[object]]\nshape = \"cube\"\n";

fn error(text: &str) -> SceneError {
    match parse_scene_str(text, Path::new(FILE)) {
        Ok(_) => panic!("accepted an invalid scene:\n{text}"),
        Err(e) => e,
    }
}

/// `[table]` holding `lines` (from line 2), then a cube.
fn with(table: &str, lines: &str) -> String {
    format!("[{table}]\n{lines}\n\n{CUBE}")
}

/// One light (from line 2), then a cube.
fn light(lines: &str) -> String {
    format!("[[light]]\n{lines}\n\n{CUBE}")
}

/// One sphere (keys from line 3).
fn sphere(lines: &str) -> String {
    format!("[[object]]\nshape = \"sphere\"\n{lines}\n")
}

/// Asserts that each scene is refused with exactly that message (the file's name included).
#[track_caller]
fn assert_messages(cases: &[(String, &str)]) {
    for (text, expected) in cases {
        let got = error(text).to_string();
        assert_eq!(got, format!("{FILE}:{expected}"), "scene:\n{text}");
    }
}

#[test]
fn numbers_out_of_their_range() {
    assert_messages(&[
        (
            with("camera", "fovy = \"sixty\""),
            "2: camera.fovy = \"sixty\": expected a number",
        ),
        (
            with("camera", "near = nan"),
            "2: camera.near = nan: must be finite",
        ),
        (
            with("camera", "far = -inf"),
            "2: camera.far = -inf: must be finite",
        ),
        (
            with("camera", "fovy = 180"),
            "2: camera.fovy = 180: must be in (0, 180)",
        ),
        (
            with("camera", "ortho_height = -1.5"),
            "2: camera.ortho_height = -1.5: must be > 0",
        ),
        (
            with("camera", "near = 0"),
            "2: camera.near = 0: must be > 0",
        ),
        (
            with("camera", "near = 0.5\nfar = 0.25"),
            "3: camera.far = 0.25: must be greater than camera.near (0.5)",
        ),
        (
            with("shading", "crease_angle = 200"),
            "2: shading.crease_angle = 200: must be in [0, 180]",
        ),
        (
            light("type = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 91.0"),
            "5: light[0].cutoff = 91.0: must be in [0, 90], or 180 (no cone)",
        ),
        (
            light("type = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\nexponent = -2"),
            "5: light[0].exponent = -2: must be >= 0",
        ),
        (
            format!("{CUBE}material.shininess = -0.5"),
            "3: object[0].material.shininess = -0.5: must be >= 0",
        ),
        (
            with("output", "width = 512.0"),
            "2: output.width = 512.0: expected an integer",
        ),
        (
            with("output", "height = 0"),
            "2: output.height = 0: must be in 1..=16384",
        ),
        (
            with("output", "width = -3"),
            "2: output.width = -3: must be in 1..=16384",
        ),
        (
            sphere("stacks = 1"),
            "3: object[0].stacks = 1: must be in 2..=65536",
        ),
        (
            sphere("slices = 70000"),
            "3: object[0].slices = 70000: must be in 3..=65536",
        ),
        (
            sphere("slices = \"8\""),
            "3: object[0].slices = \"8\": expected an integer",
        ),
        (
            sphere("stacks = 65536\nslices = 65536"),
            "1: object[0]: stacks * slices = 4294967296 is over the limit of 2^26 = 67108864",
        ),
    ]);
}

#[test]
fn vectors_and_colours() {
    let too_bright = "must be <= 1e15: beyond it the shader's products (I_f*kd over all \
                      lights, I_a*ka) overflow float32 into infinity, and infinity * 0 is NaN";
    assert_messages(&[
        (
            with("camera", "eye = [1, 2]"),
            "2: camera.eye = [1, 2]: expected an array of 3 numbers",
        ),
        (
            with("camera", "target = [0, true, 0]"),
            "2: camera.target = [0, true, 0]: expected an array of 3 numbers",
        ),
        (
            with("camera", "up = 1"),
            "2: camera.up = 1: expected an array of 3 numbers",
        ),
        (
            format!("{CUBE}scale = [1, 1, nan]"),
            "3: object[0].scale = [1, 1, nan]: must be finite",
        ),
        (
            with("output", "background = [0, -0.5, 0]"),
            "2: output.background = [0, -0.5, 0]: must be >= 0 in each component",
        ),
        (
            light("position = [0, 1, 0]\nattenuation = [1, -1, 0]"),
            "3: light[0].attenuation = [1, -1, 0]: must be >= 0 in each component",
        ),
        (
            light("position = [0, 1, 0]\nattenuation = [0, 0, 0]"),
            "3: light[0].attenuation = [0, 0, 0]: must not be all zero (the light would be \
             infinitely bright)",
        ),
        (
            format!("ambient = [2e15, 0, 0]\n{CUBE}"),
            &format!("1: ambient = [2000000000000000.0, 0, 0]: {too_bright}"),
        ),
        (
            format!("{CUBE}material.shininess = 1e16"),
            &format!("3: object[0].material.shininess = 1e16: {too_bright}"),
        ),
        (
            format!("{CUBE}material = {{ ke = [0, 0, 1e300] }}"),
            &format!("3: object[0].material.ke = [0, 0, 1e300]: {too_bright}"),
        ),
        (
            light("type = \"directional\"\ndirection = [0, 0, 0]"),
            "3: light[0].direction = [0, 0, 0]: must not be zero",
        ),
        (
            light("type = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, 0, -0.0]"),
            "4: light[0].direction = [0, 0, -0.0]: must not be zero",
        ),
        (
            format!(
                "ambient = [0.1, 0.1, 0.1]\n{}",
                with("shading", "ambient = [0.5, 0.5, 0.5]")
            ),
            "3: shading.ambient = [0.5, 0.5, 0.5]: ambient is also given at the top level; give \
             it once",
        ),
    ]);
}

#[test]
fn views_the_camera_cannot_take() {
    assert_messages(&[
        (
            with("camera", "eye = [1, 2, 3]\ntarget = [1, 2, 3]"),
            "3: camera.target = [1, 2, 3]: equals camera.eye, the view direction is undefined",
        ),
        // target defaulted (the origin): blamed on eye's line, with no value to show.
        (
            with("camera", "eye = [0, 0, 0]"),
            "2: camera.target: equals camera.eye, the view direction is undefined",
        ),
        (
            with("camera", "eye = [1e308, 0, 0]\ntarget = [-1e308, 0, 0]"),
            "3: camera.target = [-1e308, 0, 0]: is too far from camera.eye (target - eye \
             overflows)",
        ),
        (
            with("camera", "up = [0, 0, 0]"),
            "2: camera.up = [0, 0, 0]: must not be zero",
        ),
        (
            with("camera", "up = [0, 0, -2]"),
            "2: camera.up = [0, 0, -2]: is parallel to the view direction (camera.target - \
             camera.eye)",
        ),
        // up defaulted (+y), looking straight down.
        (
            with("camera", "eye = [0, 5, 0]\ntarget = [0, 0, 0]"),
            "3: camera.up: is parallel to the view direction (camera.target - camera.eye)",
        ),
        // far defaulted (100): blamed on near's line.
        (
            with("camera", "near = 200"),
            "2: camera.far: must be greater than camera.near (200)",
        ),
    ]);
}

#[test]
fn names_outside_their_list() {
    let one_of = |key: &str, names: &str| format!("2: {key} = \"x\": must be one of {names}");
    let cases = [
        ("camera", "projection", "\"perspective\", \"orthographic\""),
        ("shading", "mode", "\"flat\", \"smooth\", \"fragment\""),
        ("shading", "normals", "\"face\", \"vertex\", \"file\""),
        ("shading", "cull", "\"back\", \"none\""),
        ("shading", "specular", "\"phong\", \"blinn\""),
    ];
    let mut expected: Vec<(String, String)> = cases
        .iter()
        .map(|(table, key, names)| {
            (
                with(table, &format!("{key} = \"x\"")),
                one_of(&format!("{table}.{key}"), names),
            )
        })
        .collect();
    expected.extend([
        (
            light("type = \"x\""),
            one_of("light[0].type", "\"point\", \"directional\", \"spot\""),
        ),
        (
            light("space = \"x\"\nposition = [0, 1, 0]"),
            one_of("light[0].space", "\"world\", \"camera\""),
        ),
        (
            "[[object]]\nshape = \"x\"".to_string(),
            one_of("object[0].shape", "\"sphere\", \"cube\", \"plane\""),
        ),
        (
            with("shading", "mode = 1"),
            "2: shading.mode = 1: expected a string".to_string(),
        ),
        (
            with("shading", "cull = [\"back\"]"),
            "2: shading.cull = [\"back\"]: expected a string".to_string(),
        ),
        (
            with("shading", "two_sided = \"yes\""),
            "2: shading.two_sided = \"yes\": expected true or false".to_string(),
        ),
        (
            "[[object]]\nmesh = 5".to_string(),
            "2: object[0].mesh = 5: expected a string".to_string(),
        ),
        (
            "[[object]]\nmesh = \"\"".to_string(),
            "2: object[0].mesh = \"\": must not be empty".to_string(),
        ),
    ]);
    let expected: Vec<(String, &str)> = expected.iter().map(|(t, m)| (t.clone(), &m[..])).collect();
    assert_messages(&expected);
}

#[test]
fn terms() {
    let list = "expected an array of \"ambient\", \"diffuse\", \"specular\"";
    assert_messages(&[
        (
            with("shading", "terms = \"ambient\""),
            &format!("2: shading.terms = \"ambient\": {list}"),
        ),
        (
            with("shading", "terms = [\"ambient\", 2]"),
            &format!("2: shading.terms = [\"ambient\", 2]: {list}"),
        ),
        (
            with("shading", "terms = [\"glow\"]"),
            &format!("2: shading.terms = [\"glow\"]: unknown term \"glow\": {list}"),
        ),
        (
            with("shading", "terms = [\"diffuse\", \"ambient\", \"diffuse\"]"),
            "2: shading.terms = [\"diffuse\", \"ambient\", \"diffuse\"]: \"diffuse\" is listed \
             twice",
        ),
    ]);
}

#[test]
fn keys_that_need_or_exclude_others() {
    assert_messages(&[
        (
            format!("[[light]]\ncolor = [1, 1, 1]\n{CUBE}"),
            "1: light[0].position: is required",
        ),
        (
            light("type = \"spot\"\nposition = [0, 1, 0]"),
            "1: light[0].direction: is required",
        ),
        (
            light("type = \"directional\""),
            "1: light[0].direction: is required",
        ),
        (
            light("position = [0, 1, 0]\ndirection = [0, -1, 0]"),
            "3: light[0].direction = [0, -1, 0]: only applies to type = \"directional\" or \
             \"spot\" lights",
        ),
        (
            light("position = [0, 1, 0]\ncutoff = 30"),
            "3: light[0].cutoff = 30: only applies to type = \"spot\" lights",
        ),
        (
            light("position = [0, 1, 0]\nexponent = 2"),
            "3: light[0].exponent = 2: only applies to type = \"spot\" lights",
        ),
        (
            light("type = \"directional\"\ndirection = [0, -1, 0]\nposition = [0, 1, 0]"),
            "4: light[0].position = [0, 1, 0]: only applies to point and spot lights (a \
             directional light has a direction)",
        ),
        (
            light("type = \"directional\"\ndirection = [0, -1, 0]\nexponent = 1"),
            "4: light[0].exponent = 1: only applies to type = \"spot\" lights",
        ),
        (
            light("type = \"directional\"\ndirection = [0, -1, 0]\nattenuation = [1, 0, 0]"),
            "4: light[0].attenuation = [1, 0, 0]: only applies to point and spot lights (a \
             directional light is infinitely far)",
        ),
        (
            "[[object]]\nmesh = \"x.obj\"\nshape = \"cube\"".to_string(),
            "3: object[0].shape = \"cube\": give either mesh or shape, not both",
        ),
        (
            format!("{CUBE}\n[[object]]\nscale = [2, 2, 2]"),
            "4: object[1]: needs a mesh or a shape",
        ),
        (
            "[[object]]\nshape = \"plane\"\nstacks = 4".to_string(),
            "3: object[0].stacks = 4: only applies to shape = \"sphere\"",
        ),
        (
            "[[object]]\nmesh = \"x.obj\"\nslices = 4".to_string(),
            "3: object[0].slices = 4: only applies to shape = \"sphere\"",
        ),
    ]);
    for text in ["", "object = []", "[[light]]\nposition = [0, 0, 0]"] {
        assert_eq!(
            error(text).to_string(),
            format!("{FILE}: the scene has no [[object]]")
        );
    }
}

#[test]
fn keys_and_tables_the_format_does_not_have() {
    assert_messages(&[
        (
            format!("fov = 45\n{CUBE}"),
            "1: unknown key 'fov' at the top level",
        ),
        (
            with("camera", "fov = 45"),
            "2: unknown key 'fov' in [camera]",
        ),
        (
            format!("camera.lens = 35\n{CUBE}"),
            "1: unknown key 'lens' in [camera]",
        ),
        (
            light("position = [0, 1, 0]\ncolour = [1, 1, 1]"),
            "3: unknown key 'colour' in light[0]",
        ),
        (
            format!("{CUBE}[[object]]\nmesh = \"x.obj\"\nmaterial = {{ kdd = [1, 1, 1] }}"),
            "5: unknown key 'kdd' in object[1].material",
        ),
        (
            format!("camera = 5\n{CUBE}"),
            "1: camera: invalid type: integer `5`, expected a table",
        ),
        (
            format!("light = [1]\n{CUBE}"),
            "1: light[0]: invalid type: integer `1`, expected a table",
        ),
        (
            "[[object]]\nshape = \"cube\"\nmaterial = [1, 2, 3]".to_string(),
            "3: object[0].material: invalid type: array, expected a table",
        ),
    ]);
    // An array of tables written as a table: blamed on the table's header.
    assert_eq!(
        error(&format!("[light]\nposition = [0, 1, 0]\n{CUBE}")).to_string(),
        format!("{FILE}:1: light: invalid type: table, expected an array")
    );
}

/// Numbers TOML itself cannot hold keep the toml crate's words; the key is still named.
#[test]
fn numbers_beyond_what_toml_holds() {
    assert_messages(&[
        (
            with("camera", "fovy = 1e400"),
            "2: camera.fovy: floating-point number overflowed",
        ),
        (
            with("camera", "eye = [0, 0, 1e400]"),
            "2: camera.eye[2]: floating-point number overflowed",
        ),
        (
            with("output", "width = 9223372036854775808"),
            "2: output.width: u64 value was too large",
        ),
        (
            with("output", "width = -9223372036854775809"),
            "2: output.width: invalid type: integer `-9223372036854775809` as i128, expected \
             any valid TOML value",
        ),
        (
            with("output", "width = 340282366920938463463374607431768211456"),
            "2: output.width: integer number overflowed",
        ),
    ]);
}

#[test]
fn syntax_errors_keep_the_toml_crate_words_with_line_and_column() {
    let e = error("[camera]\nfovy = \n");
    assert!(matches!(e, SceneError::Syntax { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!("{FILE}:2:8: string values must be quoted, expected literal string")
    );
    assert_eq!(
        error(&format!("{CUBE}[camera]\nnear = 1\nnear = 2\n")).to_string(),
        format!("{FILE}:5:1: duplicate key")
    );
}
