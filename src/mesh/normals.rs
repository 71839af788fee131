//! Normal generation and the final indexed mesh.
//!
//! All normal arithmetic is in f64 on the f32 input; only the final unit normals are rounded to
//! f32. Positions are welded by value (bit-equal f32, with -0.0 = 0.0), so meshes whose faces do
//! not share vertex indices (UV seams, OBJ exports with per-face vertices) still shade smoothly.
use std::collections::HashMap;

use glam::{DVec3, Vec3};

use super::{MaterialGroup, Mesh, MeshError, NormalOptions};
use crate::scene::{Material, NormalSource};

/// Triangles as loaded or generated, before normals are chosen and vertices are indexed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    /// Object-space positions.
    pub positions: Vec<[f32; 3]>,
    /// Counter-clockwise triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// The file's (or shape's exact) normal at each corner, 3 per triangle, in triangle order;
    /// a corner the file gives no normal for holds `[f32::NAN; 3]`. None: no normals at all.
    pub corner_normals: Option<Vec<[f32; 3]>>,
    /// Per triangle, an index into `materials`.
    pub triangle_materials: Vec<u32>,
    /// At least one.
    pub materials: Vec<Material>,
}

/// The normal of last resort, where no face gives a direction (every face degenerate).
const FALLBACK_NORMAL: DVec3 = DVec3::Z;

/// Faces exactly at the crease angle still count as within it, despite rounding in the dot.
const CREASE_TOLERANCE: f64 = 1e-9;

/// A weighted sum of unit normals shorter than this fraction of its total weight is left-over
/// rounding from faces that cancel (e.g. two sides of a zero-thickness sheet): no direction.
const CANCELLED: f64 = 1e-10;

/// Chooses each corner's normal (see `NormalSource`), groups the triangles by material and
/// indexes the vertices: one output vertex per distinct (position, normal) pair.
///
/// The order of the corners within each triangle is kept, so the last one stays the vertex
/// whose colour flat shading shows.
pub fn finish_mesh(raw: RawMesh, normals: Option<NormalOptions>) -> Result<Mesh, MeshError> {
    check_raw(&raw)?;
    let order = triangles_by_material(&raw.triangle_materials);
    let groups = material_groups(&raw, &order);
    let Some(options) = normals else {
        // Ambient only: the raw positions and triangles, nothing to weld or compute.
        let indices = order.iter().flat_map(|&t| raw.triangles[t]).collect();
        return Ok(Mesh {
            positions: raw.positions,
            normals: None,
            indices,
            groups,
        });
    };
    let mut raw = raw;
    let corners = corner_normals(&mut raw, options);
    let mut mesh = index_vertices(&raw, &order, &corners);
    mesh.groups = groups;
    Ok(mesh)
}

/// The raw mesh must be consistent, and its index buffer must fit 32-bit indices.
fn check_raw(raw: &RawMesh) -> Result<(), MeshError> {
    let fail = |message: String| {
        Err(MeshError::Shape {
            what: "mesh".to_string(),
            message,
        })
    };
    let triangles = raw.triangles.len();
    if triangles.saturating_mul(3) > u32::MAX as usize {
        return fail(format!(
            "{triangles} triangles need more indices than a 32-bit index buffer holds"
        ));
    }
    if raw.materials.is_empty() {
        return fail("no materials".to_string());
    }
    if raw.triangle_materials.len() != triangles {
        return fail(format!(
            "{} triangle materials for {triangles} triangles",
            raw.triangle_materials.len()
        ));
    }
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
        .find(|&&v| v as usize >= raw.positions.len())
    {
        return fail(format!(
            "vertex {v} out of range ({} positions)",
            raw.positions.len()
        ));
    }
    match &raw.corner_normals {
        Some(n) if n.len() != 3 * triangles => fail(format!(
            "{} corner normals for {triangles} triangles",
            n.len()
        )),
        _ => Ok(()),
    }
}

/// Triangle numbers, stably sorted by material.
fn triangles_by_material(triangle_materials: &[u32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..triangle_materials.len()).collect();
    order.sort_by_key(|&t| triangle_materials[t]);
    order
}

