//! How invalid scenes are refused: the key, line and rule each error names.

use glam::DVec3;

use super::{CUBE, FULL, assert_names, error, parse, with};
use crate::scene::*;

#[test]
fn messages_name_file_line_key_and_value() {
    let e = error(&with("camera", "fovy = 200"));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:2: camera.fovy = 200: must be in (0, 180)"
    );
    let e = error(&format!(
        "{CUBE}\n[[object]]\nshape = \"cube\"\nmaterial = {{ kd = [1, 2] }}"
    ));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:6: object[1].material.kd = [1, 2]: expected an array of 3 numbers"
    );
    let e = error(&with("camera", "eye = [0.0, 0.0, 3.0]\nfov = 45"));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:3: unknown key 'fov' in [camera]"
    );
    assert_names(&e, "camera.fov", Some(3));
    assert_eq!(
        error("").to_string(),
        "scenes/a.toml: the scene has no [[object]]"
    );
}

#[test]
fn unknown_keys_are_named_with_their_table() {
    let e = error(&format!("fov = 45\n{CUBE}"));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:1: unknown key 'fov' at the top level"
    );
    assert_names(&e, "fov", Some(1));
    let e = error(&format!(
        "{CUBE}[[object]]\nmesh = \"x.obj\"\nmaterial = {{ kdd = [1, 1, 1] }}"
    ));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:5: unknown key 'kdd' in object[1].material"
    );
    assert_names(&e, "object[1].material.kdd", Some(5));
    let e = error(&format!(
        "[[light]]\nposition = [0, 1, 0]\ncolour = [1, 1, 1]\n{CUBE}"
    ));
    assert_names(&e, "light[0].colour", Some(3));
    let e = error(&format!("camera.lens = 35\n{CUBE}"));
    assert_names(&e, "camera.lens", Some(1));
    assert!(
        e.to_string().ends_with("unknown key 'lens' in [camera]"),
        "{e}"
    );
    for table in ["output", "shading"] {
        assert_names(
            &error(&with(table, "bogus = 1")),
            &format!("{table}.bogus"),
            Some(2),
        );
    }
}

#[test]
fn wrong_types_name_the_key() {
    let cases = [
        (
            with("camera", "fovy = \"sixty\""),
            "camera.fovy",
            "expected a number",
        ),
        (
            with("camera", "eye = { x = 1 }"),
            "camera.eye",
            "expected an array of 3 numbers",
        ),
        (
            with("camera", "eye = [0, \"1\", 3]"),
            "camera.eye",
            "expected an array of 3 numbers",
        ),
        (
            with("camera", "eye = [0, 1]"),
            "camera.eye",
            "expected an array of 3 numbers",
        ),
        (
            with("camera", "eye = [0, 1, 2, 3]"),
            "camera.eye",
            "expected an array of 3 numbers",
        ),
        (
            with("camera", "projection = 1"),
            "camera.projection",
            "expected a string",
        ),
        (
            with("output", "width = 512.0"),
            "output.width",
            "expected an integer",
        ),
        (
            with("output", "height = \"512\""),
            "output.height",
            "expected an integer",
        ),
        (
            with("shading", "terms = \"ambient\""),
            "shading.terms",
            "expected an array",
        ),
        (
            with("shading", "terms = [1]"),
            "shading.terms",
            "expected an array",
        ),
    ];
    for (text, key, message) in &cases {
        let e = error(text);
        assert_names(&e, key, Some(2));
        assert!(e.to_string().contains(message), "{e}");
    }
}

#[test]
fn tables_of_the_wrong_shape_name_the_key() {
    let e = error(&format!("camera = 5\n{CUBE}"));
    assert_names(&e, "camera", Some(1));
    assert!(e.to_string().contains("expected a table"), "{e}");
    let e = error(&format!("[light]\nposition = [0, 1, 0]\n{CUBE}"));
    assert_names(&e, "light", None);
    assert!(e.to_string().contains("expected an array"), "{e}");
    let e = error(&format!("light = [1]\n{CUBE}"));
    assert_names(&e, "light[0]", Some(1));
    let e = error("[[object]]\nshape = \"cube\"\nmaterial = [1, 2, 3]");
    assert_names(&e, "object[0].material", Some(3));
    // Serde's derive would fill a struct from an array by position; TOML means a table.
    let e = error("[[object]]\nshape = \"cube\"\nmaterial = [[1, 1, 1], [1, 1, 1], [1, 1, 1], 2]");
    assert_names(&e, "object[0].material", Some(3));
    assert_names(&error(&format!("camera = []\n{CUBE}")), "camera", Some(1));
}

