//! Scene files (docs/scene-format.md): TOML text into the validated model of `super`.
//!
//! Three steps. The toml crate parses the text (`Source`); serde reads it into the typed `Raw*`
//! structs (`raw.rs`), refusing unknown keys and tables of the wrong shape; then the tables are
//! checked and built here, key by key in a fixed order (`check.rs` for one key's value), so that
//! a file with several faults is always refused for the same one.

use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::DVec3;
use toml::Spanned;

use super::check::{Field, Keys, Place, at, direction, join, or, too_bright};
use super::error::{SceneError, Source};
use super::raw::{
    Leaf, LightType, Numbers, ProjectionKind, RawCamera, RawDoc, RawLight, RawMaterial, RawObject,
    RawOutput, RawShading, Shape, Table,
};
use super::{
    Camera, Cull, Geometry, Light, LightKind, LightSpace, MAX_LIGHTING_VALUE, MaterialOverride,
    NormalSource, Object, Output, Projection, Scene, Shading, ShadingMode, SpecularModel, Terms,
};

/// Parses and validates a scene. `file` is only named in errors and used to resolve relative
/// mesh paths (against its folder); the text is not read from it.
pub fn parse_scene_str(text: &str, file: &Path) -> Result<Scene, SceneError> {
    let source = Source::parse(text, file)?;
    let raw: RawDoc = source.deserialize()?;
    scene(&source, &raw)
}

const MAX_SIZE: i64 = 16384;
const MAX_BANDS: i64 = 65536;
const MAX_SPHERE_QUADS: u64 = 1 << 26;

/// `|a x b| <= PARALLEL * |a| |b|`: the sine of the angle is too small for a usable basis.
const PARALLEL: f64 = 1e-6;

fn scene(src: &Source, raw: &RawDoc) -> Result<Scene, SceneError> {
    let shading = &raw.shading.0;
    Ok(Scene {
        source: Some(src.file().to_path_buf()),
        ambient: top_level(
            src,
            "ambient",
            [&raw.ambient, &shading.ambient],
            Field::color,
            DVec3::splat(0.2),
        )?,
        output: output(src, &raw.output.0)?,
        camera: camera(src, &raw.camera.0)?,
        shading: shading_of(src, shading)?,
        lights: lights(src, &raw.light)?,
        objects: objects(src, &raw.object)?,
        strict: top_level(
            src,
            "strict",
            [&raw.strict, &shading.strict],
            Field::boolean,
            false,
        )?,
        allow_outside: top_level(
            src,
            "allow_outside",
            [&raw.allow_outside, &shading.allow_outside],
            Field::boolean,
            false,
        )?,
    })
}