/// One group per run of a material in `order` (materials without triangles get none).
fn material_groups(raw: &RawMesh, order: &[usize]) -> Vec<MaterialGroup> {
    let material = |t: usize| raw.triangle_materials[t];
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

/// The unit normal at every corner, 3 per triangle in the raw triangle order. Takes the
/// file's corner normals out of `raw` when it uses them all (normalised in place: a large
/// mesh's corner normals are its largest array).
fn corner_normals(raw: &mut RawMesh, options: NormalOptions) -> Vec<[f32; 3]> {
    // Large files usually give every normal: then no face normal and no f64 copy is needed.
    if options.source == NormalSource::File
        && let Some(given) = all_file_normals(raw)
    {
        return given;
    }
    let raw = &*raw;
    let faces = face_normals(raw);
    let crease = options.crease_angle_deg;
    let normals: Vec<DVec3> = match options.source {
        NormalSource::Face => face_corners(raw, &faces),
        NormalSource::Vertex => {
            let smoother = Smoother::new(raw, &faces, crease);
            (0..3 * faces.len()).map(|c| smoother.corner(c)).collect()
        }
        NormalSource::File => file_corners(raw, &faces, crease),
    };
    normals.iter().map(|n| n.as_vec3().to_array()).collect()
}

/// The file's normals normalized, taken out of `raw`, when every corner has a usable one
/// (finite, not zero: what `try_normalize` takes): what `file_corners` gives then, without
/// its intermediate copies.
fn all_file_normals(raw: &mut RawMesh) -> Option<Vec<[f32; 3]>> {
    let usable = |n: &[f32; 3]| n.iter().all(|c| c.is_finite()) && n.iter().any(|&c| c != 0.0);
    if !raw.corner_normals.as_ref()?.iter().all(usable) {
        return None;
    }
    let mut normals = raw.corner_normals.take()?;
    for n in &mut normals {
        // try_normalize's own arithmetic (self * length_recip), which cannot fail here.
        let v = Vec3::from_array(*n).as_dvec3();
        *n = (v * v.length_recip()).as_vec3().to_array();
    }
    Some(normals)
}

/// normalize(cross(p1 - p0, p2 - p0)) per triangle; None for a degenerate one (zero area or
/// non-finite).
fn face_normals(raw: &RawMesh) -> Vec<Option<DVec3>> {
    raw.triangles
        .iter()
        .map(|&tri| {
            let [a, b, c] = corners(raw, tri);
            (b - a).cross(c - a).try_normalize()
        })
        .collect()
}

fn corners(raw: &RawMesh, tri: [u32; 3]) -> [DVec3; 3] {
    tri.map(|v| Vec3::from_array(raw.positions[v as usize]).as_dvec3())
}

/// Every corner takes its triangle's normal. A degenerate triangle has none of its own, so it
/// takes the smooth normal of the faces around its corners.
fn face_corners(raw: &RawMesh, faces: &[Option<DVec3>]) -> Vec<DVec3> {
    let smoother = faces
        .iter()
        .any(Option::is_none)
        .then(|| Smoother::new(raw, faces, 180.0));
    let mut out = Vec::with_capacity(3 * faces.len());
    for (t, face) in faces.iter().enumerate() {
        let n = face.unwrap_or_else(|| smoother.as_ref().map_or(FALLBACK_NORMAL, |s| s.around(t)));
        out.extend([n; 3]);
    }
    out
}

/// The mesh's own normals, normalized; generated ones where a corner has none usable.
fn file_corners(raw: &RawMesh, faces: &[Option<DVec3>], crease: f64) -> Vec<DVec3> {
    let given: Vec<Option<DVec3>> = match &raw.corner_normals {
        Some(normals) => normals
            .iter()
            .map(|&n| Vec3::from_array(n).as_dvec3().try_normalize())
            .collect(),
        None => vec![None; 3 * faces.len()],
    };
    // Most files give every normal: only build the smoother when some corner needs it.
    let smoother = given
        .iter()
        .any(Option::is_none)
        .then(|| Smoother::new(raw, faces, crease));
    let generated = |c| smoother.as_ref().map_or(FALLBACK_NORMAL, |s| s.corner(c));
    given
        .iter()
        .enumerate()
        .map(|(c, n)| n.unwrap_or_else(|| generated(c)))
        .collect()
}

/// Angle-weighted vertex normals (Thürmer & Wüthrich 1998) over positions welded by value.
struct Smoother<'a> {
    faces: &'a [Option<DVec3>],
    /// The welded position of each corner (3 per triangle).
    corner_vertex: Vec<u32>,
    /// The interior angle of each corner; 0 on degenerate triangles, which contribute nothing.
    angles: Vec<f64>,
    sharing: Sharing,
}

