//! The fast paths of `corner_normals` for the two modes where a corner's normal depends only
//! on its welded position and its own face: vertex normals shared by every face at a position
//! (crease angle 180, the default) and face normals. They give exactly what `Smoother` and
//! `face_corners` give, bit for bit: the same f64 arithmetic on the same values, the faces at
//! each position summed in the same order (corner order), without their whole-mesh arrays (a
//! face normal per triangle, an angle per corner, an f64 normal per corner: 80 bytes per
//! triangle) and with the per-triangle work split over the cores.

use glam::DVec3;
use rayon::prelude::*;

use super::smooth::Sum;
use super::{
    CornerNormals, FALLBACK_NORMAL, angle_arguments_at, corners, face_normal, face_normal_at,
};
use crate::mesh::RawMesh;
use crate::mesh::pages::huge_collect;
use crate::mesh::weld::Welded;

/// Triangles whose face normals and angles are computed together (on one thread) before
/// being summed (in corner order, on one thread): 56 bytes each, a chunk stays in cache.
const CHUNK_TRIANGLES: usize = 1 << 14;

/// A direction not yet known (no face gives one): not a possible unit normal.
const NONE: [f32; 3] = [f32::NAN; 3];

/// `Smoother::corner` for every corner with a crease angle of at least 180 degrees: the
/// angle-weighted sum of the faces at the corner's welded position, normalised (where it
/// cancels, the corner's own face normal, else the fallback); a face of smoothing group 0
/// keeps its own normal.
/// Where every welded position has a direction and there are no smoothing groups, they are
/// given per position (`CornerNormals::WeldedPositions`), else per corner with the weld.
pub(super) fn vertex_normals(raw: &RawMesh) -> CornerNormals {
    let welded = crate::trace::timed("normals: weld", || Welded::new(raw));
    let sums = crate::trace::timed("normals: sums", || weighted_sums(raw, &welded));
    let start = std::time::Instant::now();
    // Per welded position, its direction, rounded as the corner's normal will be.
    let directions = huge_collect(
        sums.par_iter()
            .map(|sum| sum.direction().map_or(NONE, |d| d.as_vec3().to_array())),
    );
    drop(sums);
    crate::trace::trace_stage("normals: directions", start);
    let groups = raw.smoothing_groups.as_deref();
    if groups.is_none()
        && !directions.iter().any(|d| d[0].is_nan())
        && let Welded::Positions(welded, _) = welded
    {
        return CornerNormals::WeldedPositions {
            welded,
            normals: directions,
        };
    }
    let start = std::time::Instant::now();
    let out = huge_collect((0..raw.triangles.len()).into_par_iter().map(|t| {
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
    }));
    crate::trace::trace_stage("normals: corners", start);
    CornerNormals::Corners {
        // Three corners a triangle, in the same allocation.
        normals: bytemuck::cast_vec::<[[f32; 3]; 3], [f32; 3]>(out),
        welded: welded.into_positions(),
    }
}

/// A chunk's face normals and corner angles, computed before they are summed.
type Faces = Vec<(Option<DVec3>, [f64; 3])>;

/// A chunk's atan2 arguments, computed before the atan2 calls.
type Arguments = Vec<[(f64, f64); 3]>;

/// Per welded position, the angle-weighted sum of the proper faces there, added in corner
/// order (triangle by triangle, corner by corner), as `Smoother::new` adds them.
///
/// The face normals and angles (most of the work: three atan2 per triangle) are computed in
/// batches of chunks on rayon's pool; one thread adds a batch's chunks in order while the
/// pool computes the next batch (`rayon::join`), so the additions, which must keep their
/// order, overlap the computation.
fn weighted_sums(raw: &RawMesh, welded: &Welded) -> Vec<Sum> {
    let mut sums = vec![Sum::default(); welded.count()];
    let triangles = raw.triangles.len();
    let chunks = triangles.div_ceil(CHUNK_TRIANGLES);
    let range = |k: usize| k * CHUNK_TRIANGLES..((k + 1) * CHUNK_TRIANGLES).min(triangles);
    let add = |sums: &mut [Sum], first: usize, batch: &[Faces]| {
        for (k, faces) in (first..).zip(batch) {
            for (t, &(face, angles)) in range(k).zip(faces) {
                let Some(n) = face else { continue };
                for (k, angle) in angles.into_iter().enumerate() {
                    sums[welded.of(raw, 3 * t + k) as usize].add(n, angle);
                }
            }
        }
    };
    let compute = |first: usize, faces: &mut [Faces], arguments: &mut [Arguments]| {
        faces
            .par_iter_mut()
            .zip(arguments)
            .enumerate()
            .for_each(|(i, (faces, arguments))| {
                compute_faces(raw, range(first + i), faces, arguments)
            });
    };
    let batch = (BATCH_PER_THREAD * rayon::current_num_threads()).min(chunks);
    // The buffers, made here and reused: glibc keeps what a pool thread's arena freed
    // resident.
    let buffers = |n: usize| -> Vec<Faces> {
        (0..n)
            .map(|_| Faces::with_capacity(CHUNK_TRIANGLES))
            .collect()
    };
    let (mut ready, mut next) = (buffers(batch), buffers(batch));
    let mut arguments: Vec<Arguments> = (0..batch)
        .map(|_| Arguments::with_capacity(CHUNK_TRIANGLES))
        .collect();
    compute(0, &mut ready, &mut arguments);
    let mut first = 0;
    while first < chunks {
        let (here, after) = (batch.min(chunks - first), first + batch);
        let coming = batch.min(chunks.saturating_sub(after));
        rayon::join(
            || add(&mut sums, first, &ready[..here]),
            || compute(after, &mut next[..coming], &mut arguments[..coming]),
        );
        std::mem::swap(&mut ready, &mut next);
        first = after;
    }
    sums
}

/// Chunks per thread of the pool in a batch of `weighted_sums`.
const BATCH_PER_THREAD: usize = 2;

/// The face normal and corner angles of each triangle of `range`, into `out`: first the
/// arithmetic of every triangle (each angle's atan2 arguments in its slot), then the atan2
/// calls in a loop of their own (in one loop, each call waited on the arithmetic before it).
fn compute_faces(
    raw: &RawMesh,
    range: std::ops::Range<usize>,
    out: &mut Faces,
    arguments: &mut Arguments,
) {
    out.clear();
    arguments.clear();
    out.extend(raw.triangles[range].iter().map(|&tri| {
        let p = corners(raw, tri);
        let face = face_normal_at(p);
        // Degenerate faces add nothing (their angles are never read).
        arguments.push(if face.is_some() {
            angle_arguments_at(p)
        } else {
            [(0.0, 1.0); 3]
        });
        (face, [0.0; 3])
    }));
    for ((_, angles), arguments) in out.iter_mut().zip(arguments.iter()) {
        *angles = arguments.map(|(y, x)| y.atan2(x));
    }
}

/// `face_corners` where every face is proper (the usual case), one normal per triangle (each
/// corner takes its face's). None when some triangle is degenerate (its normal comes from the
/// faces around it: the general path).
pub(super) fn face_normals_if_proper(raw: &RawMesh) -> Option<Vec<[f32; 3]>> {
    let out = huge_collect(
        raw.triangles
            .par_iter()
            .map(|&tri| face_normal(raw, tri).map_or(NONE, |n| n.as_vec3().to_array())),
    );
    (!out.iter().any(|n| n[0].is_nan())).then_some(out)
}

#[cfg(test)]
#[path = "shared_tests.rs"]
mod tests;
