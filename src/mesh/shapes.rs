//! Generated shapes: a UV sphere, a cube and a plane, counter-clockwise seen from outside, with
//! their exact normals as the corner normals.
use std::f64::consts::PI;

use glam::DVec3;

use rayon::prelude::*;

use super::pages::{huge_collect, huge_pages};
use super::{MeshError, RawMesh};

/// Radius 1, centred; `stacks` bands from +y to -y, `slices` around y. One vertex per pole and
/// `slices` per inner ring (no seam duplicate: nothing here needs texture coordinates).
#[cfg(test)]
pub fn sphere(stacks: u32, slices: u32) -> Result<RawMesh, MeshError> {
    sphere_with(stacks, slices, true)
}

/// `sphere`, with its exact normals at the corners or (`corner_normals` false) none.
pub fn sphere_with(stacks: u32, slices: u32, corner_normals: bool) -> Result<RawMesh, MeshError> {
    check_sphere(stacks, slices)?;
    check_memory(stacks, slices)?;
    Ok(crate::trace::timed("sphere", || {
        make_sphere(stacks, slices, corner_normals)
    }))
}

fn make_sphere(stacks: u32, slices: u32, with_normals: bool) -> RawMesh {
    let (stacks, slices) = (stacks as usize, slices as usize);
    let rings = stacks - 1;
    let north = 0;
    let south = 1 + rings * slices;
    // Vertex j of inner ring r (ring r lies at polar angle pi * (r + 1) / stacks).
    let ring = |r: usize, j: usize| (1 + r * slices + j % slices) as u32;

    // theta depends on the slice only: its sine and cosine once per slice (the same values).
    let around: Vec<(f64, f64)> = (0..slices)
        .map(|j| {
            let theta = 2.0 * PI * j as f64 / slices as f64;
            (theta.sin(), theta.cos())
        })
        .collect();
    let mut positions = Vec::with_capacity(south + 1);
    huge_pages(positions.spare_capacity_mut());
    positions.push([0.0, 1.0, 0.0]);
    for i in 1..stacks {
        let phi = PI * i as f64 / stacks as f64;
        for &(sin_theta, cos_theta) in &around {
            let p = DVec3::new(phi.sin() * cos_theta, phi.cos(), -phi.sin() * sin_theta);
            positions.push(p.as_vec3().to_array());
        }
    }
    positions.push([0.0, -1.0, 0.0]);

    // Triangle t: the north cap (t < slices), band r (two per slice), the south cap.
    let bands = rings - 1;
    let triangles = huge_collect((0..2 * slices * rings).into_par_iter().map(|t| {
        if t < slices {
            return [north, ring(0, t), ring(0, t + 1)];
        }
        let u = t - slices;
        if u < 2 * slices * bands {
            let (r, j) = (u / (2 * slices), u % (2 * slices) / 2);
            let (a, c) = (ring(r, j), ring(r + 1, j + 1));
            return if u % 2 == 0 {
                [a, ring(r + 1, j), c]
            } else {
                [a, c, ring(r, j + 1)]
            };
        }
        let j = u - 2 * slices * bands;
        [ring(rings - 1, j), south as u32, ring(rings - 1, j + 1)]
    }));

    // On the unit sphere the exact normal is the position itself: one per position.
    let normals = with_normals.then(|| huge_collect(positions.par_iter().copied()));
    RawMesh {
        position_normals: normals,
        ..RawMesh::single_material(positions, triangles)
    }
}

/// Edge 2, centred: 6 faces of 4 vertices each, so every corner carries its face's normal.
pub fn cube() -> RawMesh {
    let (x, y, z) = (DVec3::X, DVec3::Y, DVec3::Z);
    // (normal, u, v) with u x v = normal, so the quad below is counter-clockwise from outside.
    let faces = [
        (x, y, z),
        (-x, z, y),
        (y, z, x),
        (-y, x, z),
        (z, x, y),
        (-z, y, x),
    ];
    quads(faces.map(|(n, u, v)| (n, u, v, n)))
}