#[test]
fn nan_and_inf_are_rejected() {
    let cases = [
        (with("camera", "fovy = nan"), "camera.fovy"),
        (with("camera", "near = -inf"), "camera.near"),
        (with("camera", "far = inf"), "camera.far"),
        (with("camera", "eye = [inf, 0, 3]"), "camera.eye"),
        (
            with("output", "background = [0, nan, 0]"),
            "output.background",
        ),
        (format!("ambient = [+inf, 0, 0]\n{CUBE}"), "ambient"),
        (
            format!("[[light]]\nposition = [0, 0, -nan]\n{CUBE}"),
            "light[0].position",
        ),
        (
            format!("{CUBE}material.shininess = inf"),
            "object[0].material.shininess",
        ),
        (format!("{CUBE}rotate = [0, 0, nan]"), "object[0].rotate"),
    ];
    for (text, key) in &cases {
        let e = error(text);
        assert_eq!(e.key(), Some(*key), "{e}");
        assert!(e.to_string().ends_with("must be finite"), "{e}");
    }
}

#[test]
fn colours_must_not_be_negative() {
    let cases = [
        (format!("ambient = [0.1, -0.1, 0]\n{CUBE}"), "ambient"),
        (
            with("output", "background = [-1, 0, 0]"),
            "output.background",
        ),
        (
            format!("[[light]]\nposition = [0, 0, 0]\ncolor = [1, 1, -0.5]\n{CUBE}"),
            "light[0].color",
        ),
        (
            format!("{CUBE}material = {{ ka = [-1, 0, 0] }}"),
            "object[0].material.ka",
        ),
        (
            format!("{CUBE}material = {{ kd = [0, -1, 0] }}"),
            "object[0].material.kd",
        ),
        (
            format!("{CUBE}material = {{ ks = [0, 0, -1] }}"),
            "object[0].material.ks",
        ),
    ];
    for (text, key) in &cases {
        let e = error(text);
        assert_eq!(e.key(), Some(*key), "{e}");
        assert!(
            e.to_string().ends_with("must be >= 0 in each component"),
            "{e}"
        );
    }
    // Brighter than 1 is fine: lights and highlights may exceed the target's range.
    let s = parse(&format!(
        "[[light]]\nposition = [0, 0, 0]\ncolor = [2, 2, 2]\n{CUBE}"
    ))
    .unwrap();
    assert_eq!(s.lights[0].color, DVec3::splat(2.0));
}

#[test]
fn ranges_are_checked() {
    let cases = [
        (
            with("output", "width = 0"),
            "output.width",
            "must be in 1..=16384",
        ),
        (
            with("output", "height = 16385"),
            "output.height",
            "must be in 1..=16384",
        ),
        (
            with("output", "width = -5"),
            "output.width",
            "must be in 1..=16384",
        ),
        (
            with("camera", "fovy = 0"),
            "camera.fovy",
            "must be in (0, 180)",
        ),
        (
            with("camera", "fovy = 180"),
            "camera.fovy",
            "must be in (0, 180)",
        ),
        (
            with("camera", "ortho_height = 0"),
            "camera.ortho_height",
            "must be > 0",
        ),
        (with("camera", "near = 0"), "camera.near", "must be > 0"),
        (
            with("camera", "near = 5\nfar = 5"),
            "camera.far",
            "must be greater than camera.near (5)",
        ),
        (
            with("camera", "far = 0.05"),
            "camera.far",
            "must be greater than camera.near (0.1)",
        ),
        (
            with("shading", "crease_angle = -1"),
            "shading.crease_angle",
            "must be in [0, 180]",
        ),
        (
            with("shading", "crease_angle = 180.5"),
            "shading.crease_angle",
            "must be in [0, 180]",
        ),
        (
            format!("{CUBE}material.shininess = -1"),
            "object[0].material.shininess",
            "must be >= 0",
        ),
    ];
    for (text, key, message) in &cases {
        let e = error(text);
        assert_eq!(e.key(), Some(*key), "{e}");
        assert!(e.to_string().contains(message), "{e}");
    }
    let edges = parse(&with("output", "width = 1\nheight = 16384")).unwrap();
    assert_eq!((edges.output.width, edges.output.height), (1, 16384));
    let edges = parse(&with("shading", "crease_angle = 0")).unwrap();
    assert_eq!(edges.shading.crease_angle_deg, 0.0);
}

#[test]
fn far_before_near_blames_far_on_the_line_given() {
    // far is defaulted: the line is near's.
    let e = error(&with("camera", "\nnear = 200"));
    assert_names(&e, "camera.far", Some(3));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:3: camera.far: must be greater than camera.near (200)"
    );
}

