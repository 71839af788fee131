//! From a raw mesh to the mesh the renderer uploads: checked, grouped by material, with the
//! normals asked for, and indexed.

use super::index::index_vertices;
use super::normals::corner_normals;
use super::provoking::index_provoking;
use super::{MaterialGroup, Mesh, MeshError, NormalOptions, RawMesh, VertexLayout};

/// Chooses each corner's normal (see `NormalSource`), groups the triangles by material and
/// indexes the vertices: one output vertex per distinct (position, normal) pair, or (position,
/// normal, colour) where the raw mesh has vertex colours (which must all be given: a vertex
/// without one holds NaN, which `render::prepare` fills in first).
///
/// The order of the corners within each triangle is kept, so the last one stays the vertex
/// whose colour flat shading shows.
pub fn finish_mesh(raw: RawMesh, normals: Option<NormalOptions>) -> Result<Mesh, MeshError> {
    finish_mesh_laid_out(raw, normals, VertexLayout::PerCorner).map(|(mesh, _)| mesh)
}

/// `finish_mesh`, with the vertices laid out as `wanted` where the mesh allows it: the
/// provoking layout only where every triangle's corners carry one normal (`mesh::provoking`);
/// otherwise, and without normals, per corner. Returns the layout it used.
pub fn finish_mesh_laid_out(
    mut raw: RawMesh,
    normals: Option<NormalOptions>,
    wanted: VertexLayout,
) -> Result<(Mesh, VertexLayout), MeshError> {
    check_raw(&raw)?;
    let order = triangles_by_material(&raw.triangle_materials);
    let groups = material_groups(&raw, &order);
    let Some(options) = normals else {
        // Ambient only: the raw positions and triangles, nothing to weld or compute.
        let indices = order
            .iter()
            .flat_map(|&t| raw.triangles[t as usize])
            .collect();
        let mesh = Mesh {
            positions: raw.positions,
            normals: None,
            colors: raw.vertex_colors,
            indices,
            groups,
        };
        return Ok((mesh, VertexLayout::PerCorner));
    };
    let normals = corner_normals(&mut raw, options);
    let (mut mesh, layout) = crate::trace::timed("index", || {
        if wanted == VertexLayout::Provoking && normals.is_faceted(&raw) {
            let mesh = index_provoking(&raw, &order, |c| normals.corner(&raw, c));
            (mesh, VertexLayout::Provoking)
        } else {
            (
                index_vertices(&mut raw, &order, normals),
                VertexLayout::PerCorner,
            )
        }
    });
    mesh.groups = groups;
    Ok((mesh, layout))
}

/// The raw mesh must be consistent, and its index buffer must fit 32-bit indices.
fn check_raw(raw: &RawMesh) -> Result<(), MeshError> {
    let fail = |message| Err(MeshError::shape("mesh", message));
    let triangles = raw.triangles.len();
    let positions = raw.positions.len();
    // The arrays of one item per triangle (or corner), and per position.
    let per_triangle = |what: &str, n: Option<usize>, want: usize| match n {
        Some(n) if n != want => fail(format!("{n} {what} for {triangles} triangles")),
        _ => Ok(()),
    };
    let per_position = |what: &str, n: Option<usize>| match n {
        Some(n) if n != positions => fail(format!("{n} {what} for {positions} positions")),
        _ => Ok(()),
    };
    let len = |v: &Option<Vec<[f32; 3]>>| v.as_ref().map(Vec::len);
    if triangles.saturating_mul(3) > u32::MAX as usize {
        return fail(format!(
            "{triangles} triangles need more indices than a 32-bit index buffer holds"
        ));
    }
    if raw.materials.is_empty() {
        return fail("no materials".to_string());
    }
    let materials = raw.triangle_materials.len();
    per_triangle("triangle materials", Some(materials), triangles)?;
    if let Some(m) = raw
        .triangle_materials
        .iter()
        .find(|&&m| m as usize >= raw.materials.len())
    {
        return fail(format!(
            "material {m} of {} does not exist",
            raw.materials.len()
        ));
    }
    if let Some(v) = raw
        .triangles
        .iter()
        .flatten()
        .find(|&&v| v as usize >= positions)
    {
        return fail(format!("vertex {v} out of range ({positions} positions)"));
    }
    per_triangle("corner normals", len(&raw.corner_normals), 3 * triangles)?;
    if raw.position_normals.is_some() && raw.corner_normals.is_some() {
        return fail("normals both per corner and per position".to_string());
    }
    per_position("position normals", len(&raw.position_normals))?;
    let groups = raw.smoothing_groups.as_ref().map(Vec::len);
    per_triangle("smoothing groups", groups, triangles)?;
    per_position("vertex colours", len(&raw.vertex_colors))
}