/// `ambient`, `strict` and `allow_outside`: a top-level key, or in `[shading]` (where TOML
/// puts it when written after that header), but not both.
fn top_level<'a, T, U>(
    src: &'a Source,
    name: &str,
    [top, in_shading]: [&'a Option<Leaf<T>>; 2],
    check: impl FnOnce(&Field<'a, T>) -> Result<U, SceneError>,
    default: U,
) -> Result<U, SceneError> {
    let top = Keys::new(src, "").get(name, top);
    let in_shading = Keys::new(src, "shading").get(name, in_shading);
    match (top, in_shading) {
        (Some(_), Some(s)) => Err(s.fail(format!(
            "{name} is also given at the top level; give it once"
        ))),
        (f, None) | (None, f) => or(&f, check, default),
    }
}

fn output(src: &Source, raw: &RawOutput) -> Result<Output, SceneError> {
    let t = Keys::new(src, "output");
    let size = |f: &Field<i64>| f.integer_in(1..=MAX_SIZE);
    Ok(Output {
        width: t.or("width", &raw.width, size, 512)?,
        height: t.or("height", &raw.height, size, 512)?,
        background: t.or("background", &raw.background, Field::color, DVec3::ZERO)?,
    })
}

fn camera(src: &Source, raw: &RawCamera) -> Result<Camera, SceneError> {
    let t = Keys::new(src, "camera");
    let (eye_f, target_f, up_f) = (
        t.get("eye", &raw.eye),
        t.get("target", &raw.target),
        t.get("up", &raw.up),
    );
    let eye = or(&eye_f, Field::vec3, DVec3::new(0.0, 0.0, 3.0))?;
    let target = or(&target_f, Field::vec3, DVec3::ZERO)?;
    let up = or(&up_f, Field::vec3, DVec3::Y)?;
    check_view(src, eye, target, up, [at(&target_f), at(&eye_f), at(&up_f)])?;

    let fovy = t.or(
        "fovy",
        &raw.fovy,
        |f| f.number_where(|x| x > 0.0 && x < 180.0, "must be in (0, 180)"),
        60.0,
    )?;
    let height = t.or("ortho_height", &raw.ortho_height, Field::positive, 2.0)?;
    let projection = t.or(
        "projection",
        &raw.projection,
        Field::choice,
        ProjectionKind::Perspective,
    )?;
    let (near_f, far_f) = (t.get("near", &raw.near), t.get("far", &raw.far));
    let near = or(&near_f, Field::positive, 0.1)?;
    let far = or(&far_f, Field::number, 100.0)?;
    if far <= near {
        let message = format!("must be greater than camera.near ({near})");
        return Err(blame(
            src,
            "camera.far",
            &[at(&far_f), at(&near_f)],
            message,
        ));
    }
    Ok(Camera {
        eye,
        target,
        up,
        projection: match projection {
            ProjectionKind::Perspective => Projection::Perspective { fovy_deg: fovy },
            ProjectionKind::Orthographic => Projection::Orthographic { height },
        },
        near,
        far,
    })
}

/// gluLookAt needs a view direction and an up vector not along it.
fn check_view(
    src: &Source,
    eye: DVec3,
    target: DVec3,
    up: DVec3,
    [target_f, eye_f, up_f]: [Option<&Place>; 3],
) -> Result<(), SceneError> {
    let view = target - eye;
    if view == DVec3::ZERO {
        let message = "equals camera.eye, the view direction is undefined";
        return Err(blame(src, "camera.target", &[target_f, eye_f], message));
    }
    if !view.is_finite() {
        let message = "is too far from camera.eye (target - eye overflows)";
        return Err(blame(src, "camera.target", &[target_f, eye_f], message));
    }
    let (Some(v), Some(u)) = (direction(view), direction(up)) else {
        return Err(blame(src, "camera.up", &[up_f], "must not be zero"));
    };
    if v.cross(u).length() <= PARALLEL {
        let message = "is parallel to the view direction (camera.target - camera.eye)";
        return Err(blame(src, "camera.up", &[up_f, target_f, eye_f], message));
    }
    Ok(())
}

/// An error about `key`, on the line of the first of `places` given (the keys involved, most
/// to blame first); shows the value when that place is `key`'s own.
fn blame(
    src: &Source,
    key: &str,
    places: &[Option<&Place>],
    message: impl Into<String>,
) -> SceneError {
    match places.iter().flatten().next() {
        Some(p) if p.key == key => p.fail(message),
        first => src.invalid(
            first.map(|p| p.line()),
            Some(key.to_string()),
            None,
            message,
        ),
    }
}

fn shading_of(src: &Source, raw: &RawShading) -> Result<Shading, SceneError> {
    let t = Keys::new(src, "shading");
    Ok(Shading {
        mode: t.or("mode", &raw.mode, Field::choice, ShadingMode::Smooth)?,
        normals: t.or("normals", &raw.normals, Field::choice, NormalSource::Vertex)?,
        crease_angle_deg: t.or(
            "crease_angle",
            &raw.crease_angle,
            |f| f.number_where(|x| (0.0..=180.0).contains(&x), "must be in [0, 180]"),
            180.0,
        )?,
        cull: t.or("cull", &raw.cull, Field::choice, Cull::Back)?,
        terms: t.or("terms", &raw.terms, Field::terms, Terms::ALL)?,
        specular: t.or(
            "specular",
            &raw.specular,
            Field::choice,
            SpecularModel::Phong,
        )?,
        two_sided: t.or("two_sided", &raw.two_sided, Field::boolean, false)?,
    })
}

fn lights(src: &Source, raw: &[Spanned<Table<RawLight>>]) -> Result<Vec<Light>, SceneError> {
    raw.iter()
        .enumerate()
        .map(|(i, l)| light(src, &format!("light[{i}]"), l))
        .collect()
}

/// Keys that only some kinds of light (or shape) have: an error naming the first given.
fn only(places: &[Option<&Place>], kinds: &str) -> Result<(), SceneError> {
    match places.iter().flatten().next() {
        Some(p) => Err(p.fail(format!("only applies to {kinds}"))),
        None => Ok(()),
    }
}

const SPOT: &str = "type = \"spot\" lights";

fn light(src: &Source, table: &str, raw: &Spanned<Table<RawLight>>) -> Result<Light, SceneError> {
    let light = &raw.get_ref().0;
    let t = Keys::new(src, table);
    let kind = t.or("type", &light.kind, Field::choice, LightType::Point)?;
    let position_f = t.get("position", &light.position);
    let direction_f = t.get("direction", &light.direction);
    let cutoff_f = t.get("cutoff", &light.cutoff);
    let exponent_f = t.get("exponent", &light.exponent);
    let attenuation_f = t.get("attenuation", &light.attenuation);
    // A key the type needs: where it is missing, an error on the light's line.
    let required = |field: &Option<Field<Numbers>>,
                    name,
                    read: fn(&Field<Numbers>) -> Result<DVec3, SceneError>| {
        match field {
            Some(f) => read(f),
            None => {
                let (line, key) = (Some(src.line(&raw.span())), Some(join(table, name)));
                Err(src.invalid(line, key, None, "is required"))
            }
        }
    };
    let (kind, position, direction) = match kind {
        LightType::Point => {
            let position = required(&position_f, "position", |f| f.vec3())?;
            only(
                &[at(&direction_f)],
                "type = \"directional\" or \"spot\" lights",
            )?;
            only(&[at(&cutoff_f), at(&exponent_f)], SPOT)?;
            (LightKind::Point, position, DVec3::NEG_Z)
        }
        LightType::Spot => {
            let position = required(&position_f, "position", |f| f.vec3())?;
            let direction = required(&direction_f, "direction", |f| f.direction())?;
            let cutoff_deg = or(
                &cutoff_f,
                |f| {
                    f.number_where(
                        |x| (0.0..=90.0).contains(&x) || x == 180.0,
                        "must be in [0, 90], or 180 (no cone)",
                    )
                },
                45.0,
            )?;
            let exponent = or(&exponent_f, Field::non_negative, 0.0)?;
            let kind = LightKind::Spot {
                cutoff_deg,
                exponent,
            };
            (kind, position, direction)
        }
        LightType::Directional => {
            only(
                &[at(&position_f)],
                "point and spot lights (a directional light has a direction)",
            )?;
            only(&[at(&cutoff_f), at(&exponent_f)], SPOT)?;
            only(
                &[at(&attenuation_f)],
                "point and spot lights (a directional light is infinitely far)",
            )?;
            let direction = required(&direction_f, "direction", |f| f.direction())?;
            (LightKind::Directional, DVec3::ZERO, direction)
        }
    };
    Ok(Light {
        kind,
        position,
        direction,
        space: t.or("space", &light.space, Field::choice, LightSpace::World)?,
        color: t.or("color", &light.color, Field::color, DVec3::ONE)?,
        attenuation: or(&attenuation_f, Field::attenuation, DVec3::X)?,
    })
}

fn objects(src: &Source, raw: &[Spanned<Table<RawObject>>]) -> Result<Vec<Object>, SceneError> {
    if raw.is_empty() {
        return Err(src.invalid(None, None, None, "the scene has no [[object]]"));
    }
    raw.iter()
        .enumerate()
        .map(|(i, o)| object(src, &format!("object[{i}]"), o))
        .collect()
}

fn object(
    src: &Source,
    table: &str,
    raw: &Spanned<Table<RawObject>>,
) -> Result<Object, SceneError> {
    let object = &raw.get_ref().0;
    let t = Keys::new(src, table);
    Ok(Object {
        geometry: geometry(t, &raw.span(), object)?,
        translate: t.or("translate", &object.translate, Field::vec3, DVec3::ZERO)?,
        rotate_deg: t.or("rotate", &object.rotate, Field::vec3, DVec3::ZERO)?,
        scale: t.or("scale", &object.scale, Field::vec3, DVec3::ONE)?,
        material: match &object.material {
            Some(Table(m)) => material(src, &join(table, "material"), m)?,
            None => MaterialOverride::default(),
        },
    })
}

fn geometry(t: Keys, span: &Range<usize>, raw: &RawObject) -> Result<Geometry, SceneError> {
    let src = t.source;
    let bands = [t.get("stacks", &raw.stacks), t.get("slices", &raw.slices)];
    let spheres_only = || only(&[at(&bands[0]), at(&bands[1])], "shape = \"sphere\"");
    let shape = match (t.get("mesh", &raw.mesh), t.get("shape", &raw.shape)) {
        (Some(_), Some(s)) => return Err(s.fail("give either mesh or shape, not both")),
        (None, None) => {
            let key = Some(t.table.to_string());
            let line = Some(src.line(span));
            return Err(src.invalid(line, key, None, "needs a mesh or a shape"));
        }
        (Some(mesh), None) => {
            spheres_only()?;
            return Ok(Geometry::Mesh(mesh_path(src, &mesh)?));
        }
        (None, Some(s)) => s.choice()?,
    };
    match shape {
        Shape::Sphere => sphere(t, span, &bands),
        Shape::Cube => spheres_only().map(|()| Geometry::Cube),
        Shape::Plane => spheres_only().map(|()| Geometry::Plane),
    }
}

fn sphere(
    t: Keys,
    span: &Range<usize>,
    [stacks_f, slices_f]: &[Option<Field<i64>>; 2],
) -> Result<Geometry, SceneError> {
    let stacks = or(stacks_f, |f| f.integer_in(2..=MAX_BANDS), 32)?;
    let slices = or(slices_f, |f| f.integer_in(3..=MAX_BANDS), 64)?;
    let quads = u64::from(stacks) * u64::from(slices);
    if quads > MAX_SPHERE_QUADS {
        let message =
            format!("stacks * slices = {quads} is over the limit of 2^26 = {MAX_SPHERE_QUADS}");
        let line = Some(t.source.line(span));
        return Err(t
            .source
            .invalid(line, Some(t.table.to_string()), None, message));
    }
    Ok(Geometry::Sphere { stacks, slices })
}

/// Relative to the scene file's folder, as the format says.
fn mesh_path(src: &Source, mesh: &Field<String>) -> Result<PathBuf, SceneError> {
    let path = mesh.string()?;
    if path.is_empty() {
        return Err(mesh.fail("must not be empty"));
    }
    Ok(match src.file().parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder.join(path),
        _ => PathBuf::from(path),
    })
}

fn material(src: &Source, table: &str, raw: &RawMaterial) -> Result<MaterialOverride, SceneError> {
    let t = Keys::new(src, table);
    Ok(MaterialOverride {
        ka: t.check("ka", &raw.ka, Field::color)?,
        kd: t.check("kd", &raw.kd, Field::color)?,
        ks: t.check("ks", &raw.ks, Field::color)?,
        shininess: t.check("shininess", &raw.shininess, |f| {
            let n = f.non_negative()?;
            if n > MAX_LIGHTING_VALUE {
                Err(f.fail(too_bright()))
            } else {
                Ok(n)
            }
        })?,
        ke: t.check("ke", &raw.ke, Field::color)?,
    })
}
