//! Material libraries (MTL) through tobj, checked first so that every error names the file,
//! the line and the key (tobj's carry neither, and it panics on a colour of fewer than 3
//! numbers).

use std::collections::HashMap;
use std::ops::RangeInclusive;
use std::path::Path;
use std::str::SplitWhitespace;

use glam::DVec3;

use crate::appearance::{MAX_LIGHTING_VALUE, Material};
use crate::input::{MAX_MTL_BYTES, References, read_file_limited, resolve_reference};
use crate::mesh::{LoadNote, MeshError};

/// The materials of an OBJ's libraries, in the order they were read.
#[derive(Default)]
pub(super) struct Libraries {
    pub(super) materials: Vec<Material>,
    /// A name defined twice names the later one (as in tobj).
    pub(super) by_name: HashMap<String, usize>,
}

impl Libraries {
    /// Reads the library `name` (relative to the OBJ's folder), named at `line` of `obj`. A
    /// library that does not exist is a warning (what Blender, three.js and tobj do): its
    /// materials' faces get the default material. So is one outside the OBJ's folder when
    /// `references` confines them (an exporter's absolute path, often): it is not read.
    pub(super) fn read(
        &mut self,
        obj: &Path,
        line: u32,
        name: &str,
        references: References,
    ) -> Result<Option<LoadNote>, MeshError> {
        let mtl = match resolve_reference(obj, Path::new(name), references) {
            Ok(mtl) => mtl,
            Err(why) => {
                return Ok(Some(LoadNote::warning(format!(
                    "{}:{line}: mtllib {name}: {why}; it is not read, and its materials are left out",
                    obj.display()
                ))));
            }
        };
        if let Err(e) = std::fs::metadata(&mtl)
            && e.kind() == std::io::ErrorKind::NotFound
        {
            return Ok(Some(LoadNote::warning(format!(
                "{}: cannot read: {e} (the material library named at {}:{line}); its \
                 materials are left out",
                mtl.display(),
                obj.display()
            ))));
        }
        let text = read_mtl(&mtl, obj, line)?;
        let (materials, by_name) = tobj::load_mtl_buf(&mut text.as_bytes())
            .map_err(|e| MeshError::invalid(&mtl, None, format!("cannot parse: {e}")))?;
        let first = self.materials.len();
        self.materials.extend(materials.iter().map(material));
        let named = by_name.into_iter().map(|(name, i)| (name, first + i));
        self.by_name.extend(named);
        Ok(None)
    }
}

/// The text of the material library `mtl` named at `line` of `obj`, checked.
fn read_mtl(mtl: &Path, obj: &Path, line: u32) -> Result<String, MeshError> {
    let bytes =
        read_file_limited(mtl, MAX_MTL_BYTES, "a material library").map_err(|e| MeshError::Io {
            file: mtl.to_path_buf(),
            message: format!(
                "{e} (the material library named at {}:{line})",
                obj.display()
            ),
        })?;
    // A byte-order mark (some Windows editors write one) is not part of the first statement.
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    let text = String::from_utf8_lossy(bytes).into_owned();
    check_mtl(&text).map_err(|(line, message)| {
        MeshError::invalid(
            mtl,
            Some(line),
            format!("{message} (a material library of {})", obj.display()),
        )
    })?;
    Ok(text)
}

/// The largest lighting constant (Ka, Kd, Ks, Ke, Ns), as f32.
const MAX: f32 = MAX_LIGHTING_VALUE as f32;

/// The MTL statements tobj reads, checked the way tobj needs them (and Ka, Kd, Ks, Ke, Ns finite
/// and >= 0, as the lighting model needs them; `d` and `Tr` in 0..=1 and `Ni` finite and >= 0,
/// though gouraud does not use them, as a number that is not one is a broken file). Err:
/// (line, message).
fn check_mtl(text: &str) -> Result<(), (usize, String)> {
    let lighting_range = format!("values in 0..={MAX:e}");
    let lighting = |v: &[f32]| within(v, 0.0..=MAX, &lighting_range);
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let result = match key {
            "Ka" | "Kd" | "Ks" | "Ke" => floats::<3>(&mut words).and_then(|v| lighting(&v)),
            "Ns" => floats::<1>(&mut words).and_then(|v| lighting(&v)),
            "d" | "Tr" => {
                floats::<1>(&mut words).and_then(|v| within(&v, 0.0..=1.0, "a number in 0..=1"))
            }
            "Ni" => floats::<1>(&mut words)
                .and_then(|v| within(&v, 0.0..=f32::MAX, "a finite number >= 0")),
            "illum" => match words.next().map(str::parse::<u8>) {
                Some(Ok(_)) => Ok(()),
                _ => Err("an illumination model number 0 to 255".to_string()),
            },
            "newmtl" | "map_Ka" | "map_Kd" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns"
            | "map_ns" | "map_NS" | "bump" | "map_d"
                if words.next().is_none() =>
            {
                Err("a name".to_string())
            }
            _ => Ok(()),
        };
        result.map_err(|needs| (i + 1, format!("{key} needs {needs}")))?;
    }
    Ok(())
}

