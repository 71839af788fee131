//! The fast paths of `corner_normals` for the two modes where a corner's normal depends only
//! on its welded position and its own face: vertex normals shared by every face at a position
//! (crease angle 180, the default) and face normals. They give exactly what `Smoother` and
//! `face_corners` give, bit for bit: the same f64 arithmetic on the same values, the faces at
//! each position summed in the same order (corner order), without their whole-mesh arrays (a
//! face normal per triangle, an angle per corner, an f64 normal per corner: 80 bytes per
//! triangle) and with the per-triangle work split over the cores.

use glam::DVec3;

use super::par;
use super::smooth::Sum;
use super::{FALLBACK_NORMAL, face_normal, triangle_angles};
use crate::mesh::RawMesh;
use crate::mesh::weld::Welded;

/// Triangles whose face normal and angles are computed (in parallel) before being summed (in
/// corner order, on one thread): 56 bytes each, a few MB that stay in cache.
const CHUNK_TRIANGLES: usize = 1 << 16;

/// A direction not yet known (no face gives one): not a possible unit normal.
const NONE: [f32; 3] = [f32::NAN; 3];

/// `Smoother::corner` for every corner with a crease angle of at least 180 degrees: the
/// angle-weighted sum of the faces at the corner's welded position, normalised (where it
/// cancels, the corner's own face normal, else the fallback); a face of smoothing group 0
/// keeps its own normal.
pub(super) fn vertex_normals(raw: &RawMesh) -> Vec<[f32; 3]> {
    let welded = Welded::new(raw);
    let sums = weighted_sums(raw, &welded);
    // Per welded position, its direction, rounded as the corner's normal will be.
    let directions = par::collect(sums.len(), |v| {
        sums[v]
            .direction()
            .map_or(NONE, |d| d.as_vec3().to_array())
    });
    drop(sums);
    let groups = raw.smoothing_groups.as_deref();
    par::collect_triples(raw.triangles.len(), |t| {
        let face = || face_normal(raw, raw.triangles[t]);
        if let Some(groups) = groups
            && groups[t] == 0
            && let Some(face) = face()
        {
            return [face.as_vec3().to_array(); 3];
        }
        let mut own = None;
        std::array::from_fn(|k| {
            let d = directions[welded.of(raw, 3 * t + k) as usize];
            if !d[0].is_nan() {
                return d;
            }
            own.get_or_insert_with(face)
                .unwrap_or(FALLBACK_NORMAL)
                .as_vec3()
                .to_array()
        })
    })
}

/// Per welded position, the angle-weighted sum of the proper faces there, added in corner
/// order (triangle by triangle, corner by corner), as `Smoother::new` adds them.
fn weighted_sums(raw: &RawMesh, welded: &Welded) -> Vec<Sum> {
    let mut sums = vec![Sum::default(); welded.count()];
    let mut faces: Vec<(Option<DVec3>, [f64; 3])> =
        vec![(None, [0.0; 3]); CHUNK_TRIANGLES.min(raw.triangles.len())];
    for first in (0..raw.triangles.len()).step_by(CHUNK_TRIANGLES) {
        let chunk = &mut faces[..CHUNK_TRIANGLES.min(raw.triangles.len() - first)];
        par::for_chunks(chunk, |start, part| {
            for (i, out) in part.iter_mut().enumerate() {
                let tri = raw.triangles[first + start + i];
                let face = face_normal(raw, tri);
                // Degenerate faces add nothing (their angles are never read).
                let angles = if face.is_some() {
                    triangle_angles(raw, tri)
                } else {
                    [0.0; 3]
                };
                *out = (face, angles);
            }
        });
        for (i, &(face, angles)) in chunk.iter().enumerate() {
            let Some(n) = face else { continue };
            let t = first + i;
            for (k, angle) in angles.into_iter().enumerate() {
                sums[welded.of(raw, 3 * t + k) as usize].add(n, angle);
            }
        }
    }
    sums
}

/// `face_corners` where every face is proper (the usual case): each corner its face's normal.
/// None when some triangle is degenerate (its normal comes from the faces around it: the
/// general path).
pub(super) fn face_normals_if_proper(raw: &RawMesh) -> Option<Vec<[f32; 3]>> {
    let out = par::collect_triples(raw.triangles.len(), |t| {
        face_normal(raw, raw.triangles[t]).map_or([NONE; 3], |n| [n.as_vec3().to_array(); 3])
    });
    (!out.iter().any(|n| n[0].is_nan())).then_some(out)
}

#[cfg(test)]
#[path = "shared_tests.rs"]
mod tests;
