//! Writing grown clusters out: each cluster's vertices as one new contiguous run, its
//! triangles (corner order kept), padding up to a whole segment, and its bounds. Every
//! cluster's place in the output is known once all are grown, so the output is allocated at
//! its exact size and the clusters are written and bounded on several threads, each into its
//! own disjoint runs: the same bytes as one thread writes.

use glam::DVec3;

use super::{CLUSTER_TRIANGLES, Cluster, Members, NormalCone, SEGMENT_INDICES, SLIVER};
use crate::mesh::normals::par;
use crate::mesh::{MaterialGroup, Mesh};

/// Where one cluster goes in the output.
struct Place<'a> {
    members: &'a Members,
    vertex_base: usize,
    first_index: usize,
    /// Padded to a whole segment (every cluster of a group but its last).
    pad: bool,
}

impl Place<'_> {
    fn index_count(&self) -> usize {
        if self.pad {
            SEGMENT_INDICES
        } else {
            3 * self.members.corners.len()
        }
    }
}

/// The output run of one thread: clusters, vertices and indices.
struct Part<'o, 'p> {
    places: &'p [Place<'p>],
    vertex_base: usize,
    positions: &'o mut [[f32; 3]],
    normals: Option<&'o mut [[f32; 3]]>,
    colors: Option<&'o mut [[f32; 3]]>,
    indices: &'o mut [u32],
}

/// The clustered mesh, per group the clusters `grown` for it, and the clusters in
/// index-buffer order.
pub(super) fn emit(mesh: &Mesh, grown: &[Vec<Members>]) -> (Mesh, Vec<Cluster>) {
    let mut places = Vec::with_capacity(grown.iter().map(Vec::len).sum());
    let mut groups = Vec::with_capacity(mesh.groups.len());
    let (mut vertices, mut indices) = (0, 0);
    for (group, members) in mesh.groups.iter().zip(grown) {
        let group_first = indices;
        let last = members.len().saturating_sub(1);
        for (i, members) in members.iter().enumerate() {
            let place = Place {
                members,
                vertex_base: vertices,
                first_index: indices,
                pad: i < last,
            };
            vertices += members.vertices.len();
            indices += place.index_count();
            places.push(place);
        }
        groups.push(MaterialGroup {
            first_index: group_first as u32,
            index_count: (indices - group_first) as u32,
            material: group.material,
        });
    }
    // Zeroed allocations: fresh pages, each written once below.
    let mut out = Mesh {
        positions: vec![[0.0; 3]; vertices],
        normals: mesh.normals.as_ref().map(|_| vec![[0.0; 3]; vertices]),
        colors: mesh.colors.as_ref().map(|_| vec![[0.0; 3]; vertices]),
        indices: vec![0; indices],
        groups,
    };
    par::huge_pages(&mut out.positions);
    out.normals.as_deref_mut().map(par::huge_pages);
    out.colors.as_deref_mut().map(par::huge_pages);
    par::huge_pages(&mut out.indices);
    let parts = split(&places, &mut out);
    let clusters = if parts.len() == 1 {
        parts.into_iter().flat_map(|p| write(mesh, p)).collect()
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = parts
                .into_iter()
                .map(|p| s.spawn(move || write(mesh, p)))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        })
    };
    (out, clusters)
}

/// Cuts the clusters into runs of about equal index counts, one per thread, with the output
/// each writes.
fn split<'o, 'p>(places: &'p [Place<'p>], out: &'o mut Mesh) -> Vec<Part<'o, 'p>> {
    let total = out.indices.len();
    let threads = par::threads_for(total / 3);
    let mut parts = Vec::with_capacity(threads);
    let mut positions = &mut out.positions[..];
    let mut normals = out.normals.as_deref_mut();
    let mut colors = out.colors.as_deref_mut();
    let mut indices = &mut out.indices[..];
    let (mut start, mut vertex_base, mut first_index) = (0, 0, 0);
    for k in 1..=threads {
        // The first place of the next part: where the index count passes k / threads.
        let end = if k == threads {
            places.len()
        } else {
            start + places[start..].partition_point(|p| p.first_index < total * k / threads)
        };
        let (vertex_end, index_end) = places.get(end).map_or(
            (positions.len() + vertex_base, total),
            |p| (p.vertex_base, p.first_index),
        );
        let take = |s: &mut &'o mut [[f32; 3]]| {
            let (head, tail) = std::mem::take(s).split_at_mut(vertex_end - vertex_base);
            *s = tail;
            head
        };
        let part_normals = normals.as_mut().map(&take);
        let part_colors = colors.as_mut().map(&take);
        let part_positions = take(&mut positions);
        let (part_indices, rest) = std::mem::take(&mut indices).split_at_mut(index_end - first_index);
        indices = rest;
        parts.push(Part {
            places: &places[start..end],
            vertex_base,
            positions: part_positions,
            normals: part_normals,
            colors: part_colors,
            indices: part_indices,
        });
        (start, vertex_base, first_index) = (end, vertex_end, index_end);
    }
    parts
}

/// Writes one part's clusters and returns their bounds.
fn write(mesh: &Mesh, part: Part) -> Vec<Cluster> {
    let Part {
        places,
        vertex_base: part_vertices,
        positions,
        mut normals,
        mut colors,
        indices,
    } = part;
    let part_first = places.first().map_or(0, |p| p.first_index);
    let mut clusters = Vec::with_capacity(places.len());
    for place in places {
        let members = place.members;
        let at = place.vertex_base - part_vertices;
        for (i, &v) in members.vertices.iter().enumerate() {
            positions[at + i] = mesh.positions[v as usize];
            if let (Some(dst), Some(src)) = (normals.as_deref_mut(), mesh.normals.as_ref()) {
                dst[at + i] = src[v as usize];
            }
            if let (Some(dst), Some(src)) = (colors.as_deref_mut(), mesh.colors.as_ref()) {
                dst[at + i] = src[v as usize];
            }
        }
        let base = place.vertex_base as u32;
        let first = place.first_index - part_first;
        let run = &mut indices[first..first + place.index_count()];
        let (tris, padding) = run.split_at_mut(3 * members.corners.len());
        for (tri, corners) in tris.chunks_exact_mut(3).zip(&members.corners) {
            for (index, &corner) in tri.iter_mut().zip(corners) {
                *index = base + u32::from(corner);
            }
        }
        // Zero-area triangles on a vertex already shaded: culled at setup, they only keep the
        // next cluster on a segment boundary.
        padding.fill(base);
        debug_assert!(!place.pad || members.corners.len() <= CLUSTER_TRIANGLES);
        let cluster = bounds(positions, part_vertices as u32, tris, place.first_index as u32);
        clusters.push(Cluster {
            index_count: place.index_count() as u32,
            ..cluster
        });
    }
    clusters
}

/// The bounds of the triangles `tris` (the cluster's, padding left out), whose indices start
/// at `first_index` in the mesh and address `positions` less `vertex_offset`.
fn bounds(positions: &[[f32; 3]], vertex_offset: u32, tris: &[u32], first_index: u32) -> Cluster {
    let count = tris.len() / 3;
    let p = |v: u32| DVec3::from_array(positions[(v - vertex_offset) as usize].map(f64::from));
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

