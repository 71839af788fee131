//! Writing grown clusters out: each cluster's vertices as one new contiguous run, its
//! triangles (corner order kept), padding up to a whole segment (but after a group's last
//! cluster), and its bounds. Where each cluster goes is known from the growth alone, so the
//! clusters are written and bounded on every core, each thread its own runs of the output.

use glam::DVec3;
use rayon::prelude::*;

use super::{CLUSTER_TRIANGLES, Cluster, Grown, NormalCone, SEGMENT_INDICES, SLIVER};
use crate::mesh::pages::{huge_pages, pieces};
use crate::mesh::{MaterialGroup, Mesh};

/// Where one cluster goes in the output.
struct Place<'a> {
    /// Its vertices (mesh vertex numbers) and its triangles (places among them).
    vertices: &'a [u32],
    corners: &'a [[u8; 3]],
    /// Its first vertex and first index in the output.
    vertex: usize,
    index: usize,
    /// Followed by another cluster of its group: padded up to a whole segment.
    padded: bool,
}

impl Place<'_> {
    fn index_count(&self) -> usize {
        if self.padded {
            SEGMENT_INDICES
        } else {
            3 * self.corners.len()
        }
    }
}

/// The output's runs one thread writes: the vertices and indices of consecutive clusters.
struct Runs<'o> {
    positions: &'o mut [[f32; 3]],
    normals: Option<&'o mut [[f32; 3]]>,
    colors: Option<&'o mut [[f32; 3]]>,
    indices: &'o mut [u32],
}

/// The clustered mesh and its clusters in index-buffer order, from the clusters of every group
/// in order. `mesh` gives the vertices (its index buffer is not read: the growth holds every
/// triangle) and the groups' materials.
pub(super) fn emit(mesh: &Mesh, grown: &Grown) -> (Mesh, Vec<Cluster>) {
    let mut places = Vec::with_capacity(grown.ends.len());
    let mut groups = Vec::with_capacity(mesh.groups.len());
    let (mut vertices, mut indices, mut group_first) = (0, 0, 0);
    let mut materials = mesh.groups.iter().map(|g| g.material);
    for (cluster_vertices, corners, last_in_group) in grown.clusters() {
        let place = Place {
            vertices: cluster_vertices,
            corners,
            vertex: vertices,
            index: indices,
            padded: !last_in_group,
        };
        vertices += cluster_vertices.len();
        indices += place.index_count();
        places.push(place);
        if last_in_group {
            groups.push(MaterialGroup {
                first_index: group_first as u32,
                index_count: (indices - group_first) as u32,
                material: materials.next().expect("one last cluster per group"),
            });
            group_first = indices;
        }
    }
    // Zeroed allocations are fresh pages, not a pass: each item is written once below.
    let zeroed = |n: usize| {
        let mut v = vec![[0.0f32; 3]; n];
        huge_pages(&mut v);
        v
    };
    let mut out = Mesh {
        positions: zeroed(vertices),
        normals: mesh.normals.as_ref().map(|_| zeroed(vertices)),
        colors: mesh.colors.as_ref().map(|_| zeroed(vertices)),
        indices: vec![0; indices],
        groups,
    };
    huge_pages(&mut out.indices);
    let runs = Runs {
        positions: &mut out.positions,
        normals: out.normals.as_deref_mut(),
        colors: out.colors.as_deref_mut(),
        indices: &mut out.indices,
    };
    let threads = pieces(indices / 3).min(places.len().max(1));
    let clusters = if threads == 1 {
        write_all(mesh, &places, runs, Vec::with_capacity(places.len()))
    } else {
        write_parallel(mesh, &places, runs, threads)
    };
    (out, clusters)
}

/// `write_all` on `threads` threads, each over a run of consecutive clusters.
fn write_parallel(mesh: &Mesh, places: &[Place], runs: Runs, threads: usize) -> Vec<Cluster> {
    let per = places.len().div_ceil(threads);
    let mut rest = runs;
    let mut work = Vec::with_capacity(threads);
    for chunk in places.chunks(per) {
        let (vertices, indices) = span(chunk);
        let (mine, others) = rest.split_at(vertices, indices);
        rest = others;
        // Made here, not by the thread: glibc keeps what a thread's arena freed resident.
        work.push((chunk, mine, Vec::with_capacity(chunk.len())));
    }
    let written: Vec<Vec<Cluster>> = work
        .into_par_iter()
        .map(|(chunk, mine, clusters)| write_all(mesh, chunk, mine, clusters))
        .collect();
    written.into_iter().flatten().collect()
}