/// 2 x 2 in the xz plane at y = 0, facing +y (counter-clockwise seen from above).
pub fn plane() -> RawMesh {
    quads([(DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::Y)])
}

fn check_sphere(stacks: u32, slices: u32) -> Result<(), MeshError> {
    let error = |message| Err(MeshError::shape("sphere", message));
    if stacks < 2 {
        return error(format!("stacks must be at least 2, got {stacks}"));
    }
    if slices < 3 {
        return error(format!("slices must be at least 3, got {slices}"));
    }
    // The index buffer holds 3 * 2 * slices * (stacks - 1) u32 indices.
    let indices = 6 * u128::from(slices) * u128::from(stacks - 1);
    if indices > u128::from(u32::MAX) {
        return error(format!(
            "{stacks} stacks x {slices} slices needs {indices} indices, more than a 32-bit index buffer holds"
        ));
    }
    Ok(())
}

/// What drawing a sphere takes at its peak, per triangle: its arrays (18 bytes a triangle), then
/// the weld and the generated normals of `finish_mesh` beside them, then the upload's staging.
/// Measured on the 8192 x 8192 sphere (134M triangles, vertex normals, release build,
/// GOURAUD_TRACE_STAGES=1): resident 2311 MiB after the sphere, peak 4103 MiB at the weld,
/// 5894 MiB at the normals, 6211 MiB filling the upload: 48.5 bytes a triangle.
const PEAK_BYTES_PER_TRIANGLE: u64 = 48;

/// Below this a sphere is not worth asking about.
const PROBE_FROM_BYTES: u64 = 64 << 20;

/// Asks the allocator, fallibly, for the memory the sphere will need at its peak, and gives it
/// back at once (it is never touched, so it costs no pages): where the machine (or `ulimit -v`)
/// cannot give it, the sphere is refused with what was asked, a failure of the machine (exit
/// 1), before any of it is built, instead of an abort in the middle.
fn check_memory(stacks: u32, slices: u32) -> Result<(), MeshError> {
    let triangles = 2 * u64::from(slices) * u64::from(stacks - 1);
    let bytes = triangles * PEAK_BYTES_PER_TRIANGLE;
    if bytes < PROBE_FROM_BYTES {
        return Ok(());
    }
    let mut probe: Vec<u8> = Vec::new();
    let asked = usize::try_from(bytes).map_err(|_| "beyond the address space".to_string());
    let reserved = asked.and_then(|n| probe.try_reserve_exact(n).map_err(|e| e.to_string()));
    // Seen, so that the allocation is not optimised away.
    std::hint::black_box(probe.as_mut_ptr());
    reserved.map_err(|reason| MeshError::Memory {
        what: format!(
            "sphere of {stacks} stacks x {slices} slices ({triangles} triangles, about \
                 {PEAK_BYTES_PER_TRIANGLE} bytes each to draw)"
        ),
        bytes,
        reason,
    })
}