enum Sharing {
    /// Crease >= 180: per welded position, the sum over all its faces.
    All(Vec<Sum>),
    /// Per corner, the sum over the faces within the crease angle of the corner's own face.
    /// `totals` holds the sum over all faces per welded position (for degenerate corners);
    /// `trees` the positions shared by more than `CapTree::MIN_FACES` faces.
    Crease {
        min_dot: f64,
        incident: Incidence,
        totals: Vec<Sum>,
        trees: HashMap<u32, CapTree>,
    },
}

impl<'a> Smoother<'a> {
    fn new(raw: &RawMesh, faces: &'a [Option<DVec3>], crease_deg: f64) -> Self {
        let (corner_vertex, welded) = weld(raw);
        let angles = corner_angles(raw, faces);
        let mut sums = vec![Sum::default(); welded];
        for (c, &v) in corner_vertex.iter().enumerate() {
            if let Some(n) = faces[c / 3] {
                sums[v as usize].add(n, angles[c]);
            }
        }
        let sharing = if crease_deg >= 180.0 {
            Sharing::All(sums)
        } else {
            let incident = Incidence::new(&corner_vertex, welded, faces);
            // Comparing each corner with every face at its position is quadratic in the
            // faces there: a fan of 20,000 triangles took 44 s. Crowded positions get a tree.
            let trees = (0..welded as u32)
                .filter(|&v| incident.at(v).len() > CapTree::MIN_FACES)
                .map(|v| {
                    let items = incident.at(v).iter().map(|&c| {
                        let c = c as usize;
                        (
                            faces[c / 3].expect("incidence lists only proper faces"),
                            angles[c],
                        )
                    });
                    (v, CapTree::new(items.collect()))
                })
                .collect();
            Sharing::Crease {
                min_dot: crease_deg.to_radians().cos() - CREASE_TOLERANCE,
                incident,
                totals: sums,
                trees,
            }
        };
        Smoother {
            faces,
            corner_vertex,
            angles,
            sharing,
        }
    }

    /// The generated normal at corner `c` (3 * triangle + k). Where the faces give no
    /// direction, the corner's own face normal, else the fallback.
    fn corner(&self, c: usize) -> DVec3 {
        let own = self.faces[c / 3];
        let v = self.corner_vertex[c];
        let sum = match (&self.sharing, own) {
            (
                Sharing::Crease {
                    min_dot,
                    incident,
                    trees,
                    ..
                },
                Some(o),
            ) => match trees.get(&v) {
                Some(tree) => tree.within(o, *min_dot),
                None => self.sum_at(v, incident, |n| o.dot(n) >= *min_dot),
            },
            // A degenerate triangle has no normal to compare against: it takes all faces.
            _ => self.all_at(v),
        };
        sum.direction().or(own).unwrap_or(FALLBACK_NORMAL)
    }

    /// A direction for degenerate triangle `t`: the faces around all three of its corners.
    fn around(&self, t: usize) -> DVec3 {
        let mut sum = Sum::default();
        for c in 3 * t..3 * t + 3 {
            let at_v = self.all_at(self.corner_vertex[c]);
            sum.vector += at_v.vector;
            sum.weight += at_v.weight;
        }
        sum.direction().unwrap_or(FALLBACK_NORMAL)
    }

