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

use super::check::{Field, Place, at, direction, join, or, too_bright};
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
    let shading = raw.shading.as_ref().map(|t| &t.0);
    Ok(Scene {
        source: Some(src.file().to_path_buf()),
        ambient: ambient(src, &raw.ambient, shading)?,
        output: output(src, raw.output.as_ref().map(|t| &t.0))?,
        camera: camera(src, raw.camera.as_ref().map(|t| &t.0))?,
        shading: shading_of(src, shading)?,
        lights: lights(src, raw.light.as_deref().unwrap_or_default())?,
        objects: objects(src, raw.object.as_deref().unwrap_or_default())?,
        strict: flag(src, "strict", &raw.strict, shading.map(|s| &s.strict))?,
        allow_outside: flag(
            src,
            "allow_outside",
            &raw.allow_outside,
            shading.map(|s| &s.allow_outside),
        )?,
    })
}

fn ambient(
    src: &Source,
    top: &Option<Leaf<Numbers>>,
    shading: Option<&RawShading>,
) -> Result<DVec3, SceneError> {
    let top = Field::new(src, "", "ambient", top);
    let in_shading = shading.and_then(|s| Field::new(src, "shading", "ambient", &s.ambient));
    match (top, in_shading) {
        (Some(_), Some(s)) => Err(s.fail("ambient is also given at the top level; give it once")),
        (Some(f), None) | (None, Some(f)) => f.color(),
        (None, None) => Ok(DVec3::splat(0.2)),
    }
}

/// `strict` and `allow_outside`: a top-level key, or in `[shading]` (where TOML puts it when
/// written after that header), as `ambient`.
fn flag(
    src: &Source,
    name: &'static str,
    top: &Option<Leaf<bool>>,
    in_shading: Option<&Option<Leaf<bool>>>,
) -> Result<bool, SceneError> {
    let top = Field::new(src, "", name, top);
    let in_shading = in_shading.and_then(|s| Field::new(src, "shading", name, s));
    match (top, in_shading) {
        (Some(_), Some(s)) => Err(s.fail(format!(
            "{name} is also given at the top level; give it once"
        ))),
        (Some(f), None) | (None, Some(f)) => f.boolean(),
        (None, None) => Ok(false),
    }
}

fn output(src: &Source, raw: Option<&RawOutput>) -> Result<Output, SceneError> {
    let default = RawOutput::default();
    let raw = raw.unwrap_or(&default);
    let f = |name, raw| Field::new(src, "output", name, raw);
    let size = |f: &Field<i64>| f.integer_in(1..=MAX_SIZE);
    Ok(Output {
        width: or(&f("width", &raw.width), size, 512)?,
        height: or(&f("height", &raw.height), size, 512)?,
        background: or(
            &Field::new(src, "output", "background", &raw.background),
            Field::color,
            DVec3::ZERO,
        )?,
    })
}