/// Axis-aligned unit quads (centre, u, v, normal): centre +- u +- v, as two triangles sharing
/// the first corner, every corner with the quad's normal.
fn quads(quads: impl IntoIterator<Item = (DVec3, DVec3, DVec3, DVec3)>) -> RawMesh {
    let (mut positions, mut triangles, mut corner_normals) = (Vec::new(), Vec::new(), Vec::new());
    for (centre, u, v, normal) in quads {
        let first = positions.len() as u32;
        for corner in [-u - v, u - v, u + v, -u + v] {
            positions.push((centre + corner).as_vec3().to_array());
        }
        for tri in [[0, 1, 2], [0, 2, 3]] {
            triangles.push(tri.map(|k| first + k));
            corner_normals.extend([normal.as_vec3().to_array(); 3]);
        }
    }
    RawMesh {
        corner_normals: Some(corner_normals),
        ..RawMesh::single_material(positions, triangles)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::appearance::Material;
    use crate::mesh::test_support::digest;

    fn pos(raw: &RawMesh, v: u32) -> DVec3 {
        DVec3::from_array(raw.positions[v as usize].map(f64::from))
    }

    fn face_normal(raw: &RawMesh, t: usize) -> DVec3 {
        let [a, b, c] = raw.triangles[t].map(|v| pos(raw, v));
        (b - a).cross(c - a)
    }

    /// The shape's normal at every corner, whether it gives them per corner or per position.
    fn corner_normals(raw: &RawMesh) -> Vec<[f32; 3]> {
        match (&raw.corner_normals, &raw.position_normals) {
            (Some(corners), None) => corners.clone(),
            (None, Some(positions)) => raw
                .triangles
                .iter()
                .flatten()
                .map(|&v| positions[v as usize])
                .collect(),
            _ => panic!("shapes carry normals, one way"),
        }
    }

    /// Every triangle's geometric normal points away from `inside` (a point inside a convex
    /// shape), and every corner normal is unit length and on the outer side.
    fn assert_outward(raw: &RawMesh, inside: DVec3) {
        let normals = corner_normals(raw);
        assert_eq!(normals.len(), 3 * raw.triangles.len());
        for (t, tri) in raw.triangles.iter().enumerate() {
            let centroid = tri.iter().map(|&v| pos(raw, v)).sum::<DVec3>() / 3.0;
            let outward = centroid - inside;
            let n = face_normal(raw, t);
            assert!(n.length() > 0.0, "triangle {t} has zero area");
            assert!(n.dot(outward) > 0.0, "triangle {t} {tri:?} is clockwise");
            for k in 0..3 {
                let cn = DVec3::from_array(normals[3 * t + k].map(f64::from));
                assert!(
                    (cn.length() - 1.0).abs() < 1e-6,
                    "corner normal {cn} not unit"
                );
                assert!(cn.dot(outward) > 0.0);
            }
        }
        assert_eq!(raw.triangle_materials, vec![0; raw.triangles.len()]);
        assert_eq!(raw.materials, vec![Material::default()]);
    }

    #[test]
    fn sphere_counts_winding_and_normals() {
        for (stacks, slices) in [(2, 3), (3, 4), (8, 16), (32, 64)] {
            let raw = sphere(stacks, slices).unwrap();
            let (st, sl) = (stacks as usize, slices as usize);
            assert_eq!(raw.positions.len(), 2 + (st - 1) * sl);
            assert_eq!(raw.triangles.len(), 2 * sl * (st - 1));
            assert_outward(&raw, DVec3::ZERO);
            for p in &raw.positions {
                let len = DVec3::from_array(p.map(f64::from)).length();
                assert!((len - 1.0).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn sphere_vertex_layout() {
        let raw = sphere(4, 4).unwrap();
        assert_eq!(raw.positions[0], [0.0, 1.0, 0.0]);
        assert_eq!(*raw.positions.last().unwrap(), [0.0, -1.0, 0.0]);
        // Ring i = 1 (phi = 45 deg), slice 1 (theta = 90 deg): x = 0, y = cos 45, z = -sin 45.
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let p = raw.positions[1 + 1];
        for (got, want) in p.iter().zip([0.0, h, -h]) {
            assert!((got - want).abs() < 1e-6, "{p:?}");
        }
        // North cap first, then bands, south cap last; the cap wraps around to slice 0.
        assert_eq!(raw.triangles[0], [0, 1, 2]);
        assert_eq!(raw.triangles[3], [0, 4, 1]);
        assert_eq!(raw.triangles[4], [1, 5, 6]);
        assert_eq!(raw.triangles[5], [1, 6, 2]);
        assert_eq!(*raw.triangles.last().unwrap(), [12, 13, 9]);
    }

    /// Every picture of a sphere starts here: its positions, triangles and normals, bit for
    /// bit, as recorded from the sphere every image was checked against (digests made by this
    /// test's own sizes); `sphere_vertex_layout` and the properties below say what they are.
    #[test]
    fn the_sphere_is_the_recorded_one() {
        let sizes = [(2, 3), (3, 4), (5, 7), (64, 48), (300, 500)];
        let got: Vec<String> = sizes
            .iter()
            .map(|&(stacks, slices)| digest(&sphere(stacks, slices).unwrap()))
            .collect();
        assert_eq!(got, RECORDED_SPHERES);
    }

    const RECORDED_SPHERES: [&str; 5] = [
        "80939d73c863a9ca",
        "447c985c8dd49ca6",
        "9ba88dda4c5bd628",
        "4aed25ea1b7916a4",
        "169e1efab3705e39",
    ];

    #[test]
    fn the_sphere_is_closed_with_its_positions_as_normals() {
        for (stacks, slices) in [(2, 3), (5, 7), (64, 48)] {
            let raw = sphere(stacks, slices).unwrap();
            let (stacks, slices) = (stacks as usize, slices as usize);
            assert_eq!(raw.positions.len(), 2 + (stacks - 1) * slices);
            assert_eq!(raw.triangles.len(), 2 * slices * (stacks - 1));
            for p in &raw.positions {
                let r = DVec3::from_array(p.map(f64::from)).length();
                assert!((r - 1.0).abs() < 1e-6, "{p:?}");
            }
            assert_eq!(raw.position_normals.as_ref(), Some(&raw.positions));
            // Closed: every edge is used once in each direction.
            let mut edges: Vec<(u32, u32)> = raw
                .triangles
                .iter()
                .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
                .collect();
            edges.sort_unstable();
            let before = edges.len();
            edges.dedup();
            assert_eq!(edges.len(), before, "an edge used twice the same way");
            assert!(
                edges
                    .iter()
                    .all(|&(a, b)| edges.binary_search(&(b, a)).is_ok())
            );
            let bare = sphere_with(stacks as u32, slices as u32, false).unwrap();
            assert_eq!((bare.corner_normals, bare.position_normals), (None, None));
            assert_eq!(bare.positions, raw.positions);
        }
    }

    #[test]
    fn sphere_rejects_too_few_stacks_or_slices() {
        for (stacks, slices) in [(1, 8), (0, 8), (8, 2), (8, 0)] {
            assert!(matches!(
                sphere(stacks, slices),
                Err(MeshError::Shape { .. })
            ));
        }
        let err = sphere(1, 8).unwrap_err().to_string();
        assert!(err.contains("sphere") && err.contains("stacks"), "{err}");
        assert!(sphere(u32::MAX, u32::MAX).is_err());
    }

    #[test]
    fn cube_counts_winding_and_normals() {
        let raw = cube();
        assert_eq!(raw.positions.len(), 24);
        assert_eq!(raw.triangles.len(), 12);
        assert_outward(&raw, DVec3::ZERO);
        for p in &raw.positions {
            assert!(p.iter().all(|c| c.abs() == 1.0), "{p:?}");
        }
        // Each face's corners carry its axis normal: exactly one component is +-1.
        let normals = raw.corner_normals.as_ref().unwrap();
        for (t, n) in normals.chunks(3).enumerate() {
            let axis = face_normal(&raw, t).normalize().as_vec3().to_array();
            assert!(
                n.iter().all(|c| *c == axis),
                "triangle {t}: {n:?} vs {axis:?}"
            );
        }
    }

    #[test]
    fn plane_faces_up() {
        let raw = plane();
        assert_eq!(raw.positions.len(), 4);
        assert_eq!(raw.triangles.len(), 2);
        assert_outward(&raw, DVec3::new(0.0, -1.0, 0.0));
        assert!(raw.positions.iter().all(|p| p[1] == 0.0));
        assert!(
            raw.positions
                .iter()
                .all(|p| p[0].abs() == 1.0 && p[2].abs() == 1.0)
        );
        let normals = raw.corner_normals.as_ref().unwrap();
        assert!(normals.iter().all(|n| *n == [0.0, 1.0, 0.0]));
        for t in 0..2 {
            assert_eq!(face_normal(&raw, t).normalize(), DVec3::Y);
        }
    }
}
