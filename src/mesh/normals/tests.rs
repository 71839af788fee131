//! The normals of `finish_mesh` in each mode, against values worked out by hand or summed face
//! by face in the test.

use std::f64::consts::{FRAC_PI_3, FRAC_PI_4};

use glam::DVec3;

use super::CREASE_TOLERANCE;
use super::face_normals;
use super::smooth::corner_angles;
use crate::appearance::NormalSource;
use crate::mesh::test_support::*;
use crate::mesh::{finish_mesh, shapes};

#[test]
fn cube_corner_is_the_diagonal_with_crease_180() {
    let mesh = finish_mesh(shapes::cube(), vertex(180.0)).unwrap();
    assert_well_formed(&mesh);
    // Welded by position, the 24 cube vertices become its 8 corners. Each face meets a
    // corner with a total angle of 90 degrees, however its quad is split.
    assert_eq!(mesh.positions.len(), 8);
    let third = 1.0 / 3f64.sqrt();
    for (p, n) in mesh.positions.iter().zip(mesh.normals.as_ref().unwrap()) {
        let want = p.map(|c| (f64::from(c.signum()) * third) as f32);
        assert_close(*n, want);
    }
}

#[test]
fn cube_corner_keeps_face_normals_within_crease() {
    // At 60 and at 89.9 degrees the faces, at 90 degrees to each other, stay apart.
    for crease in [60.0, 89.9] {
        let mesh = finish_mesh(shapes::cube(), vertex(crease)).unwrap();
        assert_well_formed(&mesh);
        assert_eq!(mesh.positions.len(), 24);
        for t in 0..mesh.triangle_count() {
            let face = shapes::cube().corner_normals.unwrap()[3 * t];
            for k in 0..3 {
                assert_eq!(normal_at(&mesh, t, k), face);
            }
        }
    }
    // A crease of exactly 90 degrees includes faces at exactly 90 degrees.
    let mesh = finish_mesh(shapes::cube(), vertex(90.0)).unwrap();
    assert_eq!(mesh.positions.len(), 8);
}

#[test]
fn vertex_normal_is_angle_weighted() {
    // Two triangles meeting only at the origin O: A in z = 0 (normal +z, 90 degrees at O,
    // area 1/2) and B in x = 0 (normal -x, 45 degrees at O, area 2). Angle-weighted:
    // pi/2 (0,0,1) + pi/4 (-1,0,0) ~ (-1, 0, 2). (Area weighting would give (-4, 0, 1),
    // an unweighted mean (-1, 0, 1).)
    let raw = raw(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 2.0],
            [0.0, 2.0, 2.0],
        ],
        &[[0, 1, 2], [0, 3, 4]],
    );
    let mesh = finish_mesh(raw, vertex(180.0)).unwrap();
    assert_well_formed(&mesh);
    let at_o = unit(-1.0, 0.0, 2.0);
    assert_close(normal_at(&mesh, 0, 0), at_o);
    assert_close(normal_at(&mesh, 1, 0), at_o);
    assert_eq!(mesh.indices[0], mesh.indices[3], "O is one vertex");
    // The corners only one face touches keep that face's normal.
    assert_close(normal_at(&mesh, 0, 1), [0.0, 0.0, 1.0]);
    assert_close(normal_at(&mesh, 1, 2), [-1.0, 0.0, 0.0]);
    assert_eq!(mesh.positions.len(), 5);
}

