//! Vertex-cache order and clusters for Mesa's draw module (lavapipe, llvmpipe, softpipe).
//!
//! The draw module splits an indexed triangle list into segments of 1023 indices (its
//! `SEGMENT_SIZE` of 1024 elements rounded down to whole triangles) and, per segment, shades
//! each index that misses a 256-entry direct-mapped cache keyed by `index % 256`. Shading is
//! cheapest when each segment is a compact patch whose vertices are distinct modulo 256: then
//! every vertex of the patch is shaded exactly once. So the triangles of each material group
//! are gathered here into clusters of exactly `CLUSTER_TRIANGLES` triangles (the group's last
//! cluster may be shorter; one that runs out of room for vertices first is padded with
//! degenerate triangles that repeat one of its vertices and draw nothing), each cluster's
//! vertices are copied into one contiguous run of at most `CLUSTER_VERTICES` (vertices on a
//! cluster border are duplicated), and each cluster gets the object-space bounds that let a
//! renderer skip it when it is wholly back-facing or outside the view (`Cluster`).
//!
//! Only whole triangles move: the corners of a triangle keep their order, so its last vertex,
//! the one whose colour flat shading shows (OpenGL's provoking vertex), stays last.

use std::collections::VecDeque;

use glam::DVec3;

use rayon::prelude::*;

use super::Mesh;
use super::pages::{huge_pages, pieces};

mod emit;

/// Triangles per cluster: one draw-module segment.
pub const CLUSTER_TRIANGLES: usize = 341;
/// Vertices per cluster: the draw module's direct-mapped vertex cache.
pub const CLUSTER_VERTICES: usize = 256;
/// Indices per segment of the draw module's splitter (1024 rounded down to whole triangles).
pub const SEGMENT_INDICES: usize = 3 * CLUSTER_TRIANGLES;

/// The cone holding every face normal of a cluster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalCone {
    /// Unit axis.
    pub axis: DVec3,
    /// Half-angle in radians, below pi/2: the normals lie in an open hemisphere.
    pub half_angle: f64,
}

/// A run of a mesh's index buffer, with object-space bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct Cluster {
    /// Into the mesh's index buffer; a multiple of 3, inside one material group.
    pub first_index: u32,
    /// Its indices, a multiple of 3.
    pub index_count: u32,
    /// A sphere holding every vertex of the cluster.
    pub center: DVec3,
    /// The sphere's radius, object space.
    pub radius: f64,
    /// The largest signed distance of `center` in front of a triangle's plane:
    /// max over triangles of dot(n, center - p) with n its unit normal and p a corner. At
    /// most `radius`, and much less for a nearly flat patch: what the facing test adds to
    /// the normal cone for the spread of the positions.
    pub plane_offset: f64,
    /// None when some triangle's facing is not well defined (degenerate or nearly so) or the
    /// normals spread over a hemisphere: the cluster is then never culled for facing.
    pub cone: Option<NormalCone>,
    /// The smallest 2 * area / perimeter of its triangles: how far a triangle is from
    /// degenerate, which sizes the safety margin of the facing test.
    pub thickness: f64,
}

/// Triangles whose |cross| is below this fraction of the product of their two edges have no
/// reliable facing (an angle under ~0.006 degrees).
const SLIVER: f64 = 1e-4;

/// Reorders the triangles of each material group into clusters (see the module comment) and
/// returns the new mesh with its clusters in index-buffer order. The groups keep their
/// materials and order; their ranges grow by the padding triangles, if any.
///
/// Two phases, so that the largest arrays never coexist: the growth (sequential: each cluster
/// seeds from the border of the last) holds the input's index buffer and its adjacency and
/// records each cluster compactly (`Grown`, about 5 bytes per triangle); both are freed
/// before the output is written, on every core (`emit`).
pub fn cluster_mesh(mut mesh: Mesh) -> (Mesh, Vec<Cluster>) {
    let start = std::time::Instant::now();
    let grown = crate::trace::timed("cluster order: growth", || grow(&mesh));
    mesh.indices = Vec::new();
    let out = emit::emit(&mesh, &grown);
    crate::trace::trace_stage("cluster order", start);
    out
}

