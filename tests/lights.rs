//! The fixed-function extras beyond the lecture (directional and spot lights, attenuation,
//! emission, Blinn, two-sided lighting), each against the formula worked out here in f64.
//!
//! Most scenes are a 2x2 plane (corners (±1, 0, ±1)) under an orthographic camera straight above
//! or below its centre with the light on the same axis: all four corners then get the same
//! colour, so every pixel of the plane must be that one colour.

mod common;

use common::*;
use glam::DVec3;
use gouraud::render::RgbImage;
use gouraud::scene::Scene;

fn plane_scene(eye_y: f64, shading: &str, light: &str, material: &str) -> String {
    format!(
        r#"
ambient = [0.0, 0.0, 0.0]
[output]
width = 24
height = 24
[camera]
eye = [0.0, {eye_y}, 0.0]
up = [0.0, 0.0, -1.0]
projection = "orthographic"
ortho_height = 1.5
[shading]
{shading}
[[light]]
{light}
[[object]]
shape = "plane"
material = {material}
"#
    )
}

/// Every pixel equals `expected` (to 1/255): the view is filled by the plane.
#[track_caller]
fn assert_uniform(img: &RgbImage, expected: DVec3, what: &str) {
    let want = unorm8(expected);
    for y in 0..img.height() {
        for x in 0..img.width() {
            assert_close(
                img.get_pixel(x, y).0,
                want,
                1,
                &format!("{what} at ({x},{y})"),
            );
        }
    }
}

/// The corner (1, 0, 1) of the plane, where every corner's colour is the same.
const CORNER: DVec3 = DVec3::new(1.0, 0.0, 1.0);

#[test]
fn a_directional_light_has_the_same_angle_everywhere() {
    // Travelling down at 60 degrees from the normal: L = (sin 60, cos 60, 0), N.L = 0.5.
    let s60 = 60f64.to_radians().sin();
    let img = render_toml(
        &plane_scene(
            5.0,
            "terms = [\"diffuse\"]",
            &format!("type = \"directional\"\ndirection = [{}, -0.5, 0.0]", -s60),
            "{ kd = [0.9, 0.5, 0.3] }",
        ),
        &[],
    );
    assert_uniform(&img, DVec3::new(0.9, 0.5, 0.3) * 0.5, "directional");
}

#[test]
fn attenuation_divides_by_constant_linear_and_quadratic_terms_of_the_distance() {
    let light = DVec3::new(0.0, 2.0, 0.0);
    let img = render_toml(
        &plane_scene(
            5.0,
            "terms = [\"diffuse\"]",
            "position = [0.0, 2.0, 0.0]\nattenuation = [1.0, 0.5, 0.25]",
            "{ kd = [1.0, 0.8, 0.5] }",
        ),
        &[],
    );
    let d = (light - CORNER).length();
    let cos = (light - CORNER).normalize().y;
    let expected = DVec3::new(1.0, 0.8, 0.5) * cos / (1.0 + 0.5 * d + 0.25 * d * d);
    assert_uniform(&img, expected, "attenuated");
}

fn spot(cutoff: f64, exponent: f64) -> RgbImage {
    render_toml(
        &plane_scene(
            5.0,
            "terms = [\"diffuse\"]",
            &format!(
                "type = \"spot\"\nposition = [0.0, 2.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\n\
                 cutoff = {cutoff}\nexponent = {exponent}"
            ),
            "{ kd = [1.0, 1.0, 1.0] }",
        ),
        &[],
    )
}

#[test]
fn a_spot_light_lights_only_inside_its_cone_with_cos_to_the_exponent() {
    // The corners are at angle acos(2/sqrt(6)) = 35.26 degrees from the spot's axis.
    let light = DVec3::new(0.0, 2.0, 0.0);
    let to_corner = (CORNER - light).normalize();
    let cos_axis = to_corner.dot(DVec3::NEG_Y);
    let cos_surface = -to_corner.y;
    assert!((cos_axis.acos().to_degrees() - 35.26).abs() < 0.01);
    assert_uniform(
        &spot(40.0, 2.0),
        DVec3::ONE * cos_surface * cos_axis.powi(2),
        "inside the cone",
    );
    // Per vertex: every corner is outside a 30-degree cone, so the whole plane is dark.
    assert_uniform(&spot(30.0, 2.0), DVec3::ZERO, "outside the cone");
    // A cutoff of 180 is OpenGL's "no cone": a point light, the exponent ignored.
    assert_uniform(&spot(180.0, 50.0), DVec3::ONE * cos_surface, "cutoff 180");
}

#[test]
fn emission_adds_ke_whatever_the_lights_and_terms() {
    for terms in [
        "[]",
        "[\"diffuse\"]",
        "[\"ambient\", \"diffuse\", \"specular\"]",
    ] {
        let img = render_toml(
            &plane_scene(
                5.0,
                &format!("terms = {terms}"),
                "position = [0.0, -3.0, 0.0]", // below the plane: adds nothing
                "{ ka = [0.0, 0.0, 0.0], ke = [0.3, 0.2, 0.1] }",
            ),
            &[],
        );
        assert_uniform(
            &img,
            DVec3::new(0.3, 0.2, 0.1),
            &format!("emission, terms {terms}"),
        );
    }
}

