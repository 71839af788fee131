//! The scene format's keys as serde reads them: each table a struct that refuses unknown keys,
//! each leaf typed (`f64`, `i64`, `bool`, `String`, a name from an enum, an array of those).
//!
//! A leaf of the wrong type does not fail the document here: `Leaf` keeps it as "not a `T`", and
//! the checks (`check.rs`) report it in their order and words, with the ranges and the rules
//! between keys. What does fail here is what no TOML value may be (a number beyond f64 or i64)
//! and a table of the wrong shape; `Source::deserialize` names the key.

use std::fmt;
use std::marker::PhantomData;
use std::ops::Range;

use serde::Deserialize;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer, StrDeserializer};
use serde::de::{DeserializeOwned, Deserializer, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use toml::{Spanned, Value};

use super::{Cull, LightSpace, NormalSource, ShadingMode, SpecularModel};

/// Three numbers, as far as serde can tell: the count is checked with the values.
pub(super) type Numbers = Vec<Leaf<f64>>;

/// The terms of the lighting model, by name.
pub(super) type TermList = Vec<Leaf<Name<Term>>>;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub(super) struct RawDoc {
    pub ambient: Option<Leaf<Numbers>>,
    pub strict: Option<Leaf<bool>>,
    pub allow_outside: Option<Leaf<bool>>,
    pub output: Table<RawOutput>,
    pub camera: Table<RawCamera>,
    pub shading: Table<RawShading>,
    pub light: Vec<Spanned<Table<RawLight>>>,
    pub object: Vec<Spanned<Table<RawObject>>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOutput {
    pub width: Option<Leaf<i64>>,
    pub height: Option<Leaf<i64>>,
    pub background: Option<Leaf<Numbers>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCamera {
    pub eye: Option<Leaf<Numbers>>,
    pub target: Option<Leaf<Numbers>>,
    pub up: Option<Leaf<Numbers>>,
    pub projection: Option<Leaf<Name<ProjectionKind>>>,
    pub fovy: Option<Leaf<f64>>,
    pub ortho_height: Option<Leaf<f64>>,
    pub near: Option<Leaf<f64>>,
    pub far: Option<Leaf<f64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawShading {
    /// Accepted here too: a top-level `ambient` written after `[shading]` lands in this table.
    pub ambient: Option<Leaf<Numbers>>,
    /// The same for `strict` and `allow_outside`.
    pub strict: Option<Leaf<bool>>,
    pub allow_outside: Option<Leaf<bool>>,
    pub mode: Option<Leaf<Name<ShadingMode>>>,
    pub normals: Option<Leaf<Name<NormalSource>>>,
    pub crease_angle: Option<Leaf<f64>>,
    pub cull: Option<Leaf<Name<Cull>>>,
    pub terms: Option<Leaf<TermList>>,
    pub specular: Option<Leaf<Name<SpecularModel>>>,
    pub two_sided: Option<Leaf<bool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLight {
    #[serde(rename = "type")]
    pub kind: Option<Leaf<Name<LightType>>>,
    pub position: Option<Leaf<Numbers>>,
    pub direction: Option<Leaf<Numbers>>,
    pub space: Option<Leaf<Name<LightSpace>>>,
    pub color: Option<Leaf<Numbers>>,
    pub attenuation: Option<Leaf<Numbers>>,
    pub cutoff: Option<Leaf<f64>>,
    pub exponent: Option<Leaf<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObject {
    pub mesh: Option<Leaf<String>>,
    pub shape: Option<Leaf<Name<Shape>>>,
    pub stacks: Option<Leaf<i64>>,
    pub slices: Option<Leaf<i64>>,
    pub translate: Option<Leaf<Numbers>>,
    pub rotate: Option<Leaf<Numbers>>,
    pub scale: Option<Leaf<Numbers>>,
    pub material: Option<Table<RawMaterial>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMaterial {
    pub ka: Option<Leaf<Numbers>>,
    pub kd: Option<Leaf<Numbers>>,
    pub ks: Option<Leaf<Numbers>>,
    pub shininess: Option<Leaf<f64>>,
    pub ke: Option<Leaf<Numbers>>,
}

// The names of the format that are not the model's own enums (whose variants carry values).

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum ProjectionKind {
    Perspective,
    Orthographic,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum LightType {
    Point,
    Directional,
    Spot,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum Shape {
    Sphere,
    Cube,
    Plane,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum Term {
    Ambient,
    Diffuse,
    Specular,
}

/// A struct read only from a TOML table: serde's derive would also fill it from an array, by
/// position (`material = [[1, 1, 1], ...]`).
#[derive(Default)]
pub(super) struct Table<T>(pub T);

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
// Leaves.

/// A key's value: its span, and the value if serde could read it as a `T` (None: another type).
pub(super) struct Leaf<T> {
    pub span: Range<usize>,
    pub value: Option<T>,
}

/// What a leaf can be: a type serde reads from a TOML scalar, or an array of leaves.
pub(super) trait LeafType: DeserializeOwned {
    /// Read from a TOML array (element by element, each a leaf) rather than from a scalar.
    const ARRAY: bool = false;
}

impl LeafType for f64 {}
impl LeafType for i64 {}
impl LeafType for bool {}
impl LeafType for String {}
impl<E: DeserializeOwned> LeafType for Name<E> {}
impl<T: LeafType> LeafType for Vec<Leaf<T>> {
    const ARRAY: bool = true;
}

impl<'de, T: LeafType> Deserialize<'de> for Leaf<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let spanned = Spanned::<Typed<T>>::deserialize(deserializer)?;
        Ok(Leaf {
            span: spanned.span(),
            value: spanned.into_inner().0,
        })
    }
}

/// A value read as a `T` where it is one; None where it has another type.
struct Typed<T>(Option<T>);

impl<'de, T: LeafType> Deserialize<'de> for Typed<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(TypedVisitor(PhantomData))
    }
}

/// Takes any TOML value, with the errors `toml::Value` gives for the few that are not values
/// (an integer beyond i64), and hands it to `T`'s own `Deserialize`.
struct TypedVisitor<T>(PhantomData<T>);

/// `T` from one scalar; serde's error only says it is another type.
fn scalar<'de, T: Deserialize<'de>>(
    value: impl IntoDeserializer<'de, serde::de::value::Error>,
) -> Typed<T> {
    Typed(T::deserialize(value.into_deserializer()).ok())
}

impl<'de, T: LeafType> Visitor<'de> for TypedVisitor<T> {
    type Value = Typed<T>;

    /// `toml::Value`'s words, so that an integer TOML cannot hold is refused in the toml
    /// crate's own message.
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any valid TOML value")
    }

    fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Typed<T>, E> {
        Ok(scalar(v))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Typed<T>, E> {
        Ok(scalar(v))
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Typed<T>, E> {
        match i64::try_from(v) {
            Ok(v) => Ok(scalar(v)),
            Err(_) => Err(E::custom("u64 value was too large")),
        }
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Typed<T>, E> {
        Ok(scalar(v))
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Typed<T>, E> {
        Ok(scalar(v))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Typed<T>, A::Error> {
        if T::ARRAY {
            T::deserialize(SeqAccessDeserializer::new(seq)).map(|t| Typed(Some(t)))
        } else {
            // Read to the end all the same: a number TOML cannot hold inside still fails.
            Value::deserialize(SeqAccessDeserializer::new(seq)).map(|_| Typed(None))
        }
    }

    /// A table or a date-time: no leaf is one.
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Typed<T>, A::Error> {
        Value::deserialize(MapAccessDeserializer::new(map)).map(|_| Typed(None))
    }
}

/// A name from the unit variants of `E` (its serde names), or a string that is none of them,
/// with the names `E` has. Read only from a TOML string: serde's enum support would also take
/// an inline table (`mode = { flat = {} }`).
pub(super) enum Name<E> {
    Known(E),
    Unknown {
        name: String,
        names: &'static [&'static str],
    },
}

impl<'de, E: DeserializeOwned> Deserialize<'de> for Name<E> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        Ok(
            match E::deserialize(StrDeserializer::<NameError>::new(&name)) {
                Ok(e) => Name::Known(e),
                Err(NameError(names)) => Name::Unknown { name, names },
            },
        )
    }
}

/// The error of reading a name: serde's derive hands it the enum's names.
#[derive(Debug)]
struct NameError(&'static [&'static str]);

impl fmt::Display for NameError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "not one of {:?}", self.0)
    }
}

impl std::error::Error for NameError {}

impl serde::de::Error for NameError {
    fn custom<M: fmt::Display>(_: M) -> Self {
        NameError(&[])
    }

    fn unknown_variant(_: &str, expected: &'static [&'static str]) -> Self {
        NameError(expected)
    }
}
