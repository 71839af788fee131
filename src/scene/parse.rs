//! Scene files (docs/scene-format.md): TOML text into the validated model of `super`.
//!
//! Two steps. Serde reads the document into `Raw*` structs, which rejects unknown keys (with the
//! key's span) and tables of the wrong shape. Every leaf is kept as a `Spanned<toml::Value>`, so
//! the type and range checks that follow are ours: they name the key, its line and its value.

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Range, RangeInclusive};
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Deserialize;
use serde::de::value::MapAccessDeserializer;
use serde::de::{Deserializer, MapAccess, Visitor};
use toml::de::{DeTable, DeValue};
use toml::{Spanned, Value};

use super::{
    Camera, Cull, Geometry, Light, LightKind, LightSpace, MAX_LIGHTING_VALUE, MaterialOverride,
    NormalSource, Object, Output, Projection, Scene, Shading, ShadingMode, SpecularModel, Terms,
};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{}: cannot read: {message}", file.display())]
    Io { file: PathBuf, message: String },
    /// The text is not TOML; `message` is the toml crate's.
    #[error("{}: {message}", location(.file, .line, .column))]
    Syntax {
        file: PathBuf,
        line: Option<usize>,
        column: Option<usize>,
        message: String,
    },
    /// A key the format does not have. `key` is its full path (`camera.fov`), `name` the key
    /// itself and `table` the path of the table holding it (empty for the top level).
    #[error("{}: unknown key '{name}' {}", location(.file, .line, &None), table_phrase(.table))]
    UnknownKey {
        file: PathBuf,
        line: Option<usize>,
        key: String,
        name: String,
        table: String,
    },
    /// A value of the wrong type or out of range, or a missing or contradictory key. `value` is
    /// the offending value as written, where there is one.
    #[error("{}: {}{message}", location(.file, .line, &None), key_prefix(.key, .value))]
    Invalid {
        file: PathBuf,
        line: Option<usize>,
        key: Option<String>,
        value: Option<String>,
        message: String,
    },
}

impl SceneError {
    /// The full path of the key the error is about (`object[1].material.kd`), where there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            SceneError::UnknownKey { key, .. } => Some(key),
            SceneError::Invalid { key, .. } => key.as_deref(),
            SceneError::Io { .. } | SceneError::Syntax { .. } => None,
        }
    }

    /// The 1-based line the error is about, where known.
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::Syntax { line, .. }
            | SceneError::UnknownKey { line, .. }
            | SceneError::Invalid { line, .. } => *line,
            SceneError::Io { .. } => None,
        }
    }
}

/// `file`, `file:line` or `file:line:column`.
fn location(file: &Path, line: &Option<usize>, column: &Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!("{}:{l}:{c}", file.display()),
        (Some(l), None) => format!("{}:{l}", file.display()),
        _ => file.display().to_string(),
    }
}

fn table_phrase(table: &str) -> String {
    if table.is_empty() {
        "at the top level".to_string()
    } else if table.contains(['.', '[']) {
        format!("in {table}")
    } else {
        format!("in [{table}]")
    }
}

/// `key = value: `, `key: ` or nothing.
fn key_prefix(key: &Option<String>, value: &Option<String>) -> String {
    match (key, value) {
        (Some(k), Some(v)) => format!("{k} = {v}: "),
        (Some(k), None) => format!("{k}: "),
        _ => String::new(),
    }
}

/// Parses and validates a scene. `file` is only named in errors and used to resolve relative
/// mesh paths (against its folder); the text is not read from it.
pub fn parse_scene_str(text: &str, file: &Path) -> Result<Scene, SceneError> {
    let doc = Doc { file, text };
    let raw = doc.raw_document()?;
    doc.scene(&raw)
}

// ---------------------------------------------------------------------------------------------
// The raw document: the format's keys, each leaf unchecked.

type Raw = Option<Spanned<Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDoc {
    ambient: Raw,
    output: Option<Table<RawOutput>>,
    camera: Option<Table<RawCamera>>,
    shading: Option<Table<RawShading>>,
    light: Option<Vec<Spanned<Table<RawLight>>>>,
    object: Option<Vec<Spanned<Table<RawObject>>>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    width: Raw,
    height: Raw,
    background: Raw,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    eye: Raw,
    target: Raw,
    up: Raw,
    projection: Raw,
    fovy: Raw,
    ortho_height: Raw,
    near: Raw,
    far: Raw,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawShading {
    /// Accepted here too: a top-level `ambient` written after `[shading]` lands in this table.
    ambient: Raw,
    mode: Raw,
    normals: Raw,
    crease_angle: Raw,
    cull: Raw,
    terms: Raw,
    specular: Raw,
    two_sided: Raw,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLight {
    #[serde(rename = "type")]
    kind: Raw,
    position: Raw,
    direction: Raw,
    space: Raw,
    color: Raw,
    attenuation: Raw,
    cutoff: Raw,
    exponent: Raw,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    mesh: Raw,
    shape: Raw,
    stacks: Raw,
    slices: Raw,
    translate: Raw,
    rotate: Raw,
    scale: Raw,
    material: Option<Table<RawMaterial>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    ka: Raw,
    kd: Raw,
    ks: Raw,
    shininess: Raw,
    ke: Raw,
}

/// A struct read only from a TOML table: serde's derive would also fill it from an array, by
/// position (`material = [[1, 1, 1], ...]`).
struct Table<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Table<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TableOnly<T>(PhantomData<T>);

        impl<'de, T: Deserialize<'de>> Visitor<'de> for TableOnly<T> {
            type Value = T;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table")
            }

            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                T::deserialize(MapAccessDeserializer::new(map))
            }
        }

        deserializer
            .deserialize_map(TableOnly(PhantomData))
            .map(Table)
    }
}