#[test]
fn emission_comes_from_the_mtl_ke() {
    let obj =
        "mtllib glow.mtl\nusemtl glow\nv -1 0 -1\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nf 1 2 3\nf 1 3 4\n";
    let mtl = "newmtl glow\nKa 0 0 0\nKd 0 0 0\nKe 0.25 0.5 0.75\n";
    let toml = plane_scene(5.0, "", "position = [0.0, 2.0, 0.0]", "{}")
        .replace("shape = \"plane\"\nmaterial = {}", "mesh = \"glow.obj\"");
    let img = render_toml(&toml, &[("glow.obj", obj), ("glow.mtl", mtl)]);
    assert_uniform(&img, DVec3::new(0.25, 0.5, 0.75), "MTL Ke");
}

fn specular_plane(model: &str) -> RgbImage {
    render_toml(
        &plane_scene(
            5.0,
            &format!("terms = [\"specular\"]\nspecular = \"{model}\""),
            "position = [0.0, 3.0, 0.0]",
            "{ ks = [1.0, 1.0, 1.0], shininess = 10.0 }",
        ),
        &[],
    )
}

#[test]
fn blinn_uses_the_half_vector_and_phong_the_reflection() {
    let (eye, light, n) = (
        DVec3::new(0.0, 5.0, 0.0),
        DVec3::new(0.0, 3.0, 0.0),
        DVec3::Y,
    );
    let v = (eye - CORNER).normalize();
    let l = (light - CORNER).normalize();
    let r = 2.0 * n * n.dot(l) - l;
    let phong = r.dot(v).max(0.0).powf(10.0);
    let blinn = n.dot((l + v).normalize()).max(0.0).powf(10.0);
    assert!(
        blinn - phong > 0.1,
        "the two differ here: {phong} vs {blinn}"
    );
    assert_uniform(&specular_plane("phong"), DVec3::splat(phong), "Phong");
    assert_uniform(&specular_plane("blinn"), DVec3::splat(blinn), "Blinn");
}

fn underside(two_sided: bool) -> RgbImage {
    render_toml(
        &plane_scene(
            -5.0,
            &format!(
                "cull = \"none\"\ntwo_sided = {two_sided}\nterms = [\"ambient\", \"diffuse\"]"
            ),
            "position = [0.0, -3.0, 0.0]",
            "{ ka = [0.2, 0.2, 0.2], kd = [0.5, 0.7, 0.9] }",
        )
        .replace("ambient = [0.0, 0.0, 0.0]", "ambient = [0.5, 0.5, 0.5]"),
        &[],
    )
}

#[test]
fn two_sided_lighting_lights_the_back_with_the_opposite_normal() {
    // Seen from below, with the light below: the plane's normal (+y) faces away from the
    // light, so one-sided lighting leaves only the ambient term; two-sided lights the back
    // with N = -y.
    let light = DVec3::new(0.0, -3.0, 0.0);
    let cos = (light - CORNER).normalize().dot(DVec3::NEG_Y);
    let ambient = DVec3::splat(0.5 * 0.2);
    assert_uniform(&underside(false), ambient, "one-sided back");
    assert_uniform(
        &underside(true),
        ambient + DVec3::new(0.5, 0.7, 0.9) * cos,
        "two-sided back",
    );
}

#[test]
fn scenes_without_extras_get_the_lectures_variant() {
    let lecture = write_scene(
        &plane_scene(5.0, "", "position = [0.0, 3.0, 0.0]", "{}"),
        &[],
    );
    let scene = Scene::from_file(&lecture.scene).unwrap();
    let (_, prepared) = gouraud::render::render_scene(&scene, &validating()).unwrap();
    assert!(!prepared.plan.variant.extended);
    assert!(prepared.plan.extended.is_empty());
    // Two-sided with back faces culled has no effect: left out, and said so.
    let culled = write_scene(
        &plane_scene(5.0, "two_sided = true", "position = [0.0, 3.0, 0.0]", "{}"),
        &[],
    );
    let scene = Scene::from_file(&culled.scene).unwrap();
    let prepared = gouraud::render::prepare(&scene).unwrap();
    assert!(!prepared.plan.variant.extended);
    assert!(
        prepared
            .plan
            .left_out
            .iter()
            .any(|s| s.contains("two-sided"))
    );
}

#[test]
fn bad_light_keys_name_the_key() {
    let cases = [
        (
            "type = \"directional\"\ndirection = [0.0, 0.0, 0.0]",
            "light[0].direction",
            "must not be zero",
        ),
        (
            "type = \"directional\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.0, -1.0, 0.0]",
            "light[0].position",
            "only applies",
        ),
        (
            "type = \"directional\"\ndirection = [0.0, -1.0, 0.0]\nattenuation = [1.0, 0.0, 0.0]",
            "light[0].attenuation",
            "only applies",
        ),
        (
            "type = \"spot\"\nposition = [0.0, 1.0, 0.0]",
            "light[0].direction",
            "is required",
        ),
        (
            "type = \"spot\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncutoff = 120.0",
            "light[0].cutoff",
            "[0, 90]",
        ),
        (
            "position = [0.0, 1.0, 0.0]\ncutoff = 30.0",
            "light[0].cutoff",
            "only applies",
        ),
        (
            "position = [0.0, 1.0, 0.0]\nattenuation = [0.0, 0.0, 0.0]",
            "light[0].attenuation",
            "all zero",
        ),
        (
            "position = [0.0, 1.0, 0.0]\ntype = \"laser\"",
            "light[0].type",
            "must be one of",
        ),
    ];
    for (light, key, message) in cases {
        let text = format!("[[light]]\n{light}\n[[object]]\nshape = \"cube\"\n");
        let err =
            gouraud::scene::parse_scene_str(&text, std::path::Path::new("s.toml")).unwrap_err();
        assert_eq!(err.key(), Some(key), "{err}");
        assert!(err.to_string().contains(message), "{err}");
    }
}