/// How many vertices and indices the clusters of `places` write.
fn span(places: &[Place]) -> (usize, usize) {
    places.iter().fold((0, 0), |(v, i), p| {
        (v + p.vertices.len(), i + p.index_count())
    })
}

impl<'o> Runs<'o> {
    /// The first `vertices` vertices and `indices` indices, and the rest.
    fn split_at(self, vertices: usize, indices: usize) -> (Runs<'o>, Runs<'o>) {
        let (p0, p1) = self.positions.split_at_mut(vertices);
        let (i0, i1) = self.indices.split_at_mut(indices);
        let split = |v: Option<&'o mut [[f32; 3]]>| v.map(|v| v.split_at_mut(vertices)).unzip();
        let (n0, n1) = split(self.normals);
        let (c0, c1) = split(self.colors);
        (
            Runs {
                positions: p0,
                normals: n0,
                colors: c0,
                indices: i0,
            },
            Runs {
                positions: p1,
                normals: n1,
                colors: c1,
                indices: i1,
            },
        )
    }
}

/// Writes the clusters of `places`, consecutive in the output, into `runs` (which start at the
/// first one's vertex and index) and returns their bounds, pushed onto `clusters` (with room
/// for them all).
fn write_all(
    mesh: &Mesh,
    places: &[Place],
    runs: Runs,
    mut clusters: Vec<Cluster>,
) -> Vec<Cluster> {
    let Some(first) = places.first() else {
        return clusters;
    };
    let (vertex0, index0) = (first.vertex, first.index);
    let Runs {
        positions,
        mut normals,
        mut colors,
        indices,
    } = runs;
    for place in places {
        let local = place.vertex - vertex0;
        for (k, &v) in place.vertices.iter().enumerate() {
            positions[local + k] = mesh.positions[v as usize];
            if let (Some(dst), Some(src)) = (normals.as_deref_mut(), mesh.normals.as_ref()) {
                dst[local + k] = src[v as usize];
            }
            if let (Some(dst), Some(src)) = (colors.as_deref_mut(), mesh.colors.as_ref()) {
                dst[local + k] = src[v as usize];
            }
        }
        let base = place.vertex as u32;
        let at = place.index - index0;
        let written = 3 * place.corners.len();
        let run = &mut indices[at..at + place.index_count()];
        for (slot, corners) in run.chunks_exact_mut(3).zip(place.corners) {
            slot.copy_from_slice(&corners.map(|corner| base + u32::from(corner)));
        }
        // Zero-area triangles on a vertex already shaded: culled at setup, they only keep the
        // next cluster on a segment boundary.
        debug_assert!(place.corners.len() <= CLUSTER_TRIANGLES);
        run[written..].fill(base);
        let mut cluster = bounds(
            &positions[..local + place.vertices.len()],
            local,
            vertex0 as u32,
            &run[..written],
            place.index as u32,
        );
        cluster.index_count = place.index_count() as u32;
        clusters.push(cluster);
    }
    clusters
}

/// The bounds of the triangles `tris` (the cluster's, padding left out), which start at
/// `first_index` in the mesh's index buffer; `positions` holds the output's vertices from
/// `first_vertex` on, the cluster's own from `own_start` on (to its end; every one a corner).
fn bounds(
    positions: &[[f32; 3]],
    own_start: usize,
    first_vertex: u32,
    tris: &[u32],
    first_index: u32,
) -> Cluster {
    let count = tris.len() / 3;
    let p = |v: u32| DVec3::from_array(positions[(v - first_vertex) as usize].map(f64::from));
    // Over the cluster's vertices rather than its corners (a third as many, or fewer): the
    // same extremes, as min and max are exact (but for the sign of a zero, which no test of
    // the bounds tells apart).
    let own_vertices = || {
        positions[own_start..]
            .iter()
            .map(|p| DVec3::from_array(p.map(f64::from)))
    };
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in own_vertices() {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let center = (lo + hi) / 2.0;
    // sqrt is correctly rounded, so monotonic: the square root of the largest square is the
    // largest length, bit for bit, for one root instead of one per vertex.
    let radius = own_vertices()
        .map(|p| (p - center).length_squared())
        .fold(0.0, f64::max)
        .sqrt();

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