    /// The weighted sum over all the faces at welded position `v`.
    fn all_at(&self, v: u32) -> Sum {
        match &self.sharing {
            Sharing::All(sums) | Sharing::Crease { totals: sums, .. } => sums[v as usize],
        }
    }

    /// The weighted sum over the faces at welded position `v` whose normal passes `keep`.
    fn sum_at(&self, v: u32, incident: &Incidence, keep: impl Fn(DVec3) -> bool) -> Sum {
        let mut sum = Sum::default();
        for &c in incident.at(v) {
            let n = self.faces[c as usize / 3].expect("incidence lists only proper faces");
            if keep(n) {
                sum.add(n, self.angles[c as usize]);
            }
        }
        sum
    }
}

/// The unit normals of the faces at one crowded position, with their weights, in a tree of
/// nested cones, so that "the weighted sum of the normals within the crease angle of o"
/// visits whole subtrees instead of every face: O(log n) cones for a fan, not n faces.
///
/// The faces it sums are exactly those the one-by-one test `o.dot(n) >= min_dot` takes: a
/// cone is taken or left whole only when its bounds clear `min_dot` by `SLACK`, far more than
/// the rounding in the bounds; nearer than that, its faces are tested one by one. Only the
/// order of the additions differs.
struct CapTree {
    /// The faces, reordered so that each node's are contiguous.
    items: Vec<(DVec3, f64)>,
    /// nodes[0] is the root.
    nodes: Vec<CapNode>,
}

struct CapNode {
    /// items[start..end].
    start: usize,
    end: usize,
    /// The indices of the two halves; None for a leaf.
    children: Option<(usize, usize)>,
    /// The cone's axis (unit) and the cosine and sine of its half-angle: every normal below
    /// is within that angle of the axis.
    axis: DVec3,
    cos_radius: f64,
    sin_radius: f64,
    sum: Sum,
}

impl CapTree {
    /// Positions shared by at most this many faces are summed one by one (every ordinary
    /// mesh: even a UV sphere's poles of 64 slices), as before the tree existed.
    const MIN_FACES: usize = 64;
    const LEAF: usize = 8;
    /// In dot-product units; the bounds' rounding is below 1e-14.
    const SLACK: f64 = 1e-9;

    fn new(items: Vec<(DVec3, f64)>) -> Self {
        let mut tree = CapTree {
            items,
            nodes: Vec::new(),
        };
        let n = tree.items.len();
        tree.build(0, n);
        tree
    }

    /// Builds the node for items[start..end] (and below); returns its index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let items = &mut self.items[start..end];
        let mut sum = Sum::default();
        let mut mean = DVec3::ZERO;
        let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
        for &(n, w) in items.iter() {
            sum.add(n, w);
            mean += n;
            lo = lo.min(n);
            hi = hi.max(n);
        }
        let axis = mean.try_normalize().unwrap_or(items[0].0);
        // The angle from atan2, accurate even when tiny (a cosine near 1 is not); padded
        // for the rounding of the unit vectors.
        let radius = items
            .iter()
            .map(|&(n, _)| angle_between(axis, n))
            .fold(0.0, f64::max);
        let radius = (radius + 1e-12).min(std::f64::consts::PI);
        let index = self.nodes.len();
        self.nodes.push(CapNode {
            start,
            end,
            children: None,
            axis,
            cos_radius: radius.cos(),
            sin_radius: radius.sin(),
            sum,
        });
        if end - start > Self::LEAF {
            // Split at the median along the widest coordinate.
            let extent = hi - lo;
            let k = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = items.len() / 2;
            items.select_nth_unstable_by(mid, |a, b| a.0[k].total_cmp(&b.0[k]));
            let left = self.build(start, start + mid);
            let right = self.build(start + mid, end);
            self.nodes[index].children = Some((left, right));
        }
        index
    }

    /// The weighted sum of the normals n with `o.dot(n) >= min_dot`.
    fn within(&self, o: DVec3, min_dot: f64) -> Sum {
        let mut sum = Sum::default();
        let mut stack = vec![0];
        while let Some(i) = stack.pop() {
            let node = &self.nodes[i];
            // With alpha the angle from o to the axis and r the cone's half-angle, the dots
            // below lie in [cos(min(alpha + r, pi)), cos(max(alpha - r, 0))].
            let (cos_a, sin_a) = (o.dot(node.axis), o.cross(node.axis).length());
            let (cos_r, sin_r) = (node.cos_radius, node.sin_radius);
            let lowest = if cos_a <= -cos_r {
                -1.0 // alpha + r >= pi
            } else {
                cos_a * cos_r - sin_a * sin_r
            };
            let highest = if cos_a >= cos_r {
                1.0 // alpha <= r
            } else {
                cos_a * cos_r + sin_a * sin_r
            };
            if lowest >= min_dot + Self::SLACK {
                sum.vector += node.sum.vector;
                sum.weight += node.sum.weight;
            } else if highest < min_dot - Self::SLACK {
                // No normal here is within the angle.
            } else if let Some((left, right)) = node.children {
                stack.push(right);
                stack.push(left);
            } else {
                for &(n, w) in &self.items[node.start..node.end] {
                    if o.dot(n) >= min_dot {
                        sum.add(n, w);
                    }
                }
            }
        }
        sum
    }
}

