//! One key's value, as serde typed it, checked against docs/scene-format.md: its type (where
//! serde found another), its range and its shape. Every failure names the key, its line and
//! the value as written.

use std::ops::{Range, RangeInclusive};

use glam::DVec3;

use super::error::{SceneError, Source};
use super::raw::{Leaf, Name, Numbers, Term, TermList};
use super::{MAX_LIGHTING_VALUE, Terms};

/// Where a key's value is written: what an error about it names.
pub(super) struct Place<'a> {
    source: &'a Source<'a>,
    /// The key's full path (`object[1].material.kd`).
    pub key: String,
    span: Range<usize>,
}

impl Place<'_> {
    pub fn line(&self) -> usize {
        self.source.line(&self.span)
    }

    /// An error about this key, showing its value.
    pub fn fail(&self, message: impl Into<String>) -> SceneError {
        let value = self.source.written(&self.span);
        self.source
            .invalid(Some(self.line()), Some(self.key.clone()), value, message)
    }
}

/// One key that was given: where, and its value if it has the type the key takes.
pub(super) struct Field<'a, T> {
    pub place: Place<'a>,
    value: Option<&'a T>,
}

/// The keys of one table (`table`: "" for the top level), each as a `Field` where given.
#[derive(Clone, Copy)]
pub(super) struct Keys<'a> {
    pub source: &'a Source<'a>,
    pub table: &'a str,
}

impl<'a> Keys<'a> {
    pub fn new(source: &'a Source<'a>, table: &'a str) -> Keys<'a> {
        Keys { source, table }
    }

    /// The key `name`, if it was given.
    pub fn get<T>(self, name: &str, leaf: &'a Option<Leaf<T>>) -> Option<Field<'a, T>> {
        leaf.as_ref().map(|leaf| Field {
            place: Place {
                source: self.source,
                key: join(self.table, name),
                span: leaf.span.clone(),
            },
            value: leaf.value.as_ref(),
        })
    }

    /// The key `name` checked, if it was given.
    pub fn check<T, U>(
        self,
        name: &str,
        leaf: &'a Option<Leaf<T>>,
        check: impl FnOnce(&Field<'a, T>) -> Result<U, SceneError>,
    ) -> Result<Option<U>, SceneError> {
        self.get(name, leaf).as_ref().map(check).transpose()
    }

    /// The key `name` checked if given, else `default`.
    pub fn or<T, U>(
        self,
        name: &str,
        leaf: &'a Option<Leaf<T>>,
        check: impl FnOnce(&Field<'a, T>) -> Result<U, SceneError>,
        default: U,
    ) -> Result<U, SceneError> {
        Ok(self.check(name, leaf, check)?.unwrap_or(default))
    }
}

impl<'a, T> Field<'a, T> {
    pub fn fail(&self, message: impl Into<String>) -> SceneError {
        self.place.fail(message)
    }

    /// The value, or `expected` where it has another type.
    fn typed(&self, expected: &str) -> Result<&'a T, SceneError> {
        self.value.ok_or_else(|| self.fail(expected))
    }
}

/// Where a field that may be absent was given.
pub(super) fn at<'f, T>(field: &'f Option<Field<'_, T>>) -> Option<&'f Place<'f>> {
    field.as_ref().map(|f| &f.place)
}

pub(super) fn join(table: &str, name: &str) -> String {
    if table.is_empty() {
        name.to_string()
    } else {
        format!("{table}.{name}")
    }
}

/// Checks the field if given, else takes the default.
pub(super) fn or<'a, T, U>(
    field: &Option<Field<'a, T>>,
    check: impl FnOnce(&Field<'a, T>) -> Result<U, SceneError>,
    default: U,
) -> Result<U, SceneError> {
    Ok(field.as_ref().map(check).transpose()?.unwrap_or(default))
}

impl Field<'_, f64> {
    /// A finite float; integers are accepted (`fovy = 60`).
    pub fn number(&self) -> Result<f64, SceneError> {
        let x = *self.typed("expected a number")?;
        x.is_finite()
            .then_some(x)
            .ok_or_else(|| self.fail("must be finite"))
    }

    pub fn number_where(&self, ok: fn(f64) -> bool, rule: &str) -> Result<f64, SceneError> {
        let x = self.number()?;
        if ok(x) { Ok(x) } else { Err(self.fail(rule)) }
    }

    pub fn positive(&self) -> Result<f64, SceneError> {
        self.number_where(|x| x > 0.0, "must be > 0")
    }

    pub fn non_negative(&self) -> Result<f64, SceneError> {
        self.number_where(|x| x >= 0.0, "must be >= 0")
    }
}

impl Field<'_, i64> {
    pub fn integer_in(&self, range: RangeInclusive<i64>) -> Result<u32, SceneError> {
        let i = *self.typed("expected an integer")?;
        match u32::try_from(i) {
            Ok(n) if range.contains(&i) => Ok(n),
            // `lo..=hi`, as a RangeInclusive writes itself.
            _ => Err(self.fail(format!("must be in {range:?}"))),
        }
    }
}