#[test]
fn uv_seam_shares_one_normal() {
    // A flat triangle and one folded up along their common edge (1,0,0)-(0,1,0), whose
    // corners there are separate, duplicated vertices (3 and 4), as at a UV seam.
    let raw = raw(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 1.0],
        ],
        &[[0, 1, 2], [3, 5, 4]],
    );
    let mesh = finish_mesh(raw, vertex(180.0)).unwrap();
    assert_well_formed(&mesh);
    assert_eq!(mesh.positions.len(), 4, "the seam is welded");
    // At (1,0,0): the flat face (normal +z) has 45 degrees, the folded one (normal
    // (-1,-1,1)/sqrt 3) has 60 degrees (edges (0,1,1) and (-1,1,0), cos = 1/2).
    let s = 1.0 / 3f64.sqrt();
    let want = unit(-FRAC_PI_3 * s, -FRAC_PI_3 * s, FRAC_PI_4 + FRAC_PI_3 * s);
    assert_eq!(mesh.indices[1], mesh.indices[3]);
    assert_close(normal_at(&mesh, 0, 1), want);
    assert_close(normal_at(&mesh, 1, 0), want);
    // By symmetry (0,1,0) gets the mirror image (swap x and y: the same vector here).
    assert_eq!(mesh.indices[2], mesh.indices[5]);
    assert_close(normal_at(&mesh, 0, 2), want);
}

#[test]
fn face_normals_on_one_triangle() {
    let raw = raw(
        &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        &[[0, 1, 2]],
    );
    let mesh = finish_mesh(raw.clone(), options(NormalSource::Face, 180.0)).unwrap();
    assert_well_formed(&mesh);
    assert_eq!(mesh.positions, raw.positions);
    assert_eq!(mesh.indices, vec![0, 1, 2]);
    let n = unit(1.0, 1.0, 1.0);
    assert_eq!(mesh.normals, Some(vec![n; 3]));
}

#[test]
fn face_normals_do_not_share_across_an_edge() {
    // The cube's corner vertices are welded, but each face keeps its own normal, and the
    // two coplanar triangles of a face share their (position, normal) vertices.
    let mesh = finish_mesh(shapes::cube(), options(NormalSource::Face, 180.0)).unwrap();
    assert_well_formed(&mesh);
    assert_eq!(mesh.positions.len(), 24);
    let normals = shapes::cube().corner_normals.unwrap();
    for t in 0..12 {
        for k in 0..3 {
            assert_eq!(normal_at(&mesh, t, k), normals[3 * t]);
        }
    }
}

