//! OBJ + MTL through tobj.
//!
//! Before tobj parses the OBJ, a scan of our own walks the text: tobj's errors carry no line
//! number, and some things tobj does not report at all. It makes up a normal (the file's first,
//! or the previous corner's) for a corner without `vn` whenever the file has any `vn`; it fans
//! `l` polylines of 3 or more points into triangles; it drops `f` lines of 1 or 2 vertices; and
//! it panics on an MTL colour of fewer than 3 numbers. The scan records which corners name a normal and which
//! triangles come from polylines, and rejects the rest with the line.
use std::cell::{Cell, RefCell};
use std::path::{Path, PathBuf};
use std::str::SplitWhitespace;

use glam::DVec3;

use super::{MeshError, RawMesh};
use crate::input::{LimitedReader, MAX_MTL_BYTES, MAX_OBJ_BYTES, read_limited};
use crate::scene::{MAX_LIGHTING_VALUE, Material};

/// Loads every model and material group of an OBJ file into one mesh, with the materials of
/// its MTL files (relative to the OBJ's folder).
pub fn load_obj(path: &Path) -> Result<RawMesh, MeshError> {
    let io = |message| MeshError::Io {
        file: path.to_path_buf(),
        message,
    };
    // Plain v/vn/vt/f files (most large meshes) are parsed in parallel as they are read; the
    // same mesh. Anything else is read whole for the general path.
    let mut reader = LimitedReader::open(path, MAX_OBJ_BYTES, "an OBJ file").map_err(io)?;
    if reader.size.is_none() {
        // A pipe or device: read once, whole, then either path.
        let mut bytes = Vec::new();
        reader.read_into(&mut bytes, usize::MAX).map_err(io)?;
        return match super::obj_fast::parse(bytes) {
            Ok(raw) => Ok(raw),
            Err(bytes) => load_obj_bytes(path, &bytes),
        };
    }
    if let Some(raw) = super::obj_fast::parse_file(&mut reader).map_err(io)? {
        return Ok(raw);
    }
    drop(reader);
    let bytes = read_limited(path, MAX_OBJ_BYTES, "an OBJ file").map_err(io)?;
    load_obj_bytes(path, &bytes)
}

/// The general path: the scan below, then tobj.
pub(super) fn load_obj_bytes(path: &Path, bytes: &[u8]) -> Result<RawMesh, MeshError> {
    // Only comments and names can hold non-ASCII text; a stray Latin-1 byte there is harmless.
    let text = String::from_utf8_lossy(bytes);
    let scan = scan_obj(&text).map_err(|(line, message)| invalid(path, Some(line), message))?;
    let (models, materials) = run_tobj(path, &text, &scan)?;
    assemble(&models, &materials, &scan).map_err(|message| invalid(path, None, message))
}

fn invalid(file: &Path, line: Option<usize>, message: impl Into<String>) -> MeshError {
    MeshError::Invalid {
        file: file.to_path_buf(),
        line,
        message: message.into(),
    }
}

fn load_options() -> tobj::LoadOptions {
    tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    }
}

/// tobj on the OBJ text, loading each MTL through `read_mtl` so that its errors name the file.
fn run_tobj(
    obj: &Path,
    text: &str,
    scan: &Scan,
) -> Result<(Vec<tobj::Model>, Vec<tobj::Material>), MeshError> {
    // tobj asks for the libraries in the order of the `mtllib` lines.
    let next_mtllib = Cell::new(0);
    let mtl_error = RefCell::new(None);
    let loader = |name: &Path| {
        let line = scan
            .mtllib_lines
            .get(next_mtllib.replace(next_mtllib.get() + 1));
        read_mtl(obj, line.copied(), name)
            .and_then(|(mtl, text)| {
                tobj::load_mtl_buf(&mut text.as_bytes())
                    .map_err(|e| invalid(&mtl, None, format!("cannot parse: {e}")))
            })
            .map_err(|e| {
                mtl_error.borrow_mut().get_or_insert(e);
                tobj::LoadError::OpenFileFailed
            })
    };
    let loaded = tobj::load_obj_buf(&mut text.as_bytes(), &load_options(), loader);
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let (models, materials) =
        loaded.map_err(|e| invalid(obj, None, format!("tobj cannot load it: {e}")))?;
    // tobj reports a material error only through the loader, which returned above.
    Ok((models, materials.unwrap_or_default()))
}