/// The angle between two unit vectors, accurate near 0 and 180 degrees (unlike acos).
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Welds positions by value: the welded vertex of each corner, and how many there are.
fn weld(raw: &RawMesh) -> (Vec<u32>, usize) {
    let mut ids: HashMap<[u32; 3], u32, FastHash> =
        HashMap::with_capacity_and_hasher(raw.positions.len(), FastHash::default());
    let position_ids: Vec<u32> = raw
        .positions
        .iter()
        .map(|&p| {
            let next = ids.len() as u32;
            *ids.entry(bits(p)).or_insert(next)
        })
        .collect();
    let corner_vertex = raw
        .triangles
        .iter()
        .flatten()
        .map(|&v| position_ids[v as usize])
        .collect();
    (corner_vertex, ids.len())
}

/// The interior angle at each corner (0 for degenerate triangles).
fn corner_angles(raw: &RawMesh, faces: &[Option<DVec3>]) -> Vec<f64> {
    let mut angles = Vec::with_capacity(3 * faces.len());
    for (&tri, face) in raw.triangles.iter().zip(faces) {
        let p = corners(raw, tri);
        for k in 0..3 {
            let (e1, e2) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            // atan2 stays accurate for angles near 0 and 180 degrees, unlike acos of the dot.
            let angle = e1.cross(e2).length().atan2(e1.dot(e2));
            angles.push(if face.is_some() { angle } else { 0.0 });
        }
    }
    angles
}

/// For each welded position, the corners of proper (non-degenerate) triangles there, in CSR
/// form: `corners[starts[v]..starts[v + 1]]`.
struct Incidence {
    starts: Vec<u32>,
    corners: Vec<u32>,
}

impl Incidence {
    fn new(corner_vertex: &[u32], welded: usize, faces: &[Option<DVec3>]) -> Self {
        let proper = |c: usize| faces[c / 3].is_some();
        let mut starts = vec![0u32; welded + 1];
        for (c, &v) in corner_vertex.iter().enumerate() {
            if proper(c) {
                starts[v as usize + 1] += 1;
            }
        }
        for v in 0..welded {
            starts[v + 1] += starts[v];
        }
        let mut next = starts.clone();
        let mut corners = vec![0u32; starts[welded] as usize];
        for (c, &v) in corner_vertex.iter().enumerate() {
            if proper(c) {
                let slot = &mut next[v as usize];
                corners[*slot as usize] = c as u32;
                *slot += 1;
            }
        }
        Incidence { starts, corners }
    }

    fn at(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.corners[self.starts[v] as usize..self.starts[v + 1] as usize]
    }
}

/// A weighted sum of unit face normals.
#[derive(Clone, Copy, Debug, Default)]
struct Sum {
    vector: DVec3,
    weight: f64,
}

impl Sum {
    fn add(&mut self, normal: DVec3, weight: f64) {
        self.vector += weight * normal;
        self.weight += weight;
    }

