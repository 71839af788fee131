//! The normal at every corner, as the scene asked for it: the face's, a generated vertex
//! normal, or the file's (generated where it has none).
//!
//! All normal arithmetic is in f64 on the f32 input; only the final unit normals are rounded to
//! f32.

mod cap_tree;
mod shared;
mod smooth;
#[cfg(test)]
mod tests;

use glam::{DVec3, Vec3};

use self::smooth::Smoother;
use rayon::prelude::*;

use super::pages::MIN_PER_PIECE;
use super::provoking::is_faceted;
use super::weld::bits;
use super::{NormalOptions, RawMesh};
use crate::appearance::NormalSource;

/// The normal of last resort, where no face gives a direction (every face degenerate).
const FALLBACK_NORMAL: DVec3 = DVec3::Z;

/// Faces exactly at the crease angle still count as within it, despite rounding in the dot.
const CREASE_TOLERANCE: f64 = 1e-9;

/// The unit normal at every corner, 3 per triangle in the raw triangle order. Takes the
/// file's corner normals out of `raw` when it uses them all (normalised in place: a large
/// mesh's corner normals are its largest array).
pub(super) fn corner_normals(raw: &mut RawMesh, options: NormalOptions) -> CornerNormals {
    crate::trace::timed("normals", || choose(raw, options))
}

/// What `corner_normals` gives: the normal of every corner, and the weld of the positions
/// where it made one (`index` reuses it instead of hashing every position again).
pub(super) enum CornerNormals {
    /// 3 per triangle, in the raw triangle order.
    Corners {
        normals: Vec<[f32; 3]>,
        /// Per raw position, its welded vertex (bit-equal positions, -0.0 = 0.0, share one),
        /// and how many there are.
        welded: Option<(Vec<u32>, usize)>,
    },
    /// Every corner takes its triangle's normal (face normals where every face is proper).
    Triangles { normals: Vec<[f32; 3]> },
    /// Every corner takes the normal of its raw position: the file's per-position normals
    /// (`RawMesh::position_normals`), every one usable, normalised.
    RawPositions { normals: Vec<[f32; 3]> },
    /// Every corner takes the normal of its welded position (vertex normals at a crease
    /// angle of 180 without smoothing groups, where every position has a direction): one
    /// normal per welded vertex rather than three per triangle.
    WeldedPositions {
        /// Per raw position, its welded vertex.
        welded: Vec<u32>,
        /// Per welded vertex.
        normals: Vec<[f32; 3]>,
    },
}

impl CornerNormals {
    /// Whether each triangle's three corner normals are one (bit for bit, -0.0 = 0.0): then
    /// the last corner's normal is the triangle's (`mesh::provoking`).
    pub(super) fn is_faceted(&self, raw: &RawMesh) -> bool {
        match self {
            CornerNormals::Corners { normals, .. } => is_faceted(normals),
            CornerNormals::Triangles { .. } => true,
            CornerNormals::RawPositions { normals } => raw.triangles.iter().all(|tri| {
                let [a, b, c] = tri.map(|v| bits(normals[v as usize]));
                a == c && b == c
            }),
            CornerNormals::WeldedPositions { welded, normals } => raw.triangles.iter().all(|tri| {
                let [a, b, c] = tri.map(|v| bits(normals[welded[v as usize] as usize]));
                a == c && b == c
            }),
        }
    }

    /// The normal of corner `c` (3 * triangle + k, in the raw order).
    #[inline]
    pub(super) fn corner(&self, raw: &RawMesh, c: usize) -> [f32; 3] {
        let vertex = || raw.triangles[c / 3][c % 3] as usize;
        match self {
            CornerNormals::Corners { normals, .. } => normals[c],
            CornerNormals::Triangles { normals } => normals[c / 3],
            CornerNormals::RawPositions { normals } => normals[vertex()],
            CornerNormals::WeldedPositions { welded, normals } => {
                normals[welded[vertex()] as usize]
            }
        }
    }