#[test]
fn file_normals_are_kept_and_gaps_filled() {
    let mut raw = raw(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
    );
    raw.corner_normals = Some(vec![[0.0, 0.0, 2.0], [0.0, 0.6, 0.8], [f32::NAN; 3]]);
    let mesh = finish_mesh(raw.clone(), options(NormalSource::File, 180.0)).unwrap();
    assert_well_formed(&mesh);
    assert_eq!(normal_at(&mesh, 0, 0), [0.0, 0.0, 1.0], "normalized");
    assert_close(normal_at(&mesh, 0, 1), [0.0, 0.6, 0.8]);
    // The missing one is generated: the only face there is flat, normal +z.
    assert_eq!(normal_at(&mesh, 0, 2), [0.0, 0.0, 1.0]);

    // Zero-length and infinite file normals are no normals either.
    raw.corner_normals = Some(vec![[0.0; 3], [f32::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let mesh = finish_mesh(raw.clone(), options(NormalSource::File, 60.0)).unwrap();
    assert_well_formed(&mesh);
    assert_eq!(normal_at(&mesh, 0, 0), [0.0, 0.0, 1.0]);
    assert_eq!(normal_at(&mesh, 0, 1), [0.0, 0.0, 1.0]);
    assert_eq!(normal_at(&mesh, 0, 2), [0.0, 1.0, 0.0]);

    // No file normals at all: all generated.
    raw.corner_normals = None;
    let mesh = finish_mesh(raw, options(NormalSource::File, 180.0)).unwrap();
    assert_eq!(mesh.normals, Some(vec![[0.0, 0.0, 1.0]; 3]));
}

#[test]
fn file_normals_of_a_sphere_are_exact() {
    let sphere = shapes::sphere(6, 8).unwrap();
    let mesh = finish_mesh(sphere.clone(), options(NormalSource::File, 0.0)).unwrap();
    assert_well_formed(&mesh);
    // The exact normals are the positions: one vertex per sphere position.
    assert_eq!(mesh.positions.len(), sphere.positions.len());
    for (p, n) in mesh.positions.iter().zip(mesh.normals.as_ref().unwrap()) {
        assert_close(*n, *p);
    }
}

#[test]
fn degenerate_triangles_never_give_bad_normals() {
    let positions = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
        [5.0, 5.0, 5.0],
        [f32::NAN, 0.0, 0.0],
    ];
    let triangles = [
        [0, 1, 2], // proper, normal +z
        [0, 1, 3], // collinear, on the proper one's edge
        [4, 4, 4], // a point, alone
        [0, 5, 1], // non-finite
        [0, 2, 1], // the proper one reversed: at 0, 1 and 2 the two cancel
    ];
    let raw = raw(&positions, &triangles);
    for opts in all_modes() {
        let mesh = finish_mesh(raw.clone(), opts).unwrap();
        assert_well_formed(&mesh);
        assert_same_triangles(&raw, &mesh, &[0, 1, 2, 3, 4]);
        let source = opts.unwrap().source;
        // The lone point has no face anywhere near: the fallback.
        for k in 0..3 {
            assert_eq!(normal_at(&mesh, 2, k), [0.0, 0.0, 1.0], "{opts:?}");
        }
        // Cancelling faces fall back to each face's own normal.
        if source != NormalSource::Face {
            assert_eq!(normal_at(&mesh, 0, 2), [0.0, 0.0, 1.0], "{opts:?}");
            assert_eq!(normal_at(&mesh, 4, 1), [0.0, 0.0, -1.0], "{opts:?}");
        }
    }
    // In face mode the collinear triangle takes the faces around it, which cancel above;
    // without the reversed face it gets +z from the proper one.
    let raw = self::raw(&positions, &triangles[..4]);
    let mesh = finish_mesh(raw, options(NormalSource::Face, 180.0)).unwrap();
    assert_well_formed(&mesh);
    assert_eq!(normal_at(&mesh, 1, 0), [0.0, 0.0, 1.0]);
}

#[test]
fn face_mode_repairs_a_degenerate_triangle_from_its_neighbours() {
    // A sliver (collinear) on the edge of a triangle tilted to normal (0, -1, 1)/sqrt 2.
    let raw = raw(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 1.0],
            [2.0, 0.0, 0.0],
        ],
        &[[0, 1, 2], [0, 3, 1]],
    );
    let mesh = finish_mesh(raw, options(NormalSource::Face, 180.0)).unwrap();
    assert_well_formed(&mesh);
    for k in 0..3 {
        assert_close(normal_at(&mesh, 1, k), unit(0.0, -1.0, 1.0));
    }
}

#[test]
fn negative_zero_welds_with_zero() {
    let raw = raw(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-0.0, 0.0, -0.0],
            [0.0, 0.0, 1.0],
        ],
        &[[0, 1, 2], [3, 4, 1]],
    );
    let mesh = finish_mesh(raw, vertex(180.0)).unwrap();
    assert_eq!(mesh.indices[0], mesh.indices[3]);
    // At the origin: +z with 90 degrees and +y (the face in y = 0) with 90 degrees.
    assert_close(normal_at(&mesh, 0, 0), unit(0.0, 1.0, 1.0));
}

/// About 1M triangles; run with `cargo test --release -- --ignored`.
#[test]
#[ignore]
fn a_million_triangles_is_fast() {
    let n = 708u32;
    let positions = wavy_grid(n);
    let id = |i: u32, j: u32| i * (n + 1) + j;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            triangles.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    let raw = raw(&positions, &triangles);
    for opts in [
        vertex(180.0),
        vertex(30.0),
        options(NormalSource::Face, 0.0),
    ] {
        let start = std::time::Instant::now();
        let mesh = finish_mesh(raw.clone(), opts).unwrap();
        eprintln!(
            "{opts:?}: {} triangles, {} vertices in {:?}",
            mesh.triangle_count(),
            mesh.positions.len(),
            start.elapsed()
        );
        assert_well_formed(&mesh);
    }
}

