//! The cluster order as it was written before the clusters were emitted in parallel (commit
//! 7e4d877), kept verbatim for the test that the new code gives the same mesh and clusters,
//! bit for bit.
#![allow(clippy::all)]

use std::collections::VecDeque;

use glam::DVec3;

use crate::mesh::cache_order::{
    CLUSTER_TRIANGLES, CLUSTER_VERTICES, Cluster, NormalCone, SEGMENT_INDICES, SLIVER,
};
use crate::mesh::{MaterialGroup, Mesh};

/// Reorders the triangles of each material group into clusters (see the module comment) and
/// returns the new mesh with its clusters in index-buffer order. The groups keep their
/// materials and order; their ranges grow by the padding triangles, if any.
pub(super) fn cluster_mesh(mesh: &Mesh) -> (Mesh, Vec<Cluster>) {
    let extra = mesh.positions.len() / 2 + CLUSTER_VERTICES;
    let mut out = Mesh {
        positions: Vec::with_capacity(mesh.positions.len() + extra),
        normals: mesh
            .normals
            .as_ref()
            .map(|n| Vec::with_capacity(n.len() + extra)),
        colors: mesh
            .colors
            .as_ref()
            .map(|c| Vec::with_capacity(c.len() + extra)),
        indices: Vec::with_capacity(mesh.indices.len() + SEGMENT_INDICES),
        groups: Vec::with_capacity(mesh.groups.len()),
    };
    let mut clusters = Vec::with_capacity(mesh.indices.len() / SEGMENT_INDICES + 1);
    let mut builder = Builder::new(mesh.positions.len());
    for group in &mesh.groups {
        let first = group.first_index as usize;
        let tris = &mesh.indices[first..first + group.index_count as usize];
        let group_first = out.indices.len() as u32;
        let members = builder.clusters(tris);
        let last = members.len().saturating_sub(1);
        for (i, m) in members.iter().enumerate() {
            clusters.push(builder.emit(mesh, tris, m, i < last, &mut out));
        }
        out.groups.push(MaterialGroup {
            first_index: group_first,
            index_count: out.indices.len() as u32 - group_first,
            material: group.material,
        });
    }
    (out, clusters)
}

/// One cluster: its triangles (numbers within the group) and vertices (mesh vertex numbers,
/// in first-use order).
struct Members {
    triangles: Vec<u32>,
    vertices: Vec<u32>,
}

/// Greedy cluster growth over the vertex-triangle adjacency of one group at a time: from a
/// seed, first the triangles whose vertices are all in the cluster already, then neighbours
/// in breadth-first order, which keeps clusters compact and round. The next seed comes from
/// the border of the last cluster, so consecutive clusters are neighbours on the surface and
/// the visible ones form few runs.
struct Builder {
    /// Per mesh vertex: the number of the cluster that last took it (u32::MAX: none); the
    /// numbers keep growing across groups, so it is never cleared.
    mark: Vec<u32>,
    /// Per mesh vertex: its place in the current cluster's vertex run.
    slot: Vec<u32>,
    next_id: u32,
    /// Per mesh vertex: where its incident triangles start in `incident` (CSR).
    starts: Vec<u32>,
    incident: Vec<u32>,
}

impl Builder {
    fn new(vertex_count: usize) -> Builder {
        Builder {
            mark: vec![u32::MAX; vertex_count],
            slot: vec![0; vertex_count],
            next_id: 0,
            starts: vec![0; vertex_count + 1],
            incident: Vec::new(),
        }
    }

    fn adjacency(&mut self, tris: &[u32]) {
        self.starts.iter_mut().for_each(|s| *s = 0);
        for &v in tris {
            self.starts[v as usize + 1] += 1;
        }
        for v in 0..self.starts.len() - 1 {
            self.starts[v + 1] += self.starts[v];
        }
        let mut next = self.starts.clone();
        self.incident.clear();
        self.incident.resize(tris.len(), 0);
        for (corner, &v) in tris.iter().enumerate() {
            let slot = &mut next[v as usize];
            self.incident[*slot as usize] = (corner / 3) as u32;
            *slot += 1;
        }
    }