    /// The normals 3 per triangle in the raw order, whichever way they are held.
    pub(super) fn into_per_corner(self, raw: &RawMesh) -> Vec<[f32; 3]> {
        match self {
            CornerNormals::Corners { normals, .. } => normals,
            held => (0..3 * raw.triangles.len())
                .map(|c| held.corner(raw, c))
                .collect(),
        }
    }
}

fn choose(raw: &mut RawMesh, options: NormalOptions) -> CornerNormals {
    let per_corner = |normals| CornerNormals::Corners {
        normals,
        welded: None,
    };
    if options.source != NormalSource::File {
        // Only the file mode reads them: free the largest array of the raw mesh now.
        raw.corner_normals = None;
        raw.position_normals = None;
    } else if let Some(normals) = &raw.position_normals {
        // One per position, each corner its position's: normalised once per position where
        // all are usable (the same arithmetic per value as per corner), else per corner.
        if normals.iter().all(usable) {
            let normals = raw.position_normals.take().unwrap_or_default();
            return CornerNormals::RawPositions {
                normals: normalized(normals),
            };
        }
        raw.expand_position_normals();
    }
    // Large files usually give every normal: then no face normal and no f64 copy is needed.
    if options.source == NormalSource::File
        && let Some(given) = all_file_normals(raw)
    {
        return per_corner(given);
    }
    let raw = &*raw;
    let crease = options.crease_angle_deg;
    // A file without any normal gets its generated ones: the vertex normals, through their
    // fast path where it applies (`file_corners` would give the same, bit for bit, at the
    // cost of an f64 normal per corner and a face normal per triangle: a bare PLY, OBJ or
    // glTF without normals loaded 2.4 times slower than the same mesh's STL).
    let no_file_normals = raw.corner_normals.is_none() && raw.position_normals.is_none();
    match options.source {
        NormalSource::Vertex if crease >= 180.0 => return shared::vertex_normals(raw),
        NormalSource::File if crease >= 180.0 && no_file_normals => {
            return shared::vertex_normals(raw);
        }
        NormalSource::Face => {
            if let Some(normals) = shared::face_normals_if_proper(raw) {
                return CornerNormals::Triangles { normals };
            }
        }
        _ => {}
    }
    let faces = face_normals(raw);
    let normals: Vec<DVec3> = match options.source {
        NormalSource::Face => face_corners(raw, &faces),
        NormalSource::Vertex => {
            let smoother = Smoother::new(raw, &faces, crease);
            (0..3 * faces.len()).map(|c| smoother.corner(c)).collect()
        }
        NormalSource::File => file_corners(raw, &faces, crease),
    };
    per_corner(normals.iter().map(|n| n.as_vec3().to_array()).collect())
}

/// The file's normals normalized, taken out of `raw`, when every corner has a usable one
/// (finite, not zero: what `try_normalize` takes): what `file_corners` gives then, without
/// its intermediate copies.
fn all_file_normals(raw: &mut RawMesh) -> Option<Vec<[f32; 3]>> {
    if !raw.corner_normals.as_ref()?.iter().all(usable) {
        return None;
    }
    Some(normalized(raw.corner_normals.take()?))
}

/// What `try_normalize` takes: finite, not zero.
pub(super) fn usable(n: &[f32; 3]) -> bool {
    n.iter().all(|c| c.is_finite()) && n.iter().any(|&c| c != 0.0)
}

/// A file's normal where it is usable, else `[NAN; 3]`: none (a generated one takes its place).
pub(super) fn file_normal(n: [f32; 3]) -> [f32; 3] {
    Some(n).filter(usable).unwrap_or([f32::NAN; 3])
}

/// Usable normals normalised in place, as `file_corners` normalises each.
fn normalized(mut normals: Vec<[f32; 3]>) -> Vec<[f32; 3]> {
    normals
        .par_iter_mut()
        .with_min_len(MIN_PER_PIECE)
        .for_each(|n| {
            // try_normalize's own arithmetic (self * length_recip), which cannot fail here.
            let v = Vec3::from_array(*n).as_dvec3();
            *n = (v * v.length_recip()).as_vec3().to_array();
        });
    normals
}