// ---------------------------------------------------------------------------------------------
// Errors from the toml crate, given a key path where the span points at one.

/// The document being parsed: errors name its file and turn byte offsets into lines.
struct Doc<'a> {
    file: &'a Path,
    text: &'a str,
}

impl Doc<'_> {
    fn raw_document(&self) -> Result<RawDoc, SceneError> {
        let root = DeTable::parse(self.text).map_err(|e| self.syntax_error(&e))?;
        RawDoc::deserialize(toml::de::Deserializer::from(root.clone()))
            .map_err(|e| self.serde_error(root.get_ref(), &e))
    }

    /// 1-based line and column (in characters) of a byte offset.
    fn position(&self, offset: usize) -> (usize, usize) {
        let before = self.text.get(..offset).unwrap_or(self.text);
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line = before.matches('\n').count() + 1;
        (line, before[line_start..].chars().count() + 1)
    }

    fn line(&self, span: Range<usize>) -> usize {
        self.position(span.start).0
    }

    fn syntax_error(&self, e: &toml::de::Error) -> SceneError {
        let position = e.span().map(|s| self.position(s.start));
        SceneError::Syntax {
            file: self.file.to_path_buf(),
            line: position.map(|p| p.0),
            column: position.map(|p| p.1),
            message: e.message().to_string(),
        }
    }

    /// Serde's errors carry a span but no key; find the key or value the span belongs to.
    fn serde_error(&self, root: &DeTable<'_>, e: &toml::de::Error) -> SceneError {
        let line = e.span().map(|s| self.line(s));
        let hit = e.span().and_then(|span| find_in_table(root, &span));
        match hit {
            // Serde only reports a key's own span for a key the struct does not have.
            Some((path, true)) => {
                let name = match path.last() {
                    Some(Segment::Key(k)) => k.to_string(),
                    _ => String::new(),
                };
                SceneError::UnknownKey {
                    file: self.file.to_path_buf(),
                    line,
                    key: path_string(&path),
                    table: path_string(&path[..path.len().saturating_sub(1)]),
                    name,
                }
            }
            Some((path, false)) => self.invalid(line, Some(path_string(&path)), None, plain(e)),
            None => self.invalid(line, None, None, plain(e)),
        }
    }

    fn invalid(
        &self,
        line: Option<usize>,
        key: Option<String>,
        value: Option<String>,
        message: impl Into<String>,
    ) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_path_buf(),
            line,
            key,
            value,
            message: message.into(),
        }
    }
}

/// Serde's words for TOML's things.
fn plain(e: &toml::de::Error) -> String {
    e.message()
        .replace("a sequence", "an array")
        .replace("invalid type: map", "invalid type: table")
        .replace("invalid type: sequence", "invalid type: array")
}

#[derive(Clone, Copy)]
enum Segment<'t> {
    Key(&'t str),
    Index(usize),
}

fn path_string(path: &[Segment<'_>]) -> String {
    let mut out = String::new();
    for segment in path {
        match segment {
            Segment::Key(k) if out.is_empty() => out.push_str(k),
            Segment::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Segment::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

type Hit<'t> = (Vec<Segment<'t>>, bool);

/// The path to the key (`true`) or value (`false`) whose span is exactly `span`.
fn find_in_table<'t>(table: &'t DeTable<'_>, span: &Range<usize>) -> Option<Hit<'t>> {
    table.iter().find_map(|(key, value)| {
        let here = Segment::Key(key.get_ref().as_ref());
        if key.span() == *span {
            return Some((vec![here], true));
        }
        find_in_value(value, span).map(|hit| prepend(here, hit))
    })
}

fn find_in_value<'t>(value: &'t Spanned<DeValue<'_>>, span: &Range<usize>) -> Option<Hit<'t>> {
    let inside = match value.get_ref() {
        DeValue::Table(t) => find_in_table(t, span),
        DeValue::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, v)| find_in_value(v, span).map(|hit| prepend(Segment::Index(i), hit))),
        _ => None,
    };
    inside.or_else(|| (value.span() == *span).then(|| (Vec::new(), false)))
}

fn prepend<'t>(segment: Segment<'t>, (mut path, is_key): Hit<'t>) -> Hit<'t> {
    path.insert(0, segment);
    (path, is_key)
}

// ---------------------------------------------------------------------------------------------
// Checking one value.

/// One key's raw value, with what its errors need.
struct Field<'a> {
    doc: &'a Doc<'a>,
    key: String,
    value: &'a Value,
    line: usize,
}