/// The clusters of every group in order.
fn grow(mesh: &Mesh) -> Grown {
    let clusters = mesh.indices.len() / SEGMENT_INDICES + mesh.groups.len();
    let mut grown = Grown {
        vertices: Vec::with_capacity(mesh.indices.len() / 4),
        corners: Vec::with_capacity(mesh.indices.len() / 3),
        ends: Vec::with_capacity(clusters),
    };
    let mut builder = Builder::new(mesh.positions.len());
    for group in &mesh.groups {
        let first = group.first_index as usize;
        let tris = &mesh.indices[first..first + group.index_count as usize];
        builder.clusters(tris, &mut |m| grown.push(m));
        if let Some(last) = grown.ends.last_mut() {
            last.last_in_group = true;
        }
    }
    grown
}

/// Every cluster the growth made, in order, in a few large arrays: freed whole once written
/// out (an allocation per cluster would stay in the heap after use, resident).
struct Grown {
    /// Each cluster's vertices (mesh vertex numbers, in first-use order), one after another.
    vertices: Vec<u32>,
    /// Each cluster's triangles in the order taken, each as the places of its corners among
    /// the cluster's vertices (corner order kept), one after another.
    corners: Vec<[u8; 3]>,
    ends: Vec<ClusterEnd>,
}

/// Where a cluster's vertices and corners end in `Grown`, and whether it is its material
/// group's last (not padded).
#[derive(Clone, Copy)]
struct ClusterEnd {
    vertices: usize,
    corners: usize,
    last_in_group: bool,
}

impl Grown {
    fn push(&mut self, members: &Members) {
        self.vertices.extend_from_slice(&members.vertices);
        self.corners.extend_from_slice(&members.corners);
        self.ends.push(ClusterEnd {
            vertices: self.vertices.len(),
            corners: self.corners.len(),
            last_in_group: false,
        });
    }

    /// Each cluster's vertices and corners, and whether it is its group's last.
    fn clusters(&self) -> impl Iterator<Item = (&[u32], &[[u8; 3]], bool)> {
        let mut start = (0, 0);
        self.ends.iter().map(move |end| {
            let cluster = (
                &self.vertices[start.0..end.vertices],
                &self.corners[start.1..end.corners],
                end.last_in_group,
            );
            start = (end.vertices, end.corners);
            cluster
        })
    }
}

/// The cluster growing: its vertices (mesh vertex numbers, in first-use order) and its
/// triangles in the order taken, each as the places of its corners in `vertices` (corner
/// order kept).
struct Members {
    vertices: Vec<u32>,
    corners: Vec<[u8; 3]>,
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
    /// Per mesh vertex: its place in the vertex run of the cluster that last took it.
    slot: Vec<u8>,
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

    /// The triangles at each vertex, in corner order (CSR: `starts`, `incident`).
    ///
    /// Counted into `starts[v + 1]`, which then becomes the start of v's list and, as each
    /// corner is placed, its cursor: once filled it is the start of v + 1's, so no second
    /// array of cursors is made. `incident` is backed by huge pages where the system gives
    /// them: first touching 4 KiB pages costs a third of the adjacency's time.
    fn adjacency(&mut self, tris: &[u32]) {
        self.adjacency_on(tris, pieces(tris.len() / 3));
    }