    fn clusters(&mut self, tris: &[u32]) -> Vec<Members> {
        self.adjacency(tris);
        let count = tris.len() / 3;
        let mut assigned = vec![false; count];
        let mut out: Vec<Members> = Vec::with_capacity(count / CLUSTER_TRIANGLES + 1);
        let mut scan = 0usize;
        let mut frontier: VecDeque<u32> = VecDeque::new();
        let mut complete: Vec<u32> = Vec::new();
        loop {
            let id = self.next_id;
            self.next_id += 1;
            // Seed: a border triangle of the previous cluster, else the next in file order.
            let seed = frontier
                .iter()
                .copied()
                .find(|&t| !assigned[t as usize])
                .or_else(|| {
                    while scan < count && assigned[scan] {
                        scan += 1;
                    }
                    (scan < count).then_some(scan as u32)
                });
            let Some(seed) = seed else { break };
            frontier.clear();
            complete.clear();
            let mut members = Members {
                triangles: Vec::with_capacity(CLUSTER_TRIANGLES),
                vertices: Vec::with_capacity(CLUSTER_VERTICES),
            };
            let mut grow = Growth {
                tris,
                id,
                assigned: &mut assigned,
                members: &mut members,
                frontier: &mut frontier,
                complete: &mut complete,
            };
            grow.add(self, seed);
            while grow.members.triangles.len() < CLUSTER_TRIANGLES {
                let t = match grow.next(self) {
                    Some(t) => t,
                    None => {
                        // A pocket with no room to grow: go on elsewhere rather than pad.
                        while scan < count && grow.assigned[scan] {
                            scan += 1;
                        }
                        if scan >= count || grow.members.vertices.len() + 3 > CLUSTER_VERTICES {
                            break;
                        }
                        scan as u32
                    }
                };
                grow.add(self, t);
            }
            out.push(members);
        }
        out
    }

    /// Appends one cluster to `out`: its vertices as one new contiguous run, its triangles
    /// (corner order kept), padding up to a whole segment when `pad`, and its bounds.
    fn emit(
        &mut self,
        mesh: &Mesh,
        tris: &[u32],
        members: &Members,
        pad: bool,
        out: &mut Mesh,
    ) -> Cluster {
        let base = out.positions.len() as u32;
        let first_index = out.indices.len() as u32;
        for (i, &v) in members.vertices.iter().enumerate() {
            self.slot[v as usize] = base + i as u32;
            out.positions.push(mesh.positions[v as usize]);
            if let (Some(dst), Some(src)) = (out.normals.as_mut(), mesh.normals.as_ref()) {
                dst.push(src[v as usize]);
            }
            if let (Some(dst), Some(src)) = (out.colors.as_mut(), mesh.colors.as_ref()) {
                dst.push(src[v as usize]);
            }
        }
        for &t in &members.triangles {
            for &v in &tris[3 * t as usize..3 * t as usize + 3] {
                out.indices.push(self.slot[v as usize]);
            }
        }
        let cluster = bounds(out, first_index, members.triangles.len());
        if pad {
            // Zero-area triangles on a vertex already shaded: culled at setup, they only keep
            // the next cluster on a segment boundary.
            let filler = base;
            for _ in members.triangles.len()..CLUSTER_TRIANGLES {
                out.indices.extend_from_slice(&[filler; 3]);
            }
        }
        Cluster {
            index_count: out.indices.len() as u32 - first_index,
            ..cluster
        }
    }
}

/// The state of one cluster while it grows.
struct Growth<'a> {
    tris: &'a [u32],
    id: u32,
    assigned: &'a mut [bool],
    members: &'a mut Members,
    frontier: &'a mut VecDeque<u32>,
    complete: &'a mut Vec<u32>,
}