impl Doc<'_> {
    /// The field `name` of the table at `table` ("" for the top level), if it was given.
    fn field<'r>(&'r self, table: &str, name: &str, raw: &'r Raw) -> Option<Field<'r>> {
        raw.as_ref().map(|v| Field {
            doc: self,
            key: join(table, name),
            value: v.get_ref(),
            line: self.line(v.span()),
        })
    }
}

fn join(table: &str, name: &str) -> String {
    if table.is_empty() {
        name.to_string()
    } else {
        format!("{table}.{name}")
    }
}

/// Parses the field if given, else takes the default.
fn or<'a, T>(
    field: &Option<Field<'a>>,
    parse: impl FnOnce(&Field<'a>) -> Result<T, SceneError>,
    default: T,
) -> Result<T, SceneError> {
    Ok(field.as_ref().map(parse).transpose()?.unwrap_or(default))
}

impl Field<'_> {
    fn fail(&self, message: impl Into<String>) -> SceneError {
        let value = Some(show(self.value));
        self.doc
            .invalid(Some(self.line), Some(self.key.clone()), value, message)
    }

    /// A finite float; integers are accepted (`fovy = 60`).
    fn number(&self) -> Result<f64, SceneError> {
        let x = as_number(self.value).ok_or_else(|| self.fail("expected a number"))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.fail("must be finite"))
        }
    }

    fn number_where(&self, ok: fn(f64) -> bool, rule: &str) -> Result<f64, SceneError> {
        let x = self.number()?;
        if ok(x) { Ok(x) } else { Err(self.fail(rule)) }
    }

    fn integer_in(&self, range: RangeInclusive<i64>) -> Result<u32, SceneError> {
        let Value::Integer(i) = self.value else {
            return Err(self.fail("expected an integer"));
        };
        let (lo, hi) = (range.start(), range.end());
        match u32::try_from(*i) {
            Ok(n) if range.contains(i) => Ok(n),
            _ => Err(self.fail(format!("must be in {lo}..={hi}"))),
        }
    }

    fn vec3(&self) -> Result<DVec3, SceneError> {
        let items = match self.value {
            Value::Array(a) if a.len() == 3 => a.iter().map(as_number).collect::<Option<Vec<_>>>(),
            _ => None,
        };
        let v = match items.as_deref() {
            Some(&[x, y, z]) => DVec3::new(x, y, z),
            _ => return Err(self.fail("expected an array of 3 numbers")),
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.fail("must be finite"))
        }
    }

    /// Linear RGB: brighter than 1 is allowed (up to MAX_LIGHTING_VALUE), negative is not.
    fn color(&self) -> Result<DVec3, SceneError> {
        let c = self.vec3()?;
        if c.min_element() < 0.0 {
            Err(self.fail("must be >= 0 in each component"))
        } else if c.max_element() > MAX_LIGHTING_VALUE {
            Err(self.fail(too_bright()))
        } else {
            Ok(c)
        }
    }

    fn boolean(&self) -> Result<bool, SceneError> {
        match self.value {
            Value::Boolean(b) => Ok(*b),
            _ => Err(self.fail("expected true or false")),
        }
    }

    /// A direction: three finite numbers, not all zero; returned unit length.
    fn direction(&self) -> Result<DVec3, SceneError> {
        direction(self.vec3()?).ok_or_else(|| self.fail("must not be zero"))
    }

    /// Constant, linear, quadratic: each >= 0, not all zero (the light would be infinite).
    fn attenuation(&self) -> Result<DVec3, SceneError> {
        let k = self.vec3()?;
        if k.min_element() < 0.0 {
            Err(self.fail("must be >= 0 in each component"))
        } else if k == DVec3::ZERO {
            Err(self.fail("must not be all zero (the light would be infinitely bright)"))
        } else {
            Ok(k)
        }
    }

    fn string(&self) -> Result<&str, SceneError> {
        match self.value {
            Value::String(s) => Ok(s),
            _ => Err(self.fail("expected a string")),
        }
    }

    fn choice<T: Copy>(&self, options: &[(&str, T)]) -> Result<T, SceneError> {
        let s = self.string()?;
        options
            .iter()
            .find(|(name, _)| *name == s)
            .map(|&(_, t)| t)
            .ok_or_else(|| self.fail(format!("must be one of {}", quoted(options))))
    }

    /// Distinct names of terms; an empty list is allowed (the image is black).
    fn terms(&self) -> Result<Terms, SceneError> {
        let expected = "expected an array of \"ambient\", \"diffuse\", \"specular\"";
        let Value::Array(items) = self.value else {
            return Err(self.fail(expected));
        };
        let mut terms = Terms {
            ambient: false,
            diffuse: false,
            specular: false,
        };
        for item in items {
            let slot = match item.as_str() {
                Some("ambient") => &mut terms.ambient,
                Some("diffuse") => &mut terms.diffuse,
                Some("specular") => &mut terms.specular,
                Some(other) => return Err(self.fail(format!("unknown term {other:?}: {expected}"))),
                None => return Err(self.fail(expected)),
            };
            if *slot {
                return Err(self.fail(format!("{} is listed twice", show(item))));
            }
            *slot = true;
        }
        Ok(terms)
    }
}

fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn quoted<T>(options: &[(&str, T)]) -> String {
    let names: Vec<String> = options.iter().map(|(n, _)| format!("\"{n}\"")).collect();
    names.join(", ")
}

/// A value as TOML writes it, for messages; tables and long arrays are abbreviated.
fn show(v: &Value) -> String {
    let s = match v {
        Value::String(s) => format!("{s:?}"),
        Value::Integer(i) => i.to_string(),
        Value::Float(x) => show_float(*x),
        Value::Boolean(b) => b.to_string(),
        Value::Datetime(d) => d.to_string(),
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(show).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Table(_) => "{...}".to_string(),
    };
    match s.char_indices().nth(60) {
        Some((cut, _)) => format!("{}...", &s[..cut]),
        None => s,
    }
}

fn show_float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{x:?}")
    }
}

// ---------------------------------------------------------------------------------------------
// Building the model, table by table.

const MAX_SIZE: i64 = 16384;
const MAX_BANDS: i64 = 65536;
const MAX_SPHERE_QUADS: u64 = 1 << 26;

fn too_bright() -> String {
    format!(
        "must be <= {MAX_LIGHTING_VALUE:e}: beyond it the shader's products (I_f*kd over all \
         lights, I_a*ka) overflow float32 into infinity, and infinity * 0 is NaN"
    )
}

/// `|a x b| <= PARALLEL * |a| |b|`: the sine of the angle is too small for a usable basis.
const PARALLEL: f64 = 1e-6;