    /// `adjacency` on `threads` threads, each counting and then filling the lists of its own
    /// range of vertices: each scans every corner in order, so each list is in corner order,
    /// as one thread makes it.
    fn adjacency_on(&mut self, tris: &[u32], threads: usize) {
        let vertices = self.starts.len() - 1;
        let bounds: Vec<usize> = (0..=threads).map(|k| k * vertices / threads).collect();
        self.starts[0] = 0;
        // starts[v + 1] = the corners at v.
        each_vertex_range(
            &bounds,
            &mut self.starts[1..],
            |range, counts| (range, counts),
            |(range, counts)| {
                counts.fill(0);
                for &v in tris {
                    if range.contains(&(v as usize)) {
                        counts[v as usize - range.start] += 1;
                    }
                }
            },
        );
        // starts[v + 1] = the corners at vertices before v: where v's list starts.
        let mut before = 0;
        for count in &mut self.starts[1..] {
            (*count, before) = (before, before + *count);
        }
        if self.incident.capacity() < tris.len() {
            self.incident = Vec::with_capacity(tris.len());
            huge_pages(self.incident.spare_capacity_mut());
        }
        self.incident.clear();
        self.incident.resize(tris.len(), 0);
        // Each range's lists, a run of `incident`, filled by its own thread.
        let starts = &self.starts;
        let list_start = |v: usize| match v {
            v if v == vertices => tris.len(),
            v => starts[v + 1] as usize,
        };
        let mut runs = Vec::with_capacity(threads);
        let mut rest = &mut self.incident[..];
        for w in bounds.windows(2) {
            let (run, others) = rest.split_at_mut(list_start(w[1]) - list_start(w[0]));
            runs.push(run);
            rest = others;
        }
        let mut runs = runs.into_iter();
        each_vertex_range(
            &bounds,
            &mut self.starts[1..],
            |range, cursors| {
                let run = runs.next().expect("one run of lists per range");
                (range, cursors, run)
            },
            |(range, cursors, run)| {
                let first = cursors.first().map_or(0, |&c| c as usize);
                for (corner, &v) in tris.iter().enumerate() {
                    if range.contains(&(v as usize)) {
                        let cursor = &mut cursors[v as usize - range.start];
                        run[*cursor as usize - first] = (corner / 3) as u32;
                        *cursor += 1;
                    }
                }
            },
        );
    }

    /// Grows the clusters of one group's triangles, handing each to `out` in order.
    fn clusters(&mut self, tris: &[u32], out: &mut dyn FnMut(&Members)) {
        self.adjacency(tris);
        let count = tris.len() / 3;
        let mut assigned = vec![false; count];
        let mut scan = 0usize;
        let mut frontier: VecDeque<u32> = VecDeque::new();
        let mut complete: Vec<u32> = Vec::new();
        let mut members = Members {
            vertices: Vec::with_capacity(CLUSTER_VERTICES),
            corners: Vec::with_capacity(CLUSTER_TRIANGLES),
        };
        loop {
            let id = self.next_id;
            self.next_id += 1;
            // Seed: a border triangle of the previous cluster, else the next in file order.
            let seed = frontier
                .iter()
                .copied()
                .find(|&t| !assigned[t as usize])
                .or_else(|| unassigned(&assigned, &mut scan));
            let Some(seed) = seed else { break };
            frontier.clear();
            complete.clear();
            members.vertices.clear();
            members.corners.clear();
            let mut grow = Growth {
                tris,
                id,
                assigned: &mut assigned,
                members: &mut members,
                frontier: &mut frontier,
                complete: &mut complete,
            };
            grow.add(self, seed);
            while grow.members.corners.len() < CLUSTER_TRIANGLES {
                let t = match grow.next(self) {
                    Some(t) => t,
                    // A pocket with no room to grow: go on elsewhere rather than pad.
                    None => match unassigned(grow.assigned, &mut scan) {
                        Some(t) if grow.members.vertices.len() + 3 <= CLUSTER_VERTICES => t,
                        _ => break,
                    },
                };
                grow.add(self, t);
            }
            out(&members);
        }
    }
}

/// The first triangle from `scan` on that no cluster has taken, `scan` moved up to it.
fn unassigned(assigned: &[bool], scan: &mut usize) -> Option<u32> {
    while assigned.get(*scan) == Some(&true) {
        *scan += 1;
    }
    (*scan < assigned.len()).then_some(*scan as u32)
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
        let mut corners = [0u8; 3];
        for (k, corner) in corners.iter_mut().enumerate() {
            let v = self.tris[3 * t as usize + k];
            if b.mark[v as usize] == self.id {
                *corner = b.slot[v as usize];
                continue;
            }
            b.mark[v as usize] = self.id;
            // Below CLUSTER_VERTICES (256): `next` admits no triangle past it.
            let slot = self.members.vertices.len() as u8;
            b.slot[v as usize] = slot;
            *corner = slot;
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
        self.members.corners.push(corners);
    }
}