/// The text of a material library named in `obj` (at `line`), checked.
fn read_mtl(obj: &Path, line: Option<usize>, name: &Path) -> Result<(PathBuf, String), MeshError> {
    let mtl = obj
        .parent()
        .map_or_else(|| name.to_path_buf(), |dir| dir.join(name));
    let named_at = match line {
        Some(line) => format!("{}:{line}", obj.display()),
        None => obj.display().to_string(),
    };
    let bytes =
        read_limited(&mtl, MAX_MTL_BYTES, "a material library").map_err(|e| MeshError::Io {
            file: mtl.clone(),
            message: format!("{e} (the material library named at {named_at})"),
        })?;
    let text = String::from_utf8_lossy(&bytes).into_owned();
    check_mtl(&text).map_err(|(line, message)| {
        invalid(
            &mtl,
            Some(line),
            format!("{message} (a material library of {})", obj.display()),
        )
    })?;
    Ok((mtl, text))
}

/// The MTL statements tobj reads, checked the way tobj needs them (and Ka, Kd, Ks, Ke, Ns finite
/// and >= 0, as the lighting model needs them). Err: (line, message).
fn check_mtl(text: &str) -> Result<(), (usize, String)> {
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let result = match key {
            "Ka" | "Kd" | "Ks" | "Ke" => floats::<3>(&mut words).and_then(|v| non_negative(&v)),
            "Ns" => floats::<1>(&mut words).and_then(|v| non_negative(&v)),
            "Ni" | "d" => floats::<1>(&mut words).map(drop),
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

fn non_negative(values: &[f32]) -> Result<(), String> {
    let max = MAX_LIGHTING_VALUE as f32;
    if values
        .iter()
        .all(|v| v.is_finite() && (0.0..=max).contains(v))
    {
        Ok(())
    } else {
        Err(format!("values in 0..={max:e}, not {values:?}"))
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

/// What the scan of the OBJ text learns that tobj does not say.
#[derive(Debug, Default)]
struct Scan {
    /// One per triangle tobj emits, in its order: faces in file order, each fanned from its
    /// first corner.
    triangles: Vec<TriangleInfo>,
    /// The line of each `mtllib`, in order.
    mtllib_lines: Vec<usize>,
}

#[derive(Clone, Copy, Debug)]
struct TriangleInfo {
    /// Whether each corner names a normal (`v//vn`, `v/vt/vn`).
    has_normal: [bool; 3],
    /// Fanned from an `l` polyline: not a surface, dropped.
    polyline: bool,
}

/// How many of each element the file has defined so far (what relative indices count from).
#[derive(Debug, Default)]
struct Counts {
    v: usize,
    vt: usize,
    vn: usize,
}

/// Err: (line, message).
fn scan_obj(text: &str) -> Result<Scan, (usize, String)> {
    let mut scan = Scan::default();
    let mut counts = Counts::default();
    for (i, line) in text.lines().enumerate() {
        scan_line(line, i + 1, &mut counts, &mut scan).map_err(|message| (i + 1, message))?;
    }
    Ok(scan)
}

fn scan_line(
    line: &str,
    number: usize,
    counts: &mut Counts,
    scan: &mut Scan,
) -> Result<(), String> {
    let mut words = line.split_whitespace();
    match words.next() {
        Some("v") => {
            check_position(words)?;
            counts.v += 1;
        }
        Some("vt") => {
            floats::<2>(&mut words).map_err(|e| format!("vt needs {e}"))?;
            counts.vt += 1;
        }
        Some("vn") => {
            // A non-finite or zero normal is no error: the corner's normal is generated.
            floats::<3>(&mut words).map_err(|e| format!("vn needs {e}"))?;
            counts.vn += 1;
        }
        Some("f") => scan_face(words, counts, false, &mut scan.triangles)?,
        Some("l") => scan_face(words, counts, true, &mut scan.triangles)?,
        Some("mtllib") => scan.mtllib_lines.push(number),
        Some("usemtl") if tobj_argument(line).is_empty() => {
            return Err("usemtl needs a material name".to_string());
        }
        _ => {}
    }
    Ok(())
}

/// What tobj takes as the name in `usemtl name`: everything after the first space.
fn tobj_argument(line: &str) -> &str {
    line.split_once(' ').map_or("", |(_, name)| name.trim())
}

/// `v x y z`, `v x y z w` or `v x y z r g b` (tobj's forms), giving a finite position.
fn check_position(mut words: SplitWhitespace) -> Result<(), String> {
    let xyz = floats::<3>(&mut words).map_err(|e| format!("v needs {e}"))?;
    let rest: Vec<&str> = words.collect();
    let w = match rest[..] {
        [] | [_, _, _] => 1.0,
        [w] => match w.parse::<f32>() {
            Ok(w) if w != 0.0 => w,
            _ => return Err(format!("v has a bad weight w '{w}'")),
        },
        _ => {
            return Err(format!(
                "v has {} numbers; it takes x y z, x y z w or x y z r g b",
                3 + rest.len()
            ));
        }
    };
    // tobj divides by w in f32.
    if xyz.iter().all(|c| (c / w).is_finite()) {
        Ok(())
    } else {
        Err(format!("vertex position {xyz:?} / {w} is not finite"))
    }
}

/// A face's or polyline's corners: each index valid; fanned into `out` as tobj does.
fn scan_face(
    words: SplitWhitespace,
    counts: &Counts,
    polyline: bool,
    out: &mut Vec<TriangleInfo>,
) -> Result<(), String> {
    let (mut first, mut previous, mut corners) = (false, false, 0);
    for (i, word) in words.enumerate() {
        let has_normal = scan_corner(word, counts)?;
        if i == 0 {
            first = has_normal;
        } else if i >= 2 {
            out.push(TriangleInfo {
                has_normal: [first, previous, has_normal],
                polyline,
            });
        }
        previous = has_normal;
        corners = i + 1;
    }
    // Polylines of 1 or 2 points are tobj's points and lines, which it skips.
    if !polyline && corners < 3 {
        return Err(format!("face has {corners} vertices; at least 3 needed"));
    }
    Ok(())
}

/// `v`, `v/vt`, `v//vn` or `v/vt/vn`, each index in range. Ok: whether it names a normal.
fn scan_corner(word: &str, counts: &Counts) -> Result<bool, String> {
    // An empty part (`v//vn`) gives no index.
    let mut parts = word
        .split('/')
        .map(|part| Some(part).filter(|p| !p.is_empty()));
    let (v, vt, vn) = (parts.next(), parts.next(), parts.next());
    if parts.next().is_some() {
        return Err(format!("'{word}' is not a face vertex (v/vt/vn)"));
    }
    let v = v
        .flatten()
        .ok_or_else(|| format!("face vertex '{word}' has no position index"))?;
    check_index(v, counts.v, "vertex")?;
    if let Some(vt) = vt.flatten() {
        check_index(vt, counts.vt, "texture coordinate")?;
    }
    match vn.flatten() {
        Some(vn) => check_index(vn, counts.vn, "normal").map(|()| true),
        None => Ok(false),
    }
}

/// An OBJ index: 1-based, or negative counting back from the last one defined so far.
fn check_index(word: &str, defined: usize, what: &str) -> Result<(), String> {
    let index: isize = word
        .parse()
        .map_err(|_| format!("{what} index '{word}' is not an integer"))?;
    if index == 0 {
        return Err(format!("{what} index 0: OBJ indices start at 1"));
    }
    // i > 0 names the i-th defined so far, i < 0 the |i|-th from the last: either way |i|.
    if index.unsigned_abs() <= defined {
        Ok(())
    } else {
        Err(format!(
            "{what} index {index} out of range ({defined} defined so far)"
        ))
    }
}

/// Concatenates tobj's models into one mesh. Err: a message (no line is known here).
fn assemble(
    models: &[tobj::Model],
    materials: &[tobj::Material],
    scan: &Scan,
) -> Result<RawMesh, String> {
    let mut raw = RawMesh {
        materials: materials.iter().map(material).collect(),
        ..RawMesh::default()
    };
    // Appended below if some triangle has no material.
    let default_material = raw.materials.len() as u32;
    let mut normals = Vec::new();
    let mut infos = scan.triangles.iter();
    for model in models {
        append_model(
            &mut raw,
            &mut normals,
            &model.mesh,
            &mut infos,
            default_material,
        )?;
    }
    if infos.next().is_some() {
        return Err("internal error: tobj gave fewer triangles than the file has".to_string());
    }
    if raw.triangles.is_empty() {
        return Err("has no faces".to_string());
    }
    if raw.triangle_materials.contains(&default_material) {
        raw.materials.push(Material::default());
    }
    raw.corner_normals = normals.iter().any(|n| !n[0].is_nan()).then_some(normals);
    Ok(raw)
}

fn append_model<'a>(
    raw: &mut RawMesh,
    normals: &mut Vec<[f32; 3]>,
    mesh: &tobj::Mesh,
    infos: &mut impl Iterator<Item = &'a TriangleInfo>,
    default_material: u32,
) -> Result<(), String> {
    let first = u32::try_from(raw.positions.len()).map_err(|_| "too many vertices")?;
    let count = mesh.positions.len() / 3;
    for p in mesh.positions.chunks_exact(3) {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(format!("non-finite vertex position {p:?}"));
        }
        raw.positions.push([p[0], p[1], p[2]]);
    }
    let material = mesh.material_id.map_or(default_material, |m| m as u32);
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let info = infos
            .next()
            .ok_or("internal error: tobj gave more triangles than the file has")?;
        if info.polyline {
            continue;
        }
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= count) {
            return Err(format!("vertex index {v} out of range ({count} vertices)"));
        }
        raw.triangles
            .push([first + tri[0], first + tri[1], first + tri[2]]);
        raw.triangle_materials.push(material);
        for k in 0..3 {
            normals.push(file_normal(mesh, 3 * t + k, info.has_normal[k]));
        }
    }
    Ok(())
}

