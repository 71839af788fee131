//! Helpers shared by the mesh tests: small raw meshes, normal options and the invariants every
//! finished mesh has.

use glam::{DVec3, Vec3};

use super::weld::bits;
use super::{Mesh, NormalOptions, RawMesh};
use crate::appearance::{Material, NormalSource};

pub(crate) fn options(source: NormalSource, crease_angle_deg: f64) -> Option<NormalOptions> {
    Some(NormalOptions {
        source,
        crease_angle_deg,
    })
}

pub(crate) fn vertex(crease: f64) -> Option<NormalOptions> {
    options(NormalSource::Vertex, crease)
}

/// The (n + 1) x (n + 1) vertices of a wavy unit grid, vertex (i, j) at i * (n + 1) + j.
pub(crate) fn wavy_grid(n: u32) -> Vec<[f32; 3]> {
    let mut positions = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for i in 0..=n {
        for j in 0..=n {
            let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
            positions.push([x, (x * 9.0).sin() * (z * 7.0).cos() * 0.1, z]);
        }
    }
    positions
}

/// A single-material mesh.
pub(crate) fn raw(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> RawMesh {
    RawMesh {
        positions: positions.to_vec(),
        triangles: triangles.to_vec(),
        corner_normals: None,
        triangle_materials: vec![0; triangles.len()],
        materials: vec![Material::default()],
        ..RawMesh::default()
    }
}

pub(crate) fn unit(x: f64, y: f64, z: f64) -> [f32; 3] {
    DVec3::new(x, y, z).normalize().as_vec3().to_array()
}

pub(crate) fn assert_close(got: [f32; 3], want: [f32; 3]) {
    let d = Vec3::from_array(got) - Vec3::from_array(want);
    assert!(d.length() < 1e-6, "got {got:?}, want {want:?}");
}

/// The normal of the output corner `k` of triangle `t`.
pub(crate) fn normal_at(mesh: &Mesh, t: usize, k: usize) -> [f32; 3] {
    mesh.normals.as_ref().unwrap()[mesh.indices[3 * t + k] as usize]
}

/// The invariants every mesh with normals has: finite unit normals, one per position,
/// every index in range, the groups covering the index buffer.
pub(crate) fn assert_well_formed(mesh: &Mesh) {
    let normals = mesh.normals.as_ref().expect("normals asked for");
    assert_eq!(normals.len(), mesh.positions.len());
    for n in normals {
        let n = Vec3::from_array(*n);
        assert!(n.is_finite(), "non-finite normal {n}");
        assert!((n.length() - 1.0).abs() < 1e-6, "normal {n} not unit");
    }
    assert!(mesh.indices.iter().all(|&i| (i as usize) < normals.len()));
    let covered: u32 = mesh.groups.iter().map(|g| g.index_count).sum();
    assert_eq!(covered as usize, mesh.indices.len());
}

/// Each output triangle has the positions of the raw triangle, corner for corner.
pub(crate) fn assert_same_triangles(raw: &RawMesh, mesh: &Mesh, order: &[usize]) {
    assert_eq!(mesh.triangle_count(), order.len());
    for (out, &t) in order.iter().enumerate() {
        for k in 0..3 {
            // Bit patterns, so that a NaN position compares equal to itself.
            let want = bits(raw.positions[raw.triangles[t][k] as usize]);
            assert_eq!(
                bits(mesh.positions[mesh.indices[3 * out + k] as usize]),
                want
            );
        }
    }
}

pub(crate) fn all_modes() -> Vec<Option<NormalOptions>> {
    let mut all = Vec::new();
    for source in [NormalSource::Face, NormalSource::Vertex, NormalSource::File] {
        for crease in [0.0, 60.0, 180.0] {
            all.push(options(source, crease));
        }
    }
    all
}

/// A short fingerprint of `value`'s every bit: SHA-256 of its `Debug` text, in which each
/// float is written so that it reads back to the same bits. Golden tests record it.
pub(crate) fn digest(value: &impl std::fmt::Debug) -> String {
    use sha2::{Digest, Sha256};
    let hash = Sha256::digest(format!("{value:?}").as_bytes());
    hash[..8].iter().map(|b| format!("{b:02x}")).collect()
}