impl Growth<'_> {
    fn corners(&self, t: u32) -> &[u32] {
        &self.tris[3 * t as usize..3 * t as usize + 3]
    }

    /// The next triangle to take: one that adds no vertex, else the oldest border triangle
    /// whose new vertices still fit.
    fn next(&mut self, b: &Builder) -> Option<u32> {
        while let Some(t) = self.complete.pop() {
            if !self.assigned[t as usize] {
                return Some(t);
            }
        }
        while let Some(t) = self.frontier.pop_front() {
            if self.assigned[t as usize] {
                continue;
            }
            let new = self
                .corners(t)
                .iter()
                .filter(|&&v| b.mark[v as usize] != self.id)
                .count();
            if self.members.vertices.len() + new <= CLUSTER_VERTICES {
                return Some(t);
            }
        }
        None
    }

    fn add(&mut self, b: &mut Builder, t: u32) {
        self.assigned[t as usize] = true;
        self.members.triangles.push(t);
        for k in 0..3 {
            let v = self.tris[3 * t as usize + k];
            if b.mark[v as usize] == self.id {
                continue;
            }
            b.mark[v as usize] = self.id;
            self.members.vertices.push(v);
            let range = b.starts[v as usize] as usize..b.starts[v as usize + 1] as usize;
            for &u in &b.incident[range] {
                if self.assigned[u as usize] {
                    continue;
                }
                let inside = self
                    .corners(u)
                    .iter()
                    .all(|&w| b.mark[w as usize] == self.id);
                if inside {
                    self.complete.push(u);
                } else {
                    self.frontier.push_back(u);
                }
            }
        }
    }
}

/// The bounds of `count` triangles of `mesh` from `first_index`.
fn bounds(mesh: &Mesh, first_index: u32, count: usize) -> Cluster {
    let tris = &mesh.indices[first_index as usize..first_index as usize + 3 * count];
    let p = |v: u32| DVec3::from_array(mesh.positions[v as usize].map(f64::from));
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

#[cfg(test)]
mod tests {
    use crate::mesh::cache_order::cluster_mesh;
    use crate::mesh::{NormalOptions, finish_mesh, shapes};
    use crate::scene::{Material, NormalSource};

    fn finished(raw: crate::mesh::RawMesh, source: NormalSource) -> crate::mesh::Mesh {
        let options = NormalOptions {
            source,
            crease_angle_deg: 180.0,
        };
        finish_mesh(raw, Some(options)).unwrap()
    }

    #[test]
    fn parallel_emission_gives_the_old_mesh_and_clusters() {
        let mut meshes = vec![
            finished(shapes::sphere(40, 60).unwrap(), NormalSource::File),
            finished(shapes::sphere(200, 300).unwrap(), NormalSource::Vertex),
            finished(shapes::sphere(7, 5).unwrap(), NormalSource::Face),
            finished(shapes::cube(), NormalSource::Face),
        ];
        // Three materials in stripes, and vertex colours.
        let mut striped = shapes::sphere(90, 120).unwrap();
        striped.materials = vec![Material::default(); 3];
        striped.triangle_materials = (0..striped.triangles.len() as u32)
            .map(|t| (t / 1000) % 3)
            .collect();
        let mut mesh = finished(striped, NormalSource::Vertex);
        mesh.colors = Some(mesh.positions.iter().map(|p| p.map(f32::abs)).collect());
        meshes.push(mesh);
        let mut no_normals = finished(shapes::sphere(64, 64).unwrap(), NormalSource::Vertex);
        no_normals.normals = None;
        meshes.push(no_normals);
        for mesh in meshes {
            let (new_mesh, new_clusters) = cluster_mesh(mesh.clone());
            let (old_mesh, old_clusters) = super::cluster_mesh(&mesh);
            assert_eq!(new_mesh, old_mesh);
            assert_eq!(new_clusters, old_clusters);
        }
    }
}