    fn direction(self) -> Option<DVec3> {
        if self.vector.length() <= CANCELLED * self.weight {
            return None;
        }
        self.vector.try_normalize()
    }
}

/// Emits one output vertex per distinct (position, normal), in first-use order, and the index
/// buffer in `order`.
fn index_vertices(raw: &RawMesh, order: &[usize], corners: &[[f32; 3]]) -> Mesh {
    let capacity = raw.positions.len();
    let mut ids: HashMap<([u32; 3], [u32; 3]), u32, FastHash> =
        HashMap::with_capacity_and_hasher(capacity, FastHash::default());
    let mut positions = Vec::with_capacity(capacity);
    let mut normals = Vec::with_capacity(capacity);
    let mut indices = Vec::with_capacity(3 * order.len());
    // Per raw position, the normal it last had and that pair's vertex: in a smooth mesh most
    // corners repeat it, and this skips the map (the same id: it came from the map).
    let mut last: Vec<([u32; 3], u32)> = vec![([u32::MAX; 3], u32::MAX); raw.positions.len()];
    for &t in order {
        for (k, &v) in raw.triangles[t].iter().enumerate() {
            let (p, n) = (raw.positions[v as usize], corners[3 * t + k]);
            let key = bits(n);
            let seen = &mut last[v as usize];
            let id = if seen.1 != u32::MAX && seen.0 == key {
                seen.1
            } else {
                let id = *ids.entry((bits(p), key)).or_insert_with(|| {
                    positions.push(p);
                    normals.push(n);
                    positions.len() as u32 - 1
                });
                *seen = (key, id);
                id
            };
            indices.push(id);
        }
    }
    Mesh {
        positions,
        normals: Some(normals),
        indices,
        groups: Vec::new(),
    }
}

/// A multiply-rotate hash (as rustc's FxHash) for the vertex maps: keys are bit patterns of
/// the mesh's own floats, not input an attacker picks to collide, and SipHash took a fifth
/// of a large mesh's load time. The maps' output order does not depend on the hasher.
type FastHash = std::hash::BuildHasherDefault<MultiplyRotate>;

#[derive(Default)]
struct MultiplyRotate(u64);