impl Field<'_, Numbers> {
    pub fn vec3(&self) -> Result<DVec3, SceneError> {
        let expected = "expected an array of 3 numbers";
        let numbers: Option<Vec<f64>> = self.typed(expected)?.iter().map(|n| n.value).collect();
        let v = match numbers.as_deref() {
            Some(&[x, y, z]) => DVec3::new(x, y, z),
            _ => return Err(self.fail(expected)),
        };
        v.is_finite()
            .then_some(v)
            .ok_or_else(|| self.fail("must be finite"))
    }

    /// Linear RGB: brighter than 1 is allowed (up to MAX_LIGHTING_VALUE), negative is not.
    pub fn color(&self) -> Result<DVec3, SceneError> {
        let c = self.vec3()?;
        if c.min_element() < 0.0 {
            Err(self.fail("must be >= 0 in each component"))
        } else if c.max_element() > MAX_LIGHTING_VALUE {
            Err(self.fail(too_bright()))
        } else {
            Ok(c)
        }
    }

    /// A direction: three finite numbers, not all zero; returned unit length.
    pub fn direction(&self) -> Result<DVec3, SceneError> {
        direction(self.vec3()?).ok_or_else(|| self.fail("must not be zero"))
    }

    /// Constant, linear, quadratic: each >= 0, not all zero (the light would be infinite).
    pub fn attenuation(&self) -> Result<DVec3, SceneError> {
        let k = self.vec3()?;
        if k.min_element() < 0.0 {
            Err(self.fail("must be >= 0 in each component"))
        } else if k == DVec3::ZERO {
            Err(self.fail("must not be all zero (the light would be infinitely bright)"))
        } else {
            Ok(k)
        }
    }
}

impl Field<'_, bool> {
    pub fn boolean(&self) -> Result<bool, SceneError> {
        self.typed("expected true or false").copied()
    }
}

impl Field<'_, String> {
    pub fn string(&self) -> Result<&str, SceneError> {
        self.typed("expected a string").map(String::as_str)
    }
}

impl<E: Copy> Field<'_, Name<E>> {
    /// One of the names of `E`.
    pub fn choice(&self) -> Result<E, SceneError> {
        match self.typed("expected a string")? {
            Name::Known(e) => Ok(*e),
            Name::Unknown { names, .. } => {
                let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
                Err(self.fail(format!("must be one of {}", quoted.join(", "))))
            }
        }
    }
}

impl Field<'_, TermList> {
    /// Distinct names of terms; an empty list is allowed (the image is black).
    pub fn terms(&self) -> Result<Terms, SceneError> {
        let expected = "expected an array of \"ambient\", \"diffuse\", \"specular\"";
        let mut terms = Terms::NONE;
        for item in self.typed(expected)? {
            let slot = match &item.value {
                Some(Name::Known(Term::Ambient)) => &mut terms.ambient,
                Some(Name::Known(Term::Diffuse)) => &mut terms.diffuse,
                Some(Name::Known(Term::Specular)) => &mut terms.specular,
                Some(Name::Unknown { name, .. }) => {
                    return Err(self.fail(format!("unknown term {name:?}: {expected}")));
                }
                None => return Err(self.fail(expected)),
            };
            if *slot {
                let name = self.place.source.written(&item.span).unwrap_or_default();
                return Err(self.fail(format!("{name} is listed twice")));
            }
            *slot = true;
        }
        Ok(terms)
    }
}

pub(super) fn too_bright() -> String {
    format!(
        "must be <= {MAX_LIGHTING_VALUE:e}: beyond it the shader's products (I_f*kd over all \
         lights, I_a*ka) overflow float32 into infinity, and infinity * 0 is NaN"
    )
}

/// `v` normalised without overflow, or None for zero.
pub(super) fn direction(v: DVec3) -> Option<DVec3> {
    let m = v.abs().max_element();
    (m > 0.0).then(|| (v / m).normalize())
}
