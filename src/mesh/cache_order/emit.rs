//! Writing grown clusters out, as they come from the growth: each cluster's vertices as one
//! new contiguous run, its triangles (corner order kept), padding up to a whole segment (but
//! after a group's last cluster), and its bounds.

use glam::DVec3;

use super::{
    CLUSTER_TRIANGLES, CLUSTER_VERTICES, Cluster, Grown, Members, NormalCone, SEGMENT_INDICES,
    SLIVER,
};
use crate::mesh::par;
use crate::mesh::{MaterialGroup, Mesh};

/// The clustered mesh and its clusters in index-buffer order, from the clusters of every group
/// in order, each group's followed by `Grown::GroupEnd`.
pub(super) fn emit(mesh: &Mesh, grown: impl IntoIterator<Item = Grown>) -> (Mesh, Vec<Cluster>) {
    // Border vertices are copied into each cluster that uses them: room for half again as
    // many, reserved once (pages not written are never resident).
    let extra = mesh.positions.len() / 2 + CLUSTER_VERTICES;
    let reserve = |n: usize| {
        let mut v = Vec::with_capacity(n + extra);
        par::huge_pages(v.spare_capacity_mut());
        v
    };
    let mut out = Mesh {
        positions: reserve(mesh.positions.len()),
        normals: mesh.normals.as_ref().map(|n| reserve(n.len())),
        colors: mesh.colors.as_ref().map(|c| reserve(c.len())),
        indices: Vec::with_capacity(mesh.indices.len() + SEGMENT_INDICES),
        groups: Vec::with_capacity(mesh.groups.len()),
    };
    par::huge_pages(out.indices.spare_capacity_mut());
    let mut clusters = Vec::with_capacity(mesh.indices.len() / SEGMENT_INDICES + 1);
    let mut groups = mesh.groups.iter();
    let mut group_first = 0;
    // The last cluster written, padded once the next one shows it was not its group's last.
    let mut unpadded: Option<u32> = None;
    for g in grown {
        match g {
            Grown::Cluster(members) => {
                if let Some(base) = unpadded.take() {
                    pad(&mut out, clusters.last_mut().expect("written"), base);
                }
                let base = out.positions.len() as u32;
                clusters.push(write(mesh, &members, &mut out));
                unpadded = Some(base);
            }
            Grown::GroupEnd => {
                unpadded = None;
                let group = groups.next().expect("one end per group");
                out.groups.push(MaterialGroup {
                    first_index: group_first,
                    index_count: out.indices.len() as u32 - group_first,
                    material: group.material,
                });
                group_first = out.indices.len() as u32;
            }
        }
    }
    (out, clusters)
}

/// Appends one cluster to `out`: its vertices as one new contiguous run, its triangles, and
/// its bounds.
fn write(mesh: &Mesh, members: &Members, out: &mut Mesh) -> Cluster {
    let base = out.positions.len() as u32;
    let first_index = out.indices.len() as u32;
    for &v in &members.vertices {
        out.positions.push(mesh.positions[v as usize]);
        if let (Some(dst), Some(src)) = (out.normals.as_mut(), mesh.normals.as_ref()) {
            dst.push(src[v as usize]);
        }
        if let (Some(dst), Some(src)) = (out.colors.as_mut(), mesh.colors.as_ref()) {
            dst.push(src[v as usize]);
        }
    }
    for corners in &members.corners {
        out.indices
            .extend(corners.map(|corner| base + u32::from(corner)));
    }
    bounds(
        &out.positions,
        &out.indices[first_index as usize..],
        first_index,
    )
}

/// Pads the cluster just written (whose vertices start at `base`) up to a whole segment.
fn pad(out: &mut Mesh, cluster: &mut Cluster, base: u32) {
    // Zero-area triangles on a vertex already shaded: culled at setup, they only keep the next
    // cluster on a segment boundary.
    debug_assert!(cluster.index_count as usize <= 3 * CLUSTER_TRIANGLES);
    let missing = SEGMENT_INDICES - cluster.index_count as usize;
    out.indices.extend(std::iter::repeat_n(base, missing));
    cluster.index_count = SEGMENT_INDICES as u32;
}

/// The bounds of the triangles `tris` (the cluster's, padding left out), which start at
/// `first_index` in the mesh's index buffer.
fn bounds(positions: &[[f32; 3]], tris: &[u32], first_index: u32) -> Cluster {
    let count = tris.len() / 3;
    let p = |v: u32| DVec3::from_array(positions[v as usize].map(f64::from));
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &v in tris {
        lo = lo.min(p(v));
        hi = hi.max(p(v));
    }
    let center = (lo + hi) / 2.0;
    let radius = tris
        .iter()
        .map(|&v| (p(v) - center).length())
        .fold(0.0, f64::max);

    let mut sum = DVec3::ZERO;
    let mut thickness = f64::INFINITY;
    let mut plane_offset = f64::NEG_INFINITY;
    let mut reliable = true;
    let mut normals = Vec::with_capacity(count);
    for t in tris.chunks_exact(3) {
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let (e1, e2, e3) = (b - a, c - a, c - b);
        let cross = e1.cross(e2);
        let twice_area = cross.length();
        let perimeter = e1.length() + e2.length() + e3.length();
        let well_shaped = twice_area > SLIVER * e1.length() * e2.length();
        if !well_shaped || !twice_area.is_finite() {
            reliable = false;
            thickness = 0.0;
            continue;
        }
        thickness = thickness.min(twice_area / perimeter);
        let n = cross / twice_area;
        plane_offset = plane_offset.max(n.dot(center - a));
        normals.push(n);
        sum += cross;
    }
    let cone = (reliable && !normals.is_empty())
        .then(|| sum.try_normalize())
        .flatten()
        .and_then(|axis| {
            let min_cos = normals.iter().map(|n| axis.dot(*n)).fold(1.0, f64::min);
            (min_cos > 0.0).then(|| NormalCone {
                axis,
                half_angle: min_cos.clamp(-1.0, 1.0).acos(),
            })
        });
    Cluster {
        first_index,
        index_count: (3 * count) as u32,
        center,
        radius,
        plane_offset: plane_offset.min(radius),
        cone,
        thickness: if thickness.is_finite() {
            thickness
        } else {
            0.0
        },
    }
}