/// Gives every vertex of a mesh with vertex colours a colour: one the file gives none (NaN)
/// takes the kd of the material of a triangle that uses it (the colour it would have had),
/// one no triangle uses black.
pub fn fill_missing_colors(raw: &mut RawMesh) {
    let Some(colors) = &mut raw.vertex_colors else {
        return;
    };
    if !colors.iter().flatten().any(|c| c.is_nan()) {
        return;
    }
    for (tri, &m) in raw.triangles.iter().zip(&raw.triangle_materials) {
        let kd = raw.materials[m as usize].kd.as_vec3().to_array();
        for &v in tri {
            let c = &mut colors[v as usize];
            if c[0].is_nan() {
                *c = kd;
            }
        }
    }
    for c in colors.iter_mut().filter(|c| c[0].is_nan()) {
        *c = [0.0; 3];
    }
}

/// Triangle numbers, stably sorted by material (u32: `check_raw` keeps them below 2^32 / 3).
fn triangles_by_material(triangle_materials: &[u32]) -> Vec<u32> {
    let mut order: Vec<u32> = (0..triangle_materials.len() as u32).collect();
    // One material (most meshes): already in order.
    if triangle_materials.windows(2).any(|w| w[0] > w[1]) {
        order.sort_by_key(|&t| triangle_materials[t as usize]);
    }
    order
}