/// The file's normal at a corner; NaN where the file names none (tobj then gives a made-up
/// one) or names one that is zero or not finite.
fn file_normal(mesh: &tobj::Mesh, corner: usize, named: bool) -> [f32; 3] {
    let index = mesh.normal_indices.get(corner).filter(|_| named);
    let normal = index.and_then(|&i| mesh.normals.get(3 * i as usize..3 * i as usize + 3));
    match normal {
        Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) && [x, y, z] != [0.0; 3] => {
            [x, y, z]
        }
        _ => [f32::NAN; 3],
    }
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
    use std::fs;

    use super::*;

    /// A scratch folder, removed when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("gouraud-obj-{}-{name}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn write(&self, name: &str, text: &str) -> PathBuf {
            let path = self.0.join(name);
            fs::write(&path, text).unwrap();
            path
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn load(name: &str, obj: &str) -> Result<RawMesh, MeshError> {
        let dir = TempDir::new(name);
        load_obj(&dir.write("mesh.obj", obj))
    }

    /// An OBJ read from a named pipe, which can be read only once: plain or not, the mesh a
    /// regular file of the same text gives.
    #[test]
    fn an_obj_from_a_pipe_is_read_once_by_either_path() {
        for (name, text) in [
            ("pipe-plain", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            // A polyline: not plain, tobj skips it.
            (
                "pipe-general",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n",
            ),
        ] {
            let dir = TempDir::new(name);
            let fifo = dir.0.join("mesh.obj");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if !made.is_ok_and(|s| s.success()) {
                eprintln!("no mkfifo here: skipped");
                return;
            }
            let writer = {
                let (fifo, text) = (fifo.clone(), text.to_string());
                std::thread::spawn(move || fs::write(fifo, text).unwrap())
            };
            let from_pipe = load_obj(&fifo).unwrap_or_else(|e| panic!("{name}: {e}"));
            writer.join().unwrap();
            let from_file = load(&format!("{name}-file"), text).unwrap();
            assert_eq!(from_pipe.positions, from_file.positions, "{name}");
            assert_eq!(from_pipe.triangles, from_file.triangles, "{name}");
            assert_eq!(from_pipe.triangles.len(), 1, "{name}");
        }
    }

    /// The error's (line, message), for an OBJ that must be invalid.
    fn invalid_at(name: &str, obj: &str) -> (Option<usize>, String) {
        match load(name, obj) {
            Err(MeshError::Invalid {
                file,
                line,
                message,
            }) => {
                assert!(file.ends_with("mesh.obj"), "{}", file.display());
                (line, message)
            }
            other => panic!("expected an invalid-OBJ error, got {other:?}"),
        }
    }

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    fn rgb(r: f64, g: f64, b: f64) -> DVec3 {
        DVec3::new(r, g, b)
    }

    #[test]
    fn two_material_groups_load_their_constants() {
        let dir = TempDir::new("materials");
        dir.write(
            "two.mtl",
            "# two materials\nnewmtl red\nKa 0.1 0 0\nKd 0.9 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\n\n\
             newmtl blue\nKd 0 0 1\n",
        );
        let obj =
            format!("mtllib two.mtl\n{SQUARE}f 1 2 3\nusemtl red\nf 1 3 4\nusemtl blue\nf 1 2 4\n");
        let raw = load_obj(&dir.write("mesh.obj", &obj)).unwrap();
        let red = Material {
            ka: rgb(0.1, 0.0, 0.0),
            kd: rgb(0.9, 0.1, 0.1),
            ks: rgb(0.5, 0.5, 0.5),
            shininess: 32.0,
            ke: DVec3::ZERO,
        };
        // Keys the MTL leaves out keep OpenGL's defaults.
        let blue = Material {
            kd: rgb(0.0, 0.0, 1.0),
            ..Material::default()
        };
        // The triangle before any usemtl gets a default material, appended last.
        assert_eq!(raw.materials, vec![red, blue, Material::default()]);
        assert_eq!(raw.triangle_materials, vec![2, 0, 1]);
        assert_eq!(raw.triangles.len(), 3);
        assert_eq!(raw.corner_normals, None);
        // Each usemtl starts a new tobj model: positions are concatenated, indices offset.
        let corners: Vec<[f32; 3]> = raw
            .triangles
            .iter()
            .flatten()
            .map(|&v| raw.positions[v as usize])
            .collect();
        let [a, b, c, d] = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        assert_eq!(corners, vec![a, b, c, a, c, d, a, b, d]);
    }

    #[test]
    fn without_materials_there_is_one_default() {
        let raw = load("nomtl", &format!("{SQUARE}f 1 2 3\n")).unwrap();
        assert_eq!(raw.materials, vec![Material::default()]);
        assert_eq!(raw.triangle_materials, vec![0]);
        // A usemtl naming no known material also means the default.
        let raw = load("unknown", &format!("{SQUARE}usemtl nothing\nf 1 2 3\n")).unwrap();
        assert_eq!(raw.materials, vec![Material::default()]);
    }

    #[test]
    fn polygons_are_fanned_into_triangles() {
        let raw = load("quad", &format!("{SQUARE}f 1 2 3 4\n")).unwrap();
        assert_eq!(raw.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        let pentagon = format!("{SQUARE}v 0.5 2 0\nf 1 2 3 5 4\n");
        let raw = load("pentagon", &pentagon).unwrap();
        assert_eq!(raw.triangles.len(), 3);
        assert_eq!(raw.triangle_materials, vec![0; 3]);
    }

    #[test]
    fn relative_indices_and_crlf() {
        let raw = load(
            "relative",
            "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf -3 -2 -1\r\n",
        )
        .unwrap();
        assert_eq!(
            raw.positions,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
        assert_eq!(raw.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn polylines_and_points_are_not_faces() {
        let raw = load("lines", &format!("{SQUARE}l 1 2 3 4\nl 1 2\nf 2 3 4\n")).unwrap();
        assert_eq!(raw.triangles.len(), 1);
        let (line, message) = invalid_at("onlylines", &format!("{SQUARE}l 1 2 3\n"));
        assert_eq!((line, message.as_str()), (None, "has no faces"));
    }

    #[test]
    fn file_normals_per_corner_with_gaps() {
        // Object "lit" names normals (the third one zero), object "bare" names none: tobj
        // would give its corners made-up normals.
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvn 0 0 0\n\
                   o lit\nf 1//1 2//1 3//2\no bare\nf 1 3 4\n";
        let raw = load("normals", obj).unwrap();
        assert_eq!(raw.triangles.len(), 2);
        assert_eq!(raw.positions.len(), 6, "one copy per model");
        assert_eq!(raw.triangles[1], [3, 4, 5]);
        let normals = raw.corner_normals.unwrap();
        assert_eq!(normals[..2], [[0.0, 0.0, 1.0]; 2]);
        assert!(
            normals[2..].iter().flatten().all(|c| c.is_nan()),
            "{normals:?}"
        );
    }

    #[test]
    fn bad_index_names_the_line() {
        let (line, message) = invalid_at("index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
        assert_eq!(line, Some(5));
        assert!(message.contains("index 4 out of range"), "{message}");
        let (line, message) = invalid_at("zero", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n");
        assert_eq!(line, Some(5));
        assert!(message.contains("index 0"), "{message}");
        let (line, _) = invalid_at("negative", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n");
        assert_eq!(line, Some(4));
        let (line, message) = invalid_at("normal", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n");
        assert_eq!(line, Some(4));
        assert!(message.contains("normal index 1"), "{message}");
        let (line, _) = invalid_at("notint", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
        assert_eq!(line, Some(4));
    }

    #[test]
    fn bad_vertex_names_the_line() {
        let (line, message) = invalid_at("vertex", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n");
        assert_eq!(line, Some(2));
        assert!(message.contains("'x'"), "{message}");
        let (line, message) = invalid_at("nan", "# c\nv 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
        assert_eq!(line, Some(4));
        assert!(message.contains("not finite"), "{message}");
        let (line, _) = invalid_at("short", "v 0 0\n");
        assert_eq!(line, Some(1));
        let (line, _) = invalid_at("w0", "v 1 1 1 0\n");
        assert_eq!(line, Some(1));
    }

    #[test]
    fn short_face_names_the_line() {
        let (line, message) = invalid_at("short-face", &format!("{SQUARE}f 1 2 3\nf 1 2\n"));
        assert_eq!(line, Some(6));
        assert!(message.contains("2 vertices"), "{message}");
        let (line, _) = invalid_at("empty-face", &format!("{SQUARE}f\n"));
        assert_eq!(line, Some(5));
    }

    #[test]
    fn an_obj_without_faces_is_an_error() {
        let err = load("nofaces", SQUARE).unwrap_err();
        assert!(err.to_string().ends_with("mesh.obj: has no faces"), "{err}");
    }

    #[test]
    fn a_missing_obj_is_an_io_error() {
        let dir = TempDir::new("missing");
        let path = dir.0.join("absent.obj");
        match load_obj(&path) {
            Err(MeshError::Io { file, .. }) => assert_eq!(file, path),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_missing_mtl_names_it_and_the_obj() {
        let dir = TempDir::new("missing-mtl");
        let obj = dir.write(
            "mesh.obj",
            &format!("# x\nmtllib gone.mtl\n{SQUARE}f 1 2 3\n"),
        );
        let err = load_obj(&obj).unwrap_err();
        match &err {
            MeshError::Io { file, message } => {
                assert_eq!(*file, dir.0.join("gone.mtl"));
                assert!(
                    message.contains(&format!("{}:2", obj.display())),
                    "{message}"
                );
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_mtl_values_name_the_file_and_key() {
        let dir = TempDir::new("bad-mtl");
        let obj = format!("mtllib bad.mtl\n{SQUARE}usemtl m\nf 1 2 3\n");
        let obj = dir.write("mesh.obj", &obj);
        let mtl = dir.0.join("bad.mtl");
        // Negative, non-finite, and too short (on which tobj itself would panic).
        for (text, key) in [
            ("newmtl m\nKd 0.5 -0.1 0.5\n", "Kd"),
            ("newmtl m\nNs inf\nKa 0 0 0\n", "Ns"),
            ("newmtl m\nKs 0.5\n", "Ks"),
            ("newmtl m\nKa 1 one 1\n", "Ka"),
        ] {
            fs::write(&mtl, text).unwrap();
            match load_obj(&obj) {
                Err(MeshError::Invalid {
                    file,
                    line,
                    message,
                }) => {
                    assert_eq!(file, mtl);
                    assert_eq!(line, Some(2), "{text}");
                    assert!(message.starts_with(key), "{message}");
                    assert!(message.contains("mesh.obj"), "{message}");
                }
                other => panic!("{text}: {other:?}"),
            }
        }
    }

    #[test]
    fn mtl_numbers_keep_their_decimal_value() {
        assert_eq!(widen(0.8), 0.8);
        assert_eq!(widen(0.1), 0.1);
        assert_eq!(widen(32.0), 32.0);
    }
}
