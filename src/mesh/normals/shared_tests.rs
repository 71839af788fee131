//! The fast paths give the general paths' normals bit for bit.

use super::*;
use crate::mesh::normals::smooth::Smoother;
use crate::mesh::normals::{face_corners, face_normals};
use crate::mesh::shapes;
use crate::mesh::test_support::{raw, wavy_grid};

/// The general path's vertex normals with a crease angle of 180.
fn general_vertex(raw: &RawMesh) -> Vec<[u32; 3]> {
    let faces = face_normals(raw);
    let smoother = Smoother::new(raw, &faces, 180.0);
    (0..3 * faces.len())
        .map(|c| smoother.corner(c).as_vec3().to_array().map(f32::to_bits))
        .collect()
}

fn bits(normals: &[[f32; 3]]) -> Vec<[u32; 3]> {
    normals.iter().map(|n| n.map(f32::to_bits)).collect()
}

/// A wavy grid with welded duplicates (every other row's vertices repeated), zero-area
/// triangles and a non-finite position, large enough to be split over threads.
fn awkward() -> RawMesh {
    let n = 300u32;
    let mut positions = wavy_grid(n);
    let id = |i: u32, j: u32| i * (n + 1) + j;
    let copies = positions.len() as u32;
    positions.extend_from_within(..);
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let shift = if i % 2 == 0 { copies } else { 0 };
            triangles.push([id(i, j) + shift, id(i, j + 1), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1) + shift, id(i + 1, j)]);
        }
    }
    triangles.push([0, 0, 1]);
    triangles.push([0, 1, 2]);
    positions.push([f32::NAN, 0.0, 0.0]);
    let last = positions.len() as u32 - 1;
    triangles.push([last, 1, 2]);
    raw(&positions, &triangles)
}

fn meshes() -> Vec<RawMesh> {
    let mut grouped = shapes::sphere(30, 40).unwrap();
    grouped.smoothing_groups = Some((0..grouped.triangles.len() as u32).map(|t| t % 3).collect());
    vec![
        shapes::sphere(5, 7).unwrap(),
        shapes::sphere(120, 300).unwrap(),
        shapes::cube(),
        shapes::plane(),
        grouped,
        awkward(),
    ]
}

#[test]
fn shared_vertex_normals_are_the_smoothers() {
    for raw in meshes() {
        assert_eq!(
            bits(&vertex_normals(&raw).into_per_corner(&raw)),
            general_vertex(&raw)
        );
    }
}

#[test]
fn a_file_without_normals_gets_the_general_paths_generated_ones() {
    use crate::appearance::NormalSource;
    use crate::mesh::NormalOptions;
    for mut raw in meshes() {
        raw.corner_normals = None;
        raw.position_normals = None;
        let faces = face_normals(&raw);
        let general: Vec<[u32; 3]> = crate::mesh::normals::file_corners(&raw, &faces, 180.0)
            .iter()
            .map(|n| n.as_vec3().to_array().map(f32::to_bits))
            .collect();
        let options = NormalOptions {
            source: NormalSource::File,
            crease_angle_deg: 180.0,
        };
        let chosen = crate::mesh::normals::corner_normals(&mut raw.clone(), options);
        assert_eq!(bits(&chosen.into_per_corner(&raw)), general);
    }
}

#[test]
fn face_normals_are_the_general_paths_where_every_face_is_proper() {
    for raw in meshes() {
        let faces = face_normals(&raw);
        let general: Vec<[f32; 3]> = face_corners(&raw, &faces)
            .iter()
            .map(|n| n.as_vec3().to_array())
            .collect();
        match face_normals_if_proper(&raw) {
            Some(fast) => {
                let corners: Vec<[f32; 3]> = fast.iter().flat_map(|&n| [n; 3]).collect();
                assert_eq!(bits(&corners), bits(&general));
            }
            None => assert!(faces.iter().any(Option::is_none)),
        }
    }
}