/// Ok where every value lies in `range`; else what the key `needs`, and what it has.
fn within(values: &[f32], range: RangeInclusive<f32>, needs: &str) -> Result<(), String> {
    if values.iter().all(|v| range.contains(v)) {
        Ok(())
    } else {
        Err(format!("{needs}, not {values:?}"))
    }
}

/// The first N words as numbers (f32, as tobj reads them); more are ignored, as tobj does.
fn floats<const N: usize>(words: &mut SplitWhitespace) -> Result<[f32; N], String> {
    let mut out = [0.0; N];
    for (i, slot) in out.iter_mut().enumerate() {
        let word = words
            .next()
            .ok_or_else(|| format!("{N} numbers, found {i}"))?;
        *slot = word
            .parse()
            .map_err(|_| format!("{N} numbers; '{word}' is not a number"))?;
    }
    Ok(out)
}

/// An MTL material; constants it does not give keep OpenGL's defaults.
fn material(m: &tobj::Material) -> Material {
    let base = Material::default();
    let rgb = |c: Option<[f32; 3]>, default| c.map_or(default, |c| DVec3::from_array(c.map(widen)));
    Material {
        ka: rgb(m.ambient, base.ka),
        kd: rgb(m.diffuse, base.kd),
        ks: rgb(m.specular, base.ks),
        shininess: m.shininess.map_or(base.shininess, widen),
        ke: rgb(m.emissive, base.ke),
    }
}

/// tobj reads MTL numbers as f32; the f32's shortest decimal form is the number as written in
/// the file (0.8, not 0.800000011920929).
fn widen(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mtl_numbers_keep_their_decimal_value() {
        assert_eq!(widen(0.8), 0.8);
        assert_eq!(widen(0.1), 0.1);
        assert_eq!(widen(32.0), 32.0);
    }

    #[test]
    fn mtl_keys_are_checked_with_their_line() {
        assert_eq!(
            check_mtl("newmtl a\nKd 0.5 0.5 0.5\nNs 10\nillum 2\n"),
            Ok(())
        );
        let fails = |text: &str| check_mtl(text).unwrap_err();
        assert_eq!(fails("newmtl a\n\nKd 1 1\n").0, 3);
        assert!(
            fails("Kd 1 1\n")
                .1
                .starts_with("Kd needs 3 numbers, found 2")
        );
        assert!(fails("Ks 1 x 1\n").1.contains("'x' is not a number"));
        assert!(
            fails("Ka 1 -1 1\n")
                .1
                .starts_with("Ka needs values in 0..=1e15")
        );
        assert!(fails("Ns nan\n").1.starts_with("Ns needs values"));
        assert!(fails("illum 256\n").1.starts_with("illum needs"));
        assert!(fails("newmtl\n").1.starts_with("newmtl needs a name"));
        // Not used, but a number that is not one is a broken file (issue 25).
        assert!(fails("d nan\n").1.starts_with("d needs a number in 0..=1"));
        assert!(fails("d 1.5\n").1.starts_with("d needs a number in 0..=1"));
        assert!(fails("Tr x\n").1.contains("'x' is not a number"));
        assert!(
            fails("Ni -5\n")
                .1
                .starts_with("Ni needs a finite number >= 0")
        );
        assert!(
            fails("Ni inf\n")
                .1
                .starts_with("Ni needs a finite number >= 0")
        );
        assert_eq!(check_mtl("d 0.5\nTr 0\nNi 1.45\n"), Ok(()));
    }
}