/// normalize(cross(p1 - p0, p2 - p0)) per triangle; None for a degenerate one (zero area or
/// non-finite).
fn face_normals(raw: &RawMesh) -> Vec<Option<DVec3>> {
    raw.triangles
        .iter()
        .map(|&tri| face_normal(raw, tri))
        .collect()
}

/// normalize(cross(p1 - p0, p2 - p0)); None for a degenerate triangle. The one definition
/// every path uses, so that they agree bit for bit.
fn face_normal(raw: &RawMesh, tri: [u32; 3]) -> Option<DVec3> {
    face_normal_at(corners(raw, tri))
}

/// `face_normal` of the triangle with these corners.
#[inline]
fn face_normal_at([a, b, c]: [DVec3; 3]) -> Option<DVec3> {
    (b - a).cross(c - a).try_normalize()
}

/// The interior angle at each corner of a triangle: the one definition every path uses.
fn triangle_angles(raw: &RawMesh, tri: [u32; 3]) -> [f64; 3] {
    angle_arguments_at(corners(raw, tri)).map(|(y, x)| y.atan2(x))
}

/// At each corner of the triangle with these corners, the (y, x) whose atan2 is its interior
/// angle: |e1 x e2| and e1 . e2 for its two edges (atan2 stays accurate for angles near 0 and
/// 180 degrees, unlike acos of the dot). Apart, so that a batch's arithmetic and its atan2
/// calls each run in a loop of their own.
#[inline]
fn angle_arguments_at(p: [DVec3; 3]) -> [(f64, f64); 3] {
    let at = |k: usize| {
        let (e1, e2) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
        (e1.cross(e2).length(), e1.dot(e2))
    };
    [at(0), at(1), at(2)]
}

/// Written out rather than `tri.map`, which the compiler leaves a call whose result goes
/// through memory (a fifth of the face arithmetic's time).
#[inline]
fn corners(raw: &RawMesh, tri: [u32; 3]) -> [DVec3; 3] {
    let p = |v: u32| Vec3::from_array(raw.positions[v as usize]).as_dvec3();
    [p(tri[0]), p(tri[1]), p(tri[2])]
}

/// Every corner takes its triangle's normal. A degenerate triangle has none of its own, so it
/// takes the smooth normal of the faces around its corners.
fn face_corners(raw: &RawMesh, faces: &[Option<DVec3>]) -> Vec<DVec3> {
    let smoother = faces
        .iter()
        .any(Option::is_none)
        .then(|| Smoother::new(raw, faces, 180.0));
    let mut out = Vec::with_capacity(3 * faces.len());
    for (t, face) in faces.iter().enumerate() {
        let n = face.unwrap_or_else(|| smoother.as_ref().map_or(FALLBACK_NORMAL, |s| s.around(t)));
        out.extend([n; 3]);
    }
    out
}

/// The mesh's own normals, normalized; generated ones where a corner has none usable.
pub(super) fn file_corners(raw: &RawMesh, faces: &[Option<DVec3>], crease: f64) -> Vec<DVec3> {
    let given: Vec<Option<DVec3>> = match &raw.corner_normals {
        Some(normals) => normals
            .iter()
            .map(|&n| Vec3::from_array(n).as_dvec3().try_normalize())
            .collect(),
        None => vec![None; 3 * faces.len()],
    };
    // Most files give every normal: only build the smoother when some corner needs it.
    let smoother = given
        .iter()
        .any(Option::is_none)
        .then(|| Smoother::new(raw, faces, crease));
    let generated = |c| smoother.as_ref().map_or(FALLBACK_NORMAL, |s| s.corner(c));
    given
        .iter()
        .enumerate()
        .map(|(c, n)| n.unwrap_or_else(|| generated(c)))
        .collect()
}