#[test]
fn a_fan_of_30000_triangles_gets_its_crease_normals() {
    // Regression: every corner at the apex was compared with every face there, so a
    // 20,000-triangle fan took 44 s (this one, 30,000, would take about 100 s). With the
    // cap tree it takes well under a second; the result is checked against the
    // definition, summed here face by face.
    let n = 30_000u32;
    let mut positions = vec![[0.0, 0.0, 1.0]];
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        positions.push([a.cos() as f32, a.sin() as f32, 0.0]);
    }
    let triangles: Vec<[u32; 3]> = (0..n).map(|i| [0, i + 1, (i + 1) % n + 1]).collect();
    let raw = raw(&positions, &triangles);
    let mesh = finish_mesh(raw.clone(), vertex(30.0)).unwrap();
    assert_well_formed(&mesh);
    let faces = face_normals(&raw);
    let angles = corner_angles(&raw, &faces);
    let min_dot = 30f64.to_radians().cos() - CREASE_TOLERANCE;
    for t in (0..n as usize).step_by(997) {
        let own = faces[t].unwrap();
        let mut sum = DVec3::ZERO;
        for (u, face) in faces.iter().enumerate() {
            let f = face.unwrap();
            if own.dot(f) >= min_dot {
                sum += angles[3 * u] * f;
            }
        }
        let want = sum.normalize().as_vec3().to_array();
        let got = mesh.normals.as_ref().unwrap()[mesh.indices[3 * t] as usize];
        assert_close(got, want);
    }
}

/// The cube with each face (two triangles, in the shape's order) in the smoothing group
/// `group(face)`.
fn grouped_cube(group: impl Fn(usize) -> u32) -> crate::mesh::RawMesh {
    let mut cube = shapes::cube();
    cube.corner_normals = None;
    cube.smoothing_groups = Some((0..12).map(|t| group(t / 2)).collect());
    cube
}

#[test]
fn smoothing_groups_share_normals_only_within_a_group() {
    let faces = shapes::cube().corner_normals.unwrap();
    let plain = finish_mesh(shapes::cube(), vertex(180.0)).unwrap();
    // Six groups, or every face `s off`: face normals, whatever the crease angle.
    for groups in [|f: usize| f as u32 + 1, |_| 0] {
        let mesh = finish_mesh(grouped_cube(groups), vertex(180.0)).unwrap();
        assert_well_formed(&mesh);
        assert_eq!(mesh.positions.len(), 24);
        for t in 0..12 {
            for k in 0..3 {
                assert_eq!(normal_at(&mesh, t, k), faces[3 * t]);
            }
        }
    }
    // One group: the mesh of no groups at all, bit for bit.
    assert_eq!(
        finish_mesh(grouped_cube(|_| 7), vertex(180.0)).unwrap(),
        plain
    );
    // Two groups (x faces against the rest; the shape's faces are +x, -x, +y, -y, +z, -z):
    // a corner's normal is the angle-weighted sum of its own group's faces there.
    let mesh = finish_mesh(grouped_cube(|f| u32::from(f < 2) + 1), vertex(180.0)).unwrap();
    let s = 1.0 / 2f64.sqrt();
    for t in 0..12 {
        for k in 0..3 {
            let p = mesh.positions[mesh.indices[3 * t + k] as usize];
            let want = if t < 4 {
                faces[3 * t]
            } else {
                // The y and z faces meeting at the corner: (0, sy, sz) / sqrt 2.
                [
                    0.0,
                    (f64::from(p[1].signum()) * s) as f32,
                    (f64::from(p[2].signum()) * s) as f32,
                ]
            };
            assert_close(normal_at(&mesh, t, k), want);
        }
    }
    // The crease angle still applies inside a group: at 60 degrees one group is faces again.
    let mesh = finish_mesh(grouped_cube(|_| 1), vertex(60.0)).unwrap();
    assert_eq!(mesh.positions.len(), 24);
    // With the file's normals, groups do not change them.
    let mut given = shapes::cube();
    given.smoothing_groups = Some(vec![0; 12]);
    let file = options(NormalSource::File, 180.0);
    assert_eq!(
        finish_mesh(given, file).unwrap(),
        finish_mesh(shapes::cube(), file).unwrap()
    );
}