impl Doc<'_> {
    fn scene(&self, raw: &RawDoc) -> Result<Scene, SceneError> {
        let shading = raw.shading.as_ref().map(|t| &t.0);
        Ok(Scene {
            source: Some(self.file.to_path_buf()),
            ambient: self.ambient(&raw.ambient, shading.map(|s| &s.ambient))?,
            output: self.output(raw.output.as_ref().map(|t| &t.0))?,
            camera: self.camera(raw.camera.as_ref().map(|t| &t.0))?,
            shading: self.shading(shading)?,
            lights: self.lights(raw.light.as_deref().unwrap_or_default())?,
            objects: self.objects(raw.object.as_deref().unwrap_or_default())?,
        })
    }

    fn ambient(&self, top: &Raw, in_shading: Option<&Raw>) -> Result<DVec3, SceneError> {
        let top = self.field("", "ambient", top);
        let in_shading = in_shading.and_then(|raw| self.field("shading", "ambient", raw));
        match (top, in_shading) {
            (Some(_), Some(s)) => {
                Err(s.fail("ambient is also given at the top level; give it once"))
            }
            (Some(f), None) | (None, Some(f)) => f.color(),
            (None, None) => Ok(DVec3::splat(0.2)),
        }
    }

    fn output(&self, raw: Option<&RawOutput>) -> Result<Output, SceneError> {
        let default = RawOutput::default();
        let raw = raw.unwrap_or(&default);
        let size = |f: &Field| f.integer_in(1..=MAX_SIZE);
        Ok(Output {
            width: or(&self.field("output", "width", &raw.width), size, 512)?,
            height: or(&self.field("output", "height", &raw.height), size, 512)?,
            background: or(
                &self.field("output", "background", &raw.background),
                Field::color,
                DVec3::ZERO,
            )?,
        })
    }

    fn camera(&self, raw: Option<&RawCamera>) -> Result<Camera, SceneError> {
        let default = RawCamera::default();
        let raw = raw.unwrap_or(&default);
        let f = |name, raw| self.field("camera", name, raw);
        let (eye_f, target_f, up_f) = (
            f("eye", &raw.eye),
            f("target", &raw.target),
            f("up", &raw.up),
        );
        let eye = or(&eye_f, Field::vec3, DVec3::new(0.0, 0.0, 3.0))?;
        let target = or(&target_f, Field::vec3, DVec3::ZERO)?;
        let up = or(&up_f, Field::vec3, DVec3::Y)?;
        let basis = [&target_f, &eye_f, &up_f];
        self.check_view(eye, target, up, &basis)?;

        let fovy = or(
            &f("fovy", &raw.fovy),
            |f| f.number_where(|x| x > 0.0 && x < 180.0, "must be in (0, 180)"),
            60.0,
        )?;
        let height = or(
            &f("ortho_height", &raw.ortho_height),
            |f| f.number_where(|x| x > 0.0, "must be > 0"),
            2.0,
        )?;
        let projection = or(
            &f("projection", &raw.projection),
            |f| f.choice(&[("perspective", true), ("orthographic", false)]),
            true,
        )?;
        let (near_f, far_f) = (f("near", &raw.near), f("far", &raw.far));
        let near = or(&near_f, |f| f.number_where(|x| x > 0.0, "must be > 0"), 0.1)?;
        let far = or(&far_f, Field::number, 100.0)?;
        if far <= near {
            let message = format!("must be greater than camera.near ({near})");
            return Err(self.blame("camera.far", &[&far_f, &near_f], message));
        }
        Ok(Camera {
            eye,
            target,
            up,
            projection: if projection {
                Projection::Perspective { fovy_deg: fovy }
            } else {
                Projection::Orthographic { height }
            },
            near,
            far,
        })
    }

    /// gluLookAt needs a view direction and an up vector not along it.
    fn check_view(
        &self,
        eye: DVec3,
        target: DVec3,
        up: DVec3,
        fields: &[&Option<Field>; 3],
    ) -> Result<(), SceneError> {
        let [target_f, eye_f, up_f] = *fields;
        let view = target - eye;
        if view == DVec3::ZERO {
            let message = "equals camera.eye, the view direction is undefined";
            return Err(self.blame("camera.target", &[target_f, eye_f], message));
        }
        if !view.is_finite() {
            let message = "is too far from camera.eye (target - eye overflows)";
            return Err(self.blame("camera.target", &[target_f, eye_f], message));
        }
        let (Some(v), Some(u)) = (direction(view), direction(up)) else {
            return Err(self.blame("camera.up", &[up_f], "must not be zero"));
        };
        if v.cross(u).length() <= PARALLEL {
            let message = "is parallel to the view direction (camera.target - camera.eye)";
            return Err(self.blame("camera.up", &[up_f, target_f, eye_f], message));
        }
        Ok(())
    }

    /// An error about `key`, on the line of the first of `fields` given (the keys involved, most
    /// to blame first); shows the value when that field is `key` itself.
    fn blame(
        &self,
        key: &str,
        fields: &[&Option<Field>],
        message: impl Into<String>,
    ) -> SceneError {
        match fields.iter().find_map(|f| f.as_ref()) {
            Some(f) if f.key == key => f.fail(message),
            first => self.invalid(first.map(|f| f.line), Some(key.to_string()), None, message),
        }
    }

    fn shading(&self, raw: Option<&RawShading>) -> Result<Shading, SceneError> {
        let default = RawShading::default();
        let raw = raw.unwrap_or(&default);
        let f = |name, raw| self.field("shading", name, raw);
        Ok(Shading {
            mode: or(
                &f("mode", &raw.mode),
                |f| {
                    f.choice(&[
                        ("flat", ShadingMode::Flat),
                        ("smooth", ShadingMode::Smooth),
                        ("fragment", ShadingMode::Fragment),
                    ])
                },
                ShadingMode::Smooth,
            )?,
            normals: or(
                &f("normals", &raw.normals),
                |f| {
                    f.choice(&[
                        ("face", NormalSource::Face),
                        ("vertex", NormalSource::Vertex),
                        ("file", NormalSource::File),
                    ])
                },
                NormalSource::Vertex,
            )?,
            crease_angle_deg: or(
                &f("crease_angle", &raw.crease_angle),
                |f| f.number_where(|x| (0.0..=180.0).contains(&x), "must be in [0, 180]"),
                180.0,
            )?,
            cull: or(
                &f("cull", &raw.cull),
                |f| f.choice(&[("back", Cull::Back), ("none", Cull::None)]),
                Cull::Back,
            )?,
            terms: or(&f("terms", &raw.terms), Field::terms, Terms::ALL)?,
            specular: or(
                &f("specular", &raw.specular),
                |f| {
                    f.choice(&[
                        ("phong", SpecularModel::Phong),
                        ("blinn", SpecularModel::Blinn),
                    ])
                },
                SpecularModel::Phong,
            )?,
            two_sided: or(&f("two_sided", &raw.two_sided), Field::boolean, false)?,
        })
    }

    fn lights(&self, raw: &[Spanned<Table<RawLight>>]) -> Result<Vec<Light>, SceneError> {
        raw.iter()
            .enumerate()
            .map(|(i, light)| self.light(&format!("light[{i}]"), light))
            .collect()
    }

    fn light(&self, table: &str, raw: &Spanned<Table<RawLight>>) -> Result<Light, SceneError> {
        let line = self.line(raw.span());
        let light = &raw.get_ref().0;
        let f = |name, raw| self.field(table, name, raw);
        let required = |name: &str| {
            let key = Some(join(table, name));
            self.invalid(Some(line), key, None, "is required")
        };
        // Keys that only some kinds of light have: an error naming the key elsewhere.
        let only = |field: &Option<Field>, kinds: &str| match field {
            Some(f) => Err(f.fail(format!("only applies to {kinds}"))),
            None => Ok(()),
        };
        let kind_f = f("type", &light.kind);
        let kind = or(
            &kind_f,
            |f| f.choice(&[("point", 0u8), ("directional", 1), ("spot", 2)]),
            0,
        )?;
        let (position_f, direction_f) = (
            f("position", &light.position),
            f("direction", &light.direction),
        );
        let (cutoff_f, exponent_f) = (f("cutoff", &light.cutoff), f("exponent", &light.exponent));
        let attenuation_f = f("attenuation", &light.attenuation);
        let mut position = DVec3::ZERO;
        let mut direction = DVec3::NEG_Z;
        let kind = match kind {
            0 | 2 => {
                position = position_f
                    .as_ref()
                    .ok_or_else(|| required("position"))?
                    .vec3()?;
                if kind == 0 {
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
            _ => {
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
                &f("space", &light.space),
                |f| f.choice(&[("world", LightSpace::World), ("camera", LightSpace::Camera)]),
                LightSpace::World,
            )?,
            color: or(&f("color", &light.color), Field::color, DVec3::ONE)?,
            attenuation: or(&attenuation_f, Field::attenuation, DVec3::X)?,
        })
    }

    fn objects(&self, raw: &[Spanned<Table<RawObject>>]) -> Result<Vec<Object>, SceneError> {
        if raw.is_empty() {
            return Err(self.invalid(None, None, None, "the scene has no [[object]]"));
        }
        raw.iter()
            .enumerate()
            .map(|(i, object)| self.object(&format!("object[{i}]"), object))
            .collect()
    }

    fn object(&self, table: &str, raw: &Spanned<Table<RawObject>>) -> Result<Object, SceneError> {
        let line = self.line(raw.span());
        let object = &raw.get_ref().0;
        let f = |name, raw| self.field(table, name, raw);
        Ok(Object {
            geometry: self.geometry(table, line, object)?,
            translate: or(&f("translate", &object.translate), Field::vec3, DVec3::ZERO)?,
            rotate_deg: or(&f("rotate", &object.rotate), Field::vec3, DVec3::ZERO)?,
            scale: or(&f("scale", &object.scale), Field::vec3, DVec3::ONE)?,
            material: match &object.material {
                Some(Table(m)) => self.material(&join(table, "material"), m)?,
                None => MaterialOverride::default(),
            },
        })
    }

    fn geometry(&self, table: &str, line: usize, raw: &RawObject) -> Result<Geometry, SceneError> {
        let f = |name, raw| self.field(table, name, raw);
        let bands = [f("stacks", &raw.stacks), f("slices", &raw.slices)];
        let shape = match (f("mesh", &raw.mesh), f("shape", &raw.shape)) {
            (Some(_), Some(s)) => return Err(s.fail("give either mesh or shape, not both")),
            (None, None) => {
                let key = Some(table.to_string());
                return Err(self.invalid(Some(line), key, None, "needs a mesh or a shape"));
            }
            (Some(mesh), None) => {
                only_for_spheres(&bands)?;
                return Ok(Geometry::Mesh(self.mesh_path(&mesh)?));
            }
            (None, Some(s)) => s.choice(&[
                ("sphere", Shape::Sphere),
                ("cube", Shape::Cube),
                ("plane", Shape::Plane),
            ])?,
        };
        match shape {
            Shape::Sphere => self.sphere(table, line, &bands),
            Shape::Cube => only_for_spheres(&bands).map(|()| Geometry::Cube),
            Shape::Plane => only_for_spheres(&bands).map(|()| Geometry::Plane),
        }
    }

    fn sphere(
        &self,
        table: &str,
        line: usize,
        bands: &[Option<Field>; 2],
    ) -> Result<Geometry, SceneError> {
        let [stacks_f, slices_f] = bands;
        let stacks = or(stacks_f, |f| f.integer_in(2..=MAX_BANDS), 32)?;
        let slices = or(slices_f, |f| f.integer_in(3..=MAX_BANDS), 64)?;
        let quads = u64::from(stacks) * u64::from(slices);
        if quads > MAX_SPHERE_QUADS {
            let message =
                format!("stacks * slices = {quads} is over the limit of 2^26 = {MAX_SPHERE_QUADS}");
            return Err(self.invalid(Some(line), Some(table.to_string()), None, message));
        }
        Ok(Geometry::Sphere { stacks, slices })
    }

    /// Relative to the scene file's folder, as the format says.
    fn mesh_path(&self, mesh: &Field) -> Result<PathBuf, SceneError> {
        let path = mesh.string()?;
        if path.is_empty() {
            return Err(mesh.fail("must not be empty"));
        }
        Ok(match self.file.parent() {
            Some(folder) if !folder.as_os_str().is_empty() => folder.join(path),
            _ => PathBuf::from(path),
        })
    }

    fn material(&self, table: &str, raw: &RawMaterial) -> Result<MaterialOverride, SceneError> {
        let f = |name, raw| self.field(table, name, raw);
        let color = |name, raw| f(name, raw).as_ref().map(Field::color).transpose();
        Ok(MaterialOverride {
            ka: color("ka", &raw.ka)?,
            kd: color("kd", &raw.kd)?,
            ks: color("ks", &raw.ks)?,
            shininess: f("shininess", &raw.shininess)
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
}

#[derive(Clone, Copy)]
enum Shape {
    Sphere,
    Cube,
    Plane,
}

fn only_for_spheres(bands: &[Option<Field>; 2]) -> Result<(), SceneError> {
    match bands.iter().flatten().next() {
        Some(f) => Err(f.fail("only applies to shape = \"sphere\"")),
        None => Ok(()),
    }
}

/// `v` normalised without overflow, or None for zero.
fn direction(v: DVec3) -> Option<DVec3> {
    let m = v.abs().max_element();
    (m > 0.0).then(|| (v / m).normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;

    const FILE: &str = "scenes/a.toml";
    /// The smallest valid scene: one object, everything else defaulted.
    const CUBE: &str = "[[object]]\nshape = \"cube\"\n";

    fn parse(text: &str) -> Result<Scene, SceneError> {
        parse_scene_str(text, Path::new(FILE))
    }

    fn error(text: &str) -> SceneError {
        match parse(text) {
            Ok(_) => panic!("accepted an invalid scene:\n{text}"),
            Err(e) => e,
        }
    }

    /// A scene with `table` holding `line`, and a cube.
    fn with(table: &str, line: &str) -> String {
        format!("[{table}]\n{line}\n\n{CUBE}")
    }

    /// Asserts the error names `key` (and `line`, 1-based, when given).
    #[track_caller]
    fn assert_names(e: &SceneError, key: &str, line: Option<usize>) {
        assert_eq!(e.key(), Some(key), "{e}");
        if line.is_some() {
            assert_eq!(e.line(), line, "{e}");
        }
    }

    const FULL: &str = r#"
ambient = [0.3, 0.25, 0.2]

[output]
width = 640
height = 480
background = [0.1, 0.2, 0.3]

[camera]
eye = [1.0, 2.0, 5.0]
target = [0.0, 0.5, 0.0]
up = [0, 1, 0]
projection = "orthographic"
fovy = 45
ortho_height = 3.5
near = 0.5
far = 50.0

[shading]
mode = "flat"
normals = "face"
crease_angle = 30.0
cull = "none"
terms = ["specular", "ambient"]

[[light]]
position = [0.0, 2.0, 0.0]
space = "camera"
color = [0.0, 1.5, 0.0]

[[light]]
position = [-1, -2, -3]

[[object]]
mesh = "models/thing.obj"
translate = [1.0, 0.0, -1.0]
rotate = [90.0, 45.0, 0.0]
scale = [2.0, 2.0, -1.0]
material = { ka = [0.2, 0.2, 0.2], kd = [0.8, 0.7, 0.6], ks = [1.0, 1.0, 1.0], shininess = 32 }

[[object]]
shape = "sphere"
stacks = 8
slices = 16
material = { kd = [0.5, 0.5, 0.0] }
"#;

    #[test]
    fn full_scene_gives_every_value() {
        let s = parse(FULL).unwrap();
        assert_eq!(s.source.as_deref(), Some(Path::new(FILE)));
        assert_eq!(s.ambient, DVec3::new(0.3, 0.25, 0.2));
        assert_eq!(
            s.output,
            Output {
                width: 640,
                height: 480,
                background: DVec3::new(0.1, 0.2, 0.3),
            }
        );
        assert_eq!(
            s.camera,
            Camera {
                eye: DVec3::new(1.0, 2.0, 5.0),
                target: DVec3::new(0.0, 0.5, 0.0),
                up: DVec3::Y,
                projection: Projection::Orthographic { height: 3.5 },
                near: 0.5,
                far: 50.0,
            }
        );
        assert_eq!(
            s.shading,
            Shading {
                mode: ShadingMode::Flat,
                normals: NormalSource::Face,
                crease_angle_deg: 30.0,
                cull: Cull::None,
                terms: Terms {
                    ambient: true,
                    diffuse: false,
                    specular: true,
                },
                specular: SpecularModel::Phong,
                two_sided: false,
            }
        );
        assert_eq!(
            s.lights,
            vec![
                Light::point(
                    DVec3::new(0.0, 2.0, 0.0),
                    LightSpace::Camera,
                    DVec3::new(0.0, 1.5, 0.0),
                ),
                Light::point(DVec3::new(-1.0, -2.0, -3.0), LightSpace::World, DVec3::ONE),
            ]
        );
        assert_eq!(
            s.objects,
            vec![
                Object {
                    geometry: Geometry::Mesh(PathBuf::from("scenes/models/thing.obj")),
                    translate: DVec3::new(1.0, 0.0, -1.0),
                    rotate_deg: DVec3::new(90.0, 45.0, 0.0),
                    scale: DVec3::new(2.0, 2.0, -1.0),
                    material: MaterialOverride {
                        ka: Some(DVec3::splat(0.2)),
                        kd: Some(DVec3::new(0.8, 0.7, 0.6)),
                        ks: Some(DVec3::ONE),
                        shininess: Some(32.0),
                        ke: None,
                    },
                },
                Object {
                    geometry: Geometry::Sphere {
                        stacks: 8,
                        slices: 16,
                    },
                    translate: DVec3::ZERO,
                    rotate_deg: DVec3::ZERO,
                    scale: DVec3::ONE,
                    material: MaterialOverride {
                        kd: Some(DVec3::new(0.5, 0.5, 0.0)),
                        ..MaterialOverride::default()
                    },
                },
            ]
        );
        // Keys not given keep the base material's.
        let m = s.objects[1].material.apply(Material::default());
        assert_eq!(m.ks, Material::default().ks);
    }

    #[test]
    fn perspective_takes_fovy() {
        let s = parse(&with("camera", "fovy = 45\northo_height = 9")).unwrap();
        assert_eq!(
            s.camera.projection,
            Projection::Perspective { fovy_deg: 45.0 }
        );
    }

    #[test]
    fn absent_keys_take_the_defaults() {
        let s = parse(CUBE).unwrap();
        assert_eq!(s.ambient, DVec3::splat(0.2));
        assert_eq!(
            s.output,
            Output {
                width: 512,
                height: 512,
                background: DVec3::ZERO,
            }
        );
        assert_eq!(
            s.camera,
            Camera {
                eye: DVec3::new(0.0, 0.0, 3.0),
                target: DVec3::ZERO,
                up: DVec3::Y,
                projection: Projection::Perspective { fovy_deg: 60.0 },
                near: 0.1,
                far: 100.0,
            }
        );
        assert_eq!(
            s.shading,
            Shading {
                mode: ShadingMode::Smooth,
                normals: NormalSource::Vertex,
                crease_angle_deg: 180.0,
                cull: Cull::Back,
                terms: Terms::ALL,
                specular: SpecularModel::Phong,
                two_sided: false,
            }
        );
        assert!(s.lights.is_empty());
        assert_eq!(
            s.objects,
            vec![Object {
                geometry: Geometry::Cube,
                translate: DVec3::ZERO,
                rotate_deg: DVec3::ZERO,
                scale: DVec3::ONE,
                material: MaterialOverride::default(),
            }]
        );
        let sphere = parse("[[object]]\nshape = \"sphere\"").unwrap();
        assert_eq!(
            sphere.objects[0].geometry,
            Geometry::Sphere {
                stacks: 32,
                slices: 64
            }
        );
        let plane = parse("[[object]]\nshape = \"plane\"").unwrap();
        assert_eq!(plane.objects[0].geometry, Geometry::Plane);
    }

    #[test]
    fn empty_tables_take_the_defaults() {
        let text = format!("[output]\n[camera]\n[shading]\n{CUBE}\n[object.material]\n");
        let s = parse(&text).unwrap();
        assert_eq!(s, parse(CUBE).unwrap());
    }

    #[test]
    fn ambient_may_stand_in_shading() {
        let s = parse(&with(
            "shading",
            "mode = \"flat\"\nambient = [0.5, 0.5, 0.5]",
        ))
        .unwrap();
        assert_eq!(s.ambient, DVec3::splat(0.5));
        let e = error(&format!(
            "ambient = [0.1, 0.1, 0.1]\n{}",
            with("shading", "ambient = [0.5, 0.5, 0.5]")
        ));
        assert_names(&e, "shading.ambient", Some(3));
    }

    #[test]
    fn mesh_paths_resolve_against_the_scene_folder() {
        let text = "[[object]]\nmesh = \"m/x.obj\"";
        let at = |file: &str| match parse_scene_str(text, Path::new(file)).unwrap().objects[0]
            .geometry
            .clone()
        {
            Geometry::Mesh(p) => p,
            other => panic!("{other:?}"),
        };
        assert_eq!(at("scenes/a.toml"), Path::new("scenes/m/x.obj"));
        assert_eq!(at("/abs/dir/a.toml"), Path::new("/abs/dir/m/x.obj"));
        assert_eq!(at("a.toml"), Path::new("m/x.obj"));
        let absolute = parse("[[object]]\nmesh = \"/data/x.obj\"").unwrap();
        assert_eq!(
            absolute.objects[0].geometry,
            Geometry::Mesh(PathBuf::from("/data/x.obj"))
        );
    }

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
        let e =
            error("[[object]]\nshape = \"cube\"\nmaterial = [[1, 1, 1], [1, 1, 1], [1, 1, 1], 2]");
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
    fn the_example_scene_parses() {
        let text = include_str!("../../examples/exercise-1-yellow-metal.toml");
        let s = parse_scene_str(text, Path::new("examples/exercise-1-yellow-metal.toml")).unwrap();
        assert_eq!(s.ambient, DVec3::splat(0.5));
        assert_eq!(
            s.camera.projection,
            Projection::Perspective { fovy_deg: 50.0 }
        );
        assert_eq!(s.lights[0].space, LightSpace::Camera);
        assert_eq!(s.objects[0].material.shininess, Some(40.0));
    }

    #[test]
    fn the_peers_scenes_parse_if_present() {
        let Ok(dir) = std::fs::read_dir(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/peers/scenes"
        )) else {
            return;
        };
        for entry in dir.flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "toml") {
                Scene::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }
}