/// One group per run of a material in `order` (materials without triangles get none).
fn material_groups(raw: &RawMesh, order: &[u32]) -> Vec<MaterialGroup> {
    let material = |t: u32| raw.triangle_materials[t as usize];
    let mut first = 0;
    order
        .chunk_by(|&a, &b| material(a) == material(b))
        .map(|run| {
            let group = MaterialGroup {
                first_index: 3 * first as u32,
                index_count: 3 * run.len() as u32,
                material: raw.materials[material(run[0]) as usize],
            };
            first += run.len();
            group
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::appearance::Material;
    use crate::mesh::shapes;
    use crate::mesh::test_support::*;

    #[test]
    fn triangles_are_grouped_by_material_in_order() {
        let red = Material {
            kd: DVec3::new(1.0, 0.0, 0.0),
            ..Material::default()
        };
        let unused = Material {
            shininess: 7.0,
            ..Material::default()
        };
        let blue = Material {
            kd: DVec3::new(0.0, 0.0, 1.0),
            ..Material::default()
        };
        // Triangle t: (2t, 0, 0), (2t + 1, 0, 0), (2t, 1, 0).
        let positions: Vec<[f32; 3]> = (0..12)
            .map(|i| {
                let (t, k) = (i / 3, i % 3);
                [(2 * t + u32::from(k == 1)) as f32, f32::from(k == 2), 0.0]
            })
            .collect();
        let triangles: Vec<[u32; 3]> = (0..4).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        let raw = RawMesh {
            positions,
            triangles,
            corner_normals: None,
            triangle_materials: vec![2, 0, 2, 0],
            materials: vec![red, unused, blue],
            ..RawMesh::default()
        };
        let want_groups = vec![
            MaterialGroup {
                first_index: 0,
                index_count: 6,
                material: red,
            },
            MaterialGroup {
                first_index: 6,
                index_count: 6,
                material: blue,
            },
        ];
        let mesh = finish_mesh(raw.clone(), None).unwrap();
        assert_eq!(mesh.normals, None);
        assert_eq!(mesh.positions, raw.positions);
        assert_eq!(mesh.indices, vec![3, 4, 5, 9, 10, 11, 0, 1, 2, 6, 7, 8]);
        assert_eq!(mesh.groups, want_groups);
        for opts in all_modes() {
            let mesh = finish_mesh(raw.clone(), opts).unwrap();
            assert_well_formed(&mesh);
            assert_same_triangles(&raw, &mesh, &[1, 3, 0, 2]);
            assert_eq!(mesh.groups, want_groups);
        }
    }

    #[test]
    fn corner_order_is_kept_in_every_mode() {
        let sphere = shapes::sphere(5, 7).unwrap();
        let order: Vec<usize> = (0..sphere.triangles.len()).collect();
        for opts in all_modes().into_iter().chain([None]) {
            let mesh = finish_mesh(sphere.clone(), opts).unwrap();
            assert_same_triangles(&sphere, &mesh, &order);
            if opts.is_some() {
                assert_well_formed(&mesh);
            }
        }
    }

    #[test]
    fn inconsistent_raw_meshes_are_errors() {
        let good = raw(
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[[0, 1, 2]],
        );
        let mut bad_index = good.clone();
        bad_index.triangles[0][2] = 3;
        let mut bad_material = good.clone();
        bad_material.triangle_materials[0] = 1;
        let mut no_materials = good.clone();
        no_materials.materials.clear();
        let mut short_normals = good.clone();
        short_normals.corner_normals = Some(vec![[0.0, 0.0, 1.0]; 2]);
        let mut short_groups = good.clone();
        short_groups.smoothing_groups = Some(vec![]);
        let mut short_colours = good.clone();
        short_colours.vertex_colors = Some(vec![[1.0; 3]; 2]);
        for raw in [
            bad_index,
            bad_material,
            no_materials,
            short_normals,
            short_groups,
            short_colours,
        ] {
            let err = finish_mesh(raw, vertex(180.0)).unwrap_err();
            assert!(matches!(err, MeshError::Shape { .. }), "{err}");
        }
    }
}

/// Normals given per position and the same normals given per corner make the same mesh, bit
/// for bit, in every layout and with every source (the per-position paths of `normals` and
/// `index` against the per-corner ones).
#[cfg(test)]
mod position_normal_tests {
    use super::*;
    use crate::appearance::{Material, NormalSource};
    use crate::mesh::shapes;

    fn per_corner(mut raw: RawMesh) -> RawMesh {
        assert!(raw.position_normals.is_some(), "per position");
        raw.expand_position_normals();
        raw
    }

    /// Raw meshes with normals per position: a shape (unique positions in first-use order),
    /// one with bit-equal positions under other indices (-0.0 beside 0.0) and different
    /// normals there, one with a normal that is not usable, one with two materials.
    fn meshes() -> Vec<RawMesh> {
        let sphere = shapes::sphere(12, 16).unwrap();
        let mut welded = sphere.clone();
        let n = welded.positions.len() as u32;
        welded
            .positions
            .extend([[0.0, 1.0, 0.0], [-0.0, -1.0, 0.0]]);
        welded.triangles[0][0] = n;
        welded.triangles.last_mut().unwrap()[1] = n + 1;
        let normals = welded.position_normals.as_mut().unwrap();
        normals.extend([[0.0, 2.0, 0.5], [0.0, -1.0, 0.0]]);
        let mut unusable = sphere.clone();
        unusable.position_normals.as_mut().unwrap()[7] = [0.0; 3];
        let mut materials = sphere.clone();
        materials.materials = vec![Material::default(); 2];
        materials.triangle_materials = (0..materials.triangles.len() as u32)
            .map(|t| (t / 5) % 2)
            .collect();
        vec![sphere, welded, unusable, materials]
    }

    #[test]
    fn normals_per_position_give_the_per_corner_mesh() {
        for (i, raw) in meshes().into_iter().enumerate() {
            for source in [NormalSource::File, NormalSource::Vertex, NormalSource::Face] {
                for layout in [VertexLayout::PerCorner, VertexLayout::Provoking] {
                    let options = Some(NormalOptions {
                        source,
                        crease_angle_deg: 180.0,
                    });
                    let want = finish_mesh_laid_out(per_corner(raw.clone()), options, layout);
                    let got = finish_mesh_laid_out(raw.clone(), options, layout);
                    let bits = |m: &Mesh| {
                        let v = |a: &[[f32; 3]]| -> Vec<[u32; 3]> {
                            a.iter().map(|x| x.map(f32::to_bits)).collect()
                        };
                        (
                            v(&m.positions),
                            v(m.normals.as_ref().unwrap()),
                            m.indices.clone(),
                        )
                    };
                    let (want, got) = (want.unwrap(), got.unwrap());
                    assert_eq!(want.1, got.1, "mesh {i} {source:?} {layout:?}");
                    assert_eq!(
                        bits(&want.0),
                        bits(&got.0),
                        "mesh {i} {source:?} {layout:?}"
                    );
                    assert_eq!(want.0.groups, got.0.groups);
                }
            }
        }
    }

    #[test]
    fn normals_both_per_corner_and_per_position_are_refused() {
        let mut raw = shapes::sphere(4, 5).unwrap();
        let both = per_corner(raw.clone()).corner_normals;
        raw.corner_normals = both;
        let err = finish_mesh(raw, None).unwrap_err().to_string();
        assert!(err.contains("both per corner and per position"), "{err}");
        let mut short = shapes::sphere(4, 5).unwrap();
        short.position_normals.as_mut().unwrap().pop();
        let err = finish_mesh(short, None).unwrap_err().to_string();
        assert!(err.contains("position normals for"), "{err}");
    }
}