fn camera(src: &Source, raw: Option<&RawCamera>) -> Result<Camera, SceneError> {
    let default = RawCamera::default();
    let raw = raw.unwrap_or(&default);
    let vector = |name, raw| Field::new(src, "camera", name, raw);
    let number = |name, raw| Field::new(src, "camera", name, raw);
    let (eye_f, target_f, up_f) = (
        vector("eye", &raw.eye),
        vector("target", &raw.target),
        vector("up", &raw.up),
    );
    let eye = or(&eye_f, Field::vec3, DVec3::new(0.0, 0.0, 3.0))?;
    let target = or(&target_f, Field::vec3, DVec3::ZERO)?;
    let up = or(&up_f, Field::vec3, DVec3::Y)?;
    check_view(src, eye, target, up, [at(&target_f), at(&eye_f), at(&up_f)])?;

    let fovy = or(
        &number("fovy", &raw.fovy),
        |f| f.number_where(|x| x > 0.0 && x < 180.0, "must be in (0, 180)"),
        60.0,
    )?;
    let height = or(
        &number("ortho_height", &raw.ortho_height),
        |f| f.number_where(|x| x > 0.0, "must be > 0"),
        2.0,
    )?;
    let projection = or(
        &Field::new(src, "camera", "projection", &raw.projection),
        Field::choice,
        ProjectionKind::Perspective,
    )?;
    let (near_f, far_f) = (number("near", &raw.near), number("far", &raw.far));
    let near = or(&near_f, |f| f.number_where(|x| x > 0.0, "must be > 0"), 0.1)?;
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

fn shading_of(src: &Source, raw: Option<&RawShading>) -> Result<Shading, SceneError> {
    let default = RawShading::default();
    let raw = raw.unwrap_or(&default);
    Ok(Shading {
        mode: or(
            &Field::new(src, "shading", "mode", &raw.mode),
            Field::choice,
            ShadingMode::Smooth,
        )?,
        normals: or(
            &Field::new(src, "shading", "normals", &raw.normals),
            Field::choice,
            NormalSource::Vertex,
        )?,
        crease_angle_deg: or(
            &Field::new(src, "shading", "crease_angle", &raw.crease_angle),
            |f| f.number_where(|x| (0.0..=180.0).contains(&x), "must be in [0, 180]"),
            180.0,
        )?,
        cull: or(
            &Field::new(src, "shading", "cull", &raw.cull),
            Field::choice,
            Cull::Back,
        )?,
        terms: or(
            &Field::new(src, "shading", "terms", &raw.terms),
            Field::terms,
            Terms::ALL,
        )?,
        specular: or(
            &Field::new(src, "shading", "specular", &raw.specular),
            Field::choice,
            SpecularModel::Phong,
        )?,
        two_sided: or(
            &Field::new(src, "shading", "two_sided", &raw.two_sided),
            Field::boolean,
            false,
        )?,
    })
}

fn lights(src: &Source, raw: &[Spanned<Table<RawLight>>]) -> Result<Vec<Light>, SceneError> {
    raw.iter()
        .enumerate()
        .map(|(i, l)| light(src, &format!("light[{i}]"), l))
        .collect()
}

/// A key that only some kinds of light (or shape) have: an error naming the key elsewhere.
fn only<T>(field: &Option<Field<T>>, kinds: &str) -> Result<(), SceneError> {
    match field {
        Some(f) => Err(f.fail(format!("only applies to {kinds}"))),
        None => Ok(()),
    }
}

fn light(src: &Source, table: &str, raw: &Spanned<Table<RawLight>>) -> Result<Light, SceneError> {
    let light = &raw.get_ref().0;
    let required = |name: &str| {
        let key = Some(join(table, name));
        src.invalid(Some(src.line(&raw.span())), key, None, "is required")
    };
    let kind = or(
        &Field::new(src, table, "type", &light.kind),
        Field::choice,
        LightType::Point,
    )?;
    let position_f = Field::new(src, table, "position", &light.position);
    let direction_f = Field::new(src, table, "direction", &light.direction);
    let cutoff_f = Field::new(src, table, "cutoff", &light.cutoff);
    let exponent_f = Field::new(src, table, "exponent", &light.exponent);
    let attenuation_f = Field::new(src, table, "attenuation", &light.attenuation);
    let mut position = DVec3::ZERO;
    let mut direction = DVec3::NEG_Z;
    let kind = match kind {
        LightType::Point | LightType::Spot => {
            position = position_f
                .as_ref()
                .ok_or_else(|| required("position"))?
                .vec3()?;
            if let LightType::Point = kind {
                only(&direction_f, "type = \"directional\" or \"spot\" lights")?;
                only(&cutoff_f, "type = \"spot\" lights")?;
                only(&exponent_f, "type = \"spot\" lights")?;
                LightKind::Point
            } else {
                direction = direction_f
                    .as_ref()
                    .ok_or_else(|| required("direction"))?
                    .direction()?;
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
                let exponent = or(
                    &exponent_f,
                    |f| f.number_where(|x| x >= 0.0, "must be >= 0"),
                    0.0,
                )?;
                LightKind::Spot {
                    cutoff_deg,
                    exponent,
                }
            }
        }
        LightType::Directional => {
            only(
                &position_f,
                "point and spot lights (a directional light has a direction)",
            )?;
            only(&cutoff_f, "type = \"spot\" lights")?;
            only(&exponent_f, "type = \"spot\" lights")?;
            only(
                &attenuation_f,
                "point and spot lights (a directional light is infinitely far)",
            )?;
            direction = direction_f
                .as_ref()
                .ok_or_else(|| required("direction"))?
                .direction()?;
            LightKind::Directional
        }
    };
    Ok(Light {
        kind,
        position,
        direction,
        space: or(
            &Field::new(src, table, "space", &light.space),
            Field::choice,
            LightSpace::World,
        )?,
        color: or(
            &Field::new(src, table, "color", &light.color),
            Field::color,
            DVec3::ONE,
        )?,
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
    let vector = |name, raw| Field::new(src, table, name, raw);
    Ok(Object {
        geometry: geometry(src, table, &raw.span(), object)?,
        translate: or(
            &vector("translate", &object.translate),
            Field::vec3,
            DVec3::ZERO,
        )?,
        rotate_deg: or(&vector("rotate", &object.rotate), Field::vec3, DVec3::ZERO)?,
        scale: or(&vector("scale", &object.scale), Field::vec3, DVec3::ONE)?,
        material: match &object.material {
            Some(Table(m)) => material(src, &join(table, "material"), m)?,
            None => MaterialOverride::default(),
        },
    })
}

fn geometry(
    src: &Source,
    table: &str,
    span: &Range<usize>,
    raw: &RawObject,
) -> Result<Geometry, SceneError> {
    let bands = [
        Field::new(src, table, "stacks", &raw.stacks),
        Field::new(src, table, "slices", &raw.slices),
    ];
    let shape = match (
        Field::new(src, table, "mesh", &raw.mesh),
        Field::new(src, table, "shape", &raw.shape),
    ) {
        (Some(_), Some(s)) => return Err(s.fail("give either mesh or shape, not both")),
        (None, None) => {
            let key = Some(table.to_string());
            let line = Some(src.line(span));
            return Err(src.invalid(line, key, None, "needs a mesh or a shape"));
        }
        (Some(mesh), None) => {
            only_for_spheres(&bands)?;
            return Ok(Geometry::Mesh(mesh_path(src, &mesh)?));
        }
        (None, Some(s)) => s.choice()?,
    };
    match shape {
        Shape::Sphere => sphere(src, table, span, &bands),
        Shape::Cube => only_for_spheres(&bands).map(|()| Geometry::Cube),
        Shape::Plane => only_for_spheres(&bands).map(|()| Geometry::Plane),
    }
}

fn only_for_spheres(bands: &[Option<Field<i64>>; 2]) -> Result<(), SceneError> {
    match bands.iter().flatten().next() {
        Some(f) => Err(f.fail("only applies to shape = \"sphere\"")),
        None => Ok(()),
    }
}

fn sphere(
    src: &Source,
    table: &str,
    span: &Range<usize>,
    [stacks_f, slices_f]: &[Option<Field<i64>>; 2],
) -> Result<Geometry, SceneError> {
    let stacks = or(stacks_f, |f| f.integer_in(2..=MAX_BANDS), 32)?;
    let slices = or(slices_f, |f| f.integer_in(3..=MAX_BANDS), 64)?;
    let quads = u64::from(stacks) * u64::from(slices);
    if quads > MAX_SPHERE_QUADS {
        let message =
            format!("stacks * slices = {quads} is over the limit of 2^26 = {MAX_SPHERE_QUADS}");
        let line = Some(src.line(span));
        return Err(src.invalid(line, Some(table.to_string()), None, message));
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
    let color = |name, raw| {
        Field::new(src, table, name, raw)
            .as_ref()
            .map(Field::color)
            .transpose()
    };
    Ok(MaterialOverride {
        ka: color("ka", &raw.ka)?,
        kd: color("kd", &raw.kd)?,
        ks: color("ks", &raw.ks)?,
        shininess: Field::new(src, table, "shininess", &raw.shininess)
            .as_ref()
            .map(|f| {
                let n = f.number_where(|x| x >= 0.0, "must be >= 0")?;
                if n > MAX_LIGHTING_VALUE {
                    Err(f.fail(too_bright()))
                } else {
                    Ok(n)
                }
            })
            .transpose()?,
        ke: color("ke", &raw.ke)?,
    })
}