/// Splits `per_vertex` at `bounds` (vertex numbers, from 0 to its length) and runs `work` on
/// each range with its part, in parallel; `part` pairs each range, in order, with what its
/// work needs.
fn each_vertex_range<'a, P: Send>(
    bounds: &[usize],
    per_vertex: &'a mut [u32],
    mut part: impl FnMut(std::ops::Range<usize>, &'a mut [u32]) -> P,
    work: impl Fn(P) + Sync + Send,
) {
    let mut parts = Vec::with_capacity(bounds.len());
    let mut rest = per_vertex;
    for w in bounds.windows(2) {
        let (mine, others) = std::mem::take(&mut rest).split_at_mut(w[1] - w[0]);
        rest = others;
        parts.push(part(w[0]..w[1], mine));
    }
    parts.into_par_iter().for_each(work);
}

/// How many vertex-shader invocations the draw module's splitter spends on `indices` drawn
/// as one triangle list (segments of `SEGMENT_INDICES`, a 256-entry direct-mapped cache keyed
/// by index modulo 256, cleared per segment): a model of the driver, to compare orders.
pub fn draw_module_invocations(indices: &[u32]) -> usize {
    let mut shaded = 0;
    let mut cache = [u32::MAX; CLUSTER_VERTICES];
    for segment in indices.chunks(SEGMENT_INDICES) {
        cache.fill(u32::MAX);
        for &v in segment {
            let slot = &mut cache[v as usize % CLUSTER_VERTICES];
            if *slot != v {
                *slot = v;
                shaded += 1;
            }
        }
    }
    shaded
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::appearance::{Material, NormalSource};
    use crate::mesh::test_support::{digest, options};
    use crate::mesh::{RawMesh, finish_mesh, shapes};

    fn finished(raw: RawMesh, source: NormalSource) -> Mesh {
        finish_mesh(raw, options(source, 180.0)).unwrap()
    }

    fn sphere(stacks: u32, slices: u32) -> Mesh {
        finished(shapes::sphere(stacks, slices).unwrap(), NormalSource::File)
    }

    /// The cluster order is part of every batch-rendered picture: these meshes' output, bit
    /// for bit, as recorded from the order every image was checked against (digests made by
    /// this test's own inputs). Each property of the order has a test of its own below; this
    /// one says that none of its bits moved.
    #[test]
    fn the_cluster_order_is_the_recorded_one() {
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
        let got: Vec<String> = meshes
            .into_iter()
            .map(|mesh| digest(&cluster_mesh(mesh)))
            .collect();
        assert_eq!(got, RECORDED_CLUSTER_ORDERS);
    }

    const RECORDED_CLUSTER_ORDERS: [&str; 6] = [
        "f0550eb2a07ccd61",
        "2985a31890594b59",
        "86a4b6fec70c31be",
        "3ddf6a8b815407bd",
        "847243b0f9f057d3",
        "c8755e91b2d06e6a",
    ];

    /// The triangles as sets of (position, normal) corners in order, sorted: what is drawn.
    fn triangles(mesh: &Mesh) -> Vec<[[u32; 6]; 3]> {
        let key = |v: u32| {
            let p = mesh.positions[v as usize].map(f32::to_bits);
            let n = mesh.normals.as_ref().unwrap()[v as usize].map(f32::to_bits);
            [p[0], p[1], p[2], n[0], n[1], n[2]]
        };
        let mut out: Vec<_> = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| !(t[0] == t[1] && t[1] == t[2]))
            .map(|t| [key(t[0]), key(t[1]), key(t[2])])
            .collect();
        out.sort();
        out
    }

    #[test]
    fn the_adjacency_lists_each_vertex_triangles_in_corner_order() {
        let mesh = sphere(30, 50);
        let vertices = mesh.positions.len();
        // Each vertex's triangles, one corner at a time.
        let mut want = vec![Vec::new(); vertices];
        for (corner, &v) in mesh.indices.iter().enumerate() {
            want[v as usize].push((corner / 3) as u32);
        }
        for threads in [1, 2, 3, 7] {
            let mut b = Builder::new(vertices);
            b.adjacency_on(&mesh.indices, threads);
            let got: Vec<Vec<u32>> = (0..vertices)
                .map(|v| b.incident[b.starts[v] as usize..b.starts[v + 1] as usize].to_vec())
                .collect();
            assert_eq!(got, want, "{threads} threads");
            assert_eq!(b.starts[vertices] as usize, mesh.indices.len());
        }
        // No vertices, or more threads than vertices, some unused: empty ranges and lists.
        for (vertices, tris) in [(0, vec![]), (5, vec![0, 1, 2, 2, 1, 0])] {
            let mut b = Builder::new(vertices);
            b.adjacency_on(&tris, 7);
            assert_eq!(b.starts.len(), vertices + 1);
            assert_eq!(b.starts[vertices] as usize, tris.len());
            let lists: Vec<&[u32]> = (0..vertices)
                .map(|v| &b.incident[b.starts[v] as usize..b.starts[v + 1] as usize])
                .collect();
            if vertices == 5 {
                assert_eq!(lists, [&[0, 1][..], &[0, 1], &[0, 1], &[], &[]]);
            }
        }
    }

    #[test]
    fn clusters_keep_every_triangle_with_its_corner_order() {
        let mesh = sphere(40, 60);
        let (out, clusters) = cluster_mesh(mesh.clone());
        assert_eq!(triangles(&out), triangles(&mesh));
        // Clusters tile the index buffer, each a whole segment except the last.
        let mut next = 0;
        for (i, c) in clusters.iter().enumerate() {
            assert_eq!(c.first_index, next);
            if i + 1 < clusters.len() {
                assert_eq!(c.index_count as usize, SEGMENT_INDICES);
            }
            next += c.index_count;
        }
        assert_eq!(next as usize, out.indices.len());
    }

    #[test]
    fn each_cluster_uses_one_contiguous_run_of_at_most_256_vertices() {
        let (out, clusters) = cluster_mesh(sphere(40, 60));
        for c in &clusters {
            let range =
                &out.indices[c.first_index as usize..(c.first_index + c.index_count) as usize];
            let (lo, hi) = (range.iter().min().unwrap(), range.iter().max().unwrap());
            assert!(hi - lo < CLUSTER_VERTICES as u32, "{lo}..{hi}");
        }
    }

    #[test]
    fn clustered_order_shades_fewer_vertices_in_the_draw_module() {
        let mesh = sphere(200, 100);
        let (out, _) = cluster_mesh(mesh.clone());
        let before = draw_module_invocations(&mesh.indices);
        let after = draw_module_invocations(&out.indices);
        // Each cluster's vertices shaded once: at most 256 per 341 triangles.
        let triangles = mesh.triangle_count();
        assert!(after < before, "{after} >= {before}");
        assert!(
            (after as f64) < 0.75 * triangles as f64,
            "{after} invocations for {triangles} triangles"
        );
    }

    #[test]
    fn bounds_hold_every_vertex_and_every_normal() {
        let (out, clusters) = cluster_mesh(sphere(30, 40));
        for c in &clusters {
            let range =
                &out.indices[c.first_index as usize..(c.first_index + c.index_count) as usize];
            for &v in range {
                let p = DVec3::from_array(out.positions[v as usize].map(f64::from));
                assert!((p - c.center).length() <= c.radius + 1e-12);
            }
            if let Some(cone) = c.cone {
                for t in range.chunks_exact(3).filter(|t| t[0] != t[1]) {
                    let p = |v: u32| DVec3::from_array(out.positions[v as usize].map(f64::from));
                    let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).normalize();
                    assert!(n.dot(cone.axis) >= cone.half_angle.cos() - 1e-12);
                    // Every corner lies behind (or on) the plane offset from the centre.
                    for &v in t {
                        assert!(n.dot(c.center - p(v)) <= c.plane_offset + 1e-12);
                    }
                }
                assert!(
                    c.plane_offset < 0.5 * c.radius,
                    "{} {}",
                    c.plane_offset,
                    c.radius
                );
            }
        }
    }
}