#[test]
fn bad_views_are_rejected() {
    let e = error(&with("camera", "eye = [1, 2, 3]\ntarget = [1, 2, 3]"));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:3: camera.target = [1, 2, 3]: equals camera.eye, the view direction is undefined"
    );
    // target defaulted to the origin: blamed on eye's line.
    let e = error(&with("camera", "eye = [0, 0, 0]"));
    assert_names(&e, "camera.target", Some(2));
    let e = error(&with("camera", "up = [0, 0, 0]"));
    assert_names(&e, "camera.up", Some(2));
    assert!(e.to_string().ends_with("must not be zero"), "{e}");
    let e = error(&with("camera", "up = [0, 0, -2]"));
    assert_names(&e, "camera.up", Some(2));
    assert!(e.to_string().contains("parallel"), "{e}");
    // up defaulted (+y), looking straight down: blamed on target's line.
    let e = error(&with("camera", "eye = [0, 5, 0]\ntarget = [0, 0, 0]"));
    assert_names(&e, "camera.up", Some(3));
    let e = error(&with(
        "camera",
        "eye = [1e308, 0, 0]\ntarget = [-1e308, 0, 0]",
    ));
    assert_names(&e, "camera.target", Some(3));
    // Tiny and huge but valid vectors are fine.
    parse(&with("camera", "eye = [0, 0, 1e-300]\nup = [0, 1e300, 0]")).unwrap();
    parse(&with("camera", "up = [0.1, 1, 0.1]")).unwrap();
}

#[test]
fn enums_accept_only_their_names() {
    let cases = [
        (
            with("camera", "projection = \"ortho\""),
            "camera.projection",
        ),
        (with("shading", "mode = \"gouraud\""), "shading.mode"),
        (with("shading", "normals = \"Vertex\""), "shading.normals"),
        (with("shading", "cull = \"front\""), "shading.cull"),
        (
            format!("[[light]]\nposition = [0, 0, 0]\nspace = \"eye\"\n{CUBE}"),
            "light[0].space",
        ),
        (
            "[[object]]\nshape = \"torus\"".to_string(),
            "object[0].shape",
        ),
    ];
    for (text, key) in &cases {
        let e = error(text);
        assert_eq!(e.key(), Some(*key), "{e}");
        assert!(e.to_string().contains("must be one of \""), "{e}");
    }
    let e = error(&with("shading", "mode = \"gouraud\""));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:2: shading.mode = \"gouraud\": must be one of \"flat\", \"smooth\", \"fragment\""
    );
}

#[test]
fn terms_are_distinct_names() {
    let s = parse(&with("shading", "terms = []")).unwrap();
    assert!(!s.shading.terms.ambient && !s.shading.terms.uses_lights());
    let s = parse(&with("shading", "terms = [\"diffuse\"]")).unwrap();
    assert_eq!(s.shading.terms.names(), ["diffuse"]);
    let e = error(&with(
        "shading",
        "terms = [\"diffuse\", \"ambient\", \"diffuse\"]",
    ));
    assert_names(&e, "shading.terms", Some(2));
    assert!(
        e.to_string().ends_with("\"diffuse\" is listed twice"),
        "{e}"
    );
    let e = error(&with("shading", "terms = [\"glow\"]"));
    assert!(e.to_string().contains("unknown term \"glow\""), "{e}");
}

#[test]
fn lights_need_a_position() {
    let e = error(&format!(
        "[[light]]\nposition = [0, 0, 0]\n\n[[light]]\ncolor = [1, 1, 1]\n{CUBE}"
    ));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:4: light[1].position: is required"
    );
}

#[test]
fn objects_have_exactly_one_geometry() {
    let e = error(&format!("{CUBE}\n[[object]]\nscale = [2, 2, 2]"));
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:4: object[1]: needs a mesh or a shape"
    );
    let e = error("[[object]]\nmesh = \"x.obj\"\nshape = \"cube\"");
    assert_names(&e, "object[0].shape", Some(3));
    let e = error("[[object]]\nmesh = 5");
    assert_names(&e, "object[0].mesh", Some(2));
    assert!(e.to_string().ends_with("expected a string"), "{e}");
    let e = error("[[object]]\nmesh = \"\"");
    assert_names(&e, "object[0].mesh", Some(2));
    assert_eq!(
        error("object = []").to_string(),
        "scenes/a.toml: the scene has no [[object]]"
    );
    assert!(error("[[light]]\nposition = [0, 0, 0]").key().is_none());
}