impl std::hash::Hasher for MultiplyRotate {
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.write_u64(u64::from_le_bytes(c.try_into().expect("8 bytes")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut last = [0u8; 8];
            last[..rest.len()].copy_from_slice(rest);
            self.write_u64(u64::from_le_bytes(last));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_u32(&mut self, v: u32) {
        self.write_u64(v as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// A hashable key for a vector: its bit pattern, with -0.0 the same as 0.0.
fn bits(v: [f32; 3]) -> [u32; 3] {
    v.map(|x| if x == 0.0 { 0 } else { x.to_bits() })
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_PI_3, FRAC_PI_4};

    use super::*;
    use crate::mesh::shapes;

    fn options(source: NormalSource, crease_angle_deg: f64) -> Option<NormalOptions> {
        Some(NormalOptions {
            source,
            crease_angle_deg,
        })
    }

    fn vertex(crease: f64) -> Option<NormalOptions> {
        options(NormalSource::Vertex, crease)
    }

    /// A single-material mesh.
    fn raw(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> RawMesh {
        RawMesh {
            positions: positions.to_vec(),
            triangles: triangles.to_vec(),
            corner_normals: None,
            triangle_materials: vec![0; triangles.len()],
            materials: vec![Material::default()],
        }
    }

    fn unit(x: f64, y: f64, z: f64) -> [f32; 3] {
        DVec3::new(x, y, z).normalize().as_vec3().to_array()
    }

    fn assert_close(got: [f32; 3], want: [f32; 3]) {
        let d = Vec3::from_array(got) - Vec3::from_array(want);
        assert!(d.length() < 1e-6, "got {got:?}, want {want:?}");
    }

    /// The normal of the output corner `k` of triangle `t`.
    fn normal_at(mesh: &Mesh, t: usize, k: usize) -> [f32; 3] {
        mesh.normals.as_ref().unwrap()[mesh.indices[3 * t + k] as usize]
    }

    /// The invariants every mesh with normals has: finite unit normals, one per position,
    /// every index in range, the groups covering the index buffer.
    fn assert_well_formed(mesh: &Mesh) {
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
    fn assert_same_triangles(raw: &RawMesh, mesh: &Mesh, order: &[usize]) {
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

    fn all_modes() -> Vec<Option<NormalOptions>> {
        let mut all = Vec::new();
        for source in [NormalSource::Face, NormalSource::Vertex, NormalSource::File] {
            for crease in [0.0, 60.0, 180.0] {
                all.push(options(source, crease));
            }
        }
        all
    }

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
        for raw in [bad_index, bad_material, no_materials, short_normals] {
            let err = finish_mesh(raw, vertex(180.0)).unwrap_err();
            assert!(matches!(err, MeshError::Shape { .. }), "{err}");
        }
    }

    /// About 1M triangles; run with `cargo test --release -- --ignored`.
    #[test]
    #[ignore]
    fn a_million_triangles_is_fast() {
        let n = 708u32;
        let mut positions = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
                positions.push([x, (x * 9.0).sin() * (z * 7.0).cos() * 0.1, z]);
            }
        }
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

    /// A deterministic generator for the tree tests (SplitMix64).
    fn unit_random(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The sum `CapTree::within` stands for, one face at a time.
    fn brute_within(items: &[(DVec3, f64)], o: DVec3, min_dot: f64) -> Sum {
        let mut sum = Sum::default();
        for &(n, w) in items {
            if o.dot(n) >= min_dot {
                sum.add(n, w);
            }
        }
        sum
    }

    #[test]
    fn the_cap_tree_sums_the_same_faces_as_one_by_one() {
        let mut state = 7;
        let mut rnd = || unit_random(&mut state);
        // Normals spread over the sphere, clustered in a cone, repeated exactly, opposite,
        // and on a circle (a fan), each with a distinct weight, so that a face taken or left
        // wrongly changes the summed weight by at least 0.1.
        let mut sets: Vec<Vec<DVec3>> = Vec::new();
        let sphere = |r: &mut dyn FnMut() -> f64| {
            let z = 2.0 * r() - 1.0;
            let a = std::f64::consts::TAU * r();
            let s = (1.0 - z * z).sqrt();
            DVec3::new(s * a.cos(), s * a.sin(), z)
        };
        sets.push((0..500).map(|_| sphere(&mut rnd)).collect());
        sets.push(
            (0..300)
                .map(|_| (DVec3::Z + 0.05 * sphere(&mut rnd)).normalize())
                .collect(),
        );
        sets.push(vec![DVec3::X; 200]);
        sets.push(
            (0..200)
                .map(|i| if i % 2 == 0 { DVec3::Y } else { -DVec3::Y })
                .collect(),
        );
        sets.push(
            (0..400)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 400.0;
                    DVec3::new(a.cos(), a.sin(), 1.0).normalize()
                })
                .collect(),
        );
        for normals in sets {
            let items: Vec<(DVec3, f64)> = normals.iter().map(|&n| (n, 0.1 + rnd())).collect();
            let tree = CapTree::new(items.clone());
            for crease in [0.0, 1e-6, 0.5, 10.0, 30.0, 60.0, 89.0, 90.0, 135.0, 179.9] {
                let min_dot = f64::cos(crease * std::f64::consts::PI / 180.0) - CREASE_TOLERANCE;
                // Queries from the faces' own normals (as the smoother asks) and elsewhere.
                let queries = normals
                    .iter()
                    .copied()
                    .step_by(7)
                    .chain([DVec3::Z, -DVec3::X]);
                for o in queries {
                    let (got, want) = (tree.within(o, min_dot), brute_within(&items, o, min_dot));
                    assert!(
                        (got.weight - want.weight).abs() < 1e-9,
                        "crease {crease}: weight {} vs {}",
                        got.weight,
                        want.weight
                    );
                    assert!((got.vector - want.vector).length() < 1e-9 * (1.0 + want.weight));
                }
            }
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
}