#[test]
fn stacks_and_slices_belong_to_spheres() {
    let e = error("[[object]]\nshape = \"cube\"\nslices = 8");
    assert_eq!(
        e.to_string(),
        "scenes/a.toml:3: object[0].slices = 8: only applies to shape = \"sphere\""
    );
    assert_names(
        &error("[[object]]\nmesh = \"a.obj\"\nstacks = 8"),
        "object[0].stacks",
        Some(3),
    );
    assert_names(
        &error("[[object]]\nshape = \"plane\"\nstacks = 8"),
        "object[0].stacks",
        Some(3),
    );
    let sphere = |keys: &str| format!("[[object]]\nshape = \"sphere\"\n{keys}");
    let cases = [
        ("stacks = 1", "object[0].stacks", "must be in 2..=65536"),
        ("slices = 2", "object[0].slices", "must be in 3..=65536"),
        ("stacks = 65537", "object[0].stacks", "must be in 2..=65536"),
        (
            "slices = 99999999999",
            "object[0].slices",
            "must be in 3..=65536",
        ),
        ("stacks = 32.0", "object[0].stacks", "expected an integer"),
        (
            "stacks = 65536\nslices = 65536",
            "object[0]",
            "stacks * slices = 4294967296",
        ),
    ];
    for (keys, key, message) in cases {
        let e = error(&sphere(keys));
        assert_eq!(e.key(), Some(key), "{e}");
        assert!(e.to_string().contains(message), "{e}");
    }
    let s = parse(&sphere("stacks = 1024\nslices = 65536")).unwrap();
    assert_eq!(
        s.objects[0].geometry,
        Geometry::Sphere {
            stacks: 1024,
            slices: 65536
        }
    );
}

#[test]
fn syntax_errors_keep_toml_message_with_line() {
    let e = error("[camera]\nfovy = \n");
    assert!(matches!(e, SceneError::Syntax { .. }), "{e:?}");
    assert_eq!(e.line(), Some(2), "{e}");
    assert!(e.to_string().starts_with("scenes/a.toml:2:"), "{e}");
    let e = error(&format!("{CUBE}[camera]\nnear = 1\nnear = 2\n"));
    assert_eq!(e.line(), Some(5), "{e}");
}

#[test]
fn no_input_panics() {
    // Every prefix of a full scene, cut at any character, parses or fails cleanly.
    for (i, _) in FULL.char_indices() {
        let _ = parse(&FULL[..i]);
    }
    let deep =
        |open: &str, close: &str| format!("a = {}1{}", open.repeat(5000), close.repeat(5000));
    let odd = [
        "\u{0}".to_string(),
        "a = 1\u{fffd}".to_string(),
        "[[object]]\nshape = \"sphere\"\nstacks = -9223372036854775808".to_string(),
        deep("[", "]"),
        deep("{b = ", "}"),
    ];
    for text in &odd {
        assert!(parse(text).is_err());
    }
}

#[test]
fn values_serde_could_read_otherwise_keep_the_checks_words() {
    let cases = [
        // serde's enums would take an inline table naming the variant.
        (
            with("shading", "mode = { flat = {} }"),
            "scenes/a.toml:2: shading.mode = {...}: expected a string",
        ),
        // A date-time is not a string, nor a number, nor a term.
        (
            "[[object]]\nmesh = 1979-05-27".to_string(),
            "scenes/a.toml:2: object[0].mesh = 1979-05-27: expected a string",
        ),
        (
            with("camera", "near = 07:32:00"),
            "scenes/a.toml:2: camera.near = 07:32:00: expected a number",
        ),
        (
            with("shading", "terms = [1979-05-27]"),
            "scenes/a.toml:2: shading.terms = [1979-05-27]: expected an array of \"ambient\", \
             \"diffuse\", \"specular\"",
        ),
        // Dotted keys make a table, whose span is also its first key's.
        (
            with("camera", "far.x = 100.0"),
            "scenes/a.toml:2: camera.far = {...}: expected a number",
        ),
        // Serde would read [f64; 3] from the first three of four.
        (
            with("camera", "eye = [0, 0, 3, 4]"),
            "scenes/a.toml:2: camera.eye = [0, 0, 3, 4]: expected an array of 3 numbers",
        ),
        // A value of the wrong type is still read to its end: what TOML cannot hold fails.
        (
            with("camera", "eye = [[0, 1e400], 0, 0]"),
            "scenes/a.toml:2: camera.eye[0][1]: floating-point number overflowed",
        ),
        (
            with("camera", "fovy = { a = 9223372036854775808 }"),
            "scenes/a.toml:2: camera.fovy.a: u64 value was too large",
        ),
    ];
    for (text, expected) in &cases {
        assert_eq!(error(text).to_string(), *expected, "{text}");
    }
    // A long value is cut after 60 characters.
    let deep = format!("{}1{}", "[".repeat(40), "]".repeat(40));
    let e = error(&with("camera", &format!("eye = {deep}")));
    assert_eq!(
        e.to_string(),
        format!(
            "scenes/a.toml:2: camera.eye = {}1{}...: expected an array of 3 numbers",
            "[".repeat(40),
            "]".repeat(19)
        )
    );
    let long = format!("[\"{}\"]", "é".repeat(5000));
    let e = error(&with("shading", &format!("terms = {long}")));
    assert!(
        e.to_string().starts_with(&format!(
            "scenes/a.toml:2: shading.terms = [\"{}...: unknown term \"{}\"",
            "é".repeat(58),
            "é".repeat(5000)
        )),
        "{e}"
    );
}
