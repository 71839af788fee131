//! Angle-weighted vertex normals (Thürmer & Wüthrich 1998) over positions welded by value,
//! shared between faces within the crease angle.
use std::collections::HashMap;

use glam::DVec3;

use super::cap_tree::CapTree;
use super::{CREASE_TOLERANCE, FALLBACK_NORMAL, triangle_angles};
use crate::mesh::RawMesh;
use crate::mesh::weld::weld;

/// A weighted sum of unit normals shorter than this fraction of its total weight is left-over
/// rounding from faces that cancel (e.g. two sides of a zero-thickness sheet): no direction.
const CANCELLED: f64 = 1e-10;

/// Angle-weighted vertex normals (Thürmer & Wüthrich 1998) over positions welded by value.
pub(super) struct Smoother<'a> {
    faces: &'a [Option<DVec3>],
    /// Per triangle, its OBJ smoothing group, where the file has them: group 0 (`s off`)
    /// takes its face normal.
    groups: Option<&'a [u32]>,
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
    pub(super) fn new(raw: &'a RawMesh, faces: &'a [Option<DVec3>], crease_deg: f64) -> Self {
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
            groups: raw.smoothing_groups.as_deref(),
            corner_vertex,
            angles,
            sharing,
        }
    }

    /// The generated normal at corner `c` (3 * triangle + k). Where the faces give no
    /// direction, the corner's own face normal, else the fallback.
    pub(super) fn corner(&self, c: usize) -> DVec3 {
        let own = self.faces[c / 3];
        if let (Some(groups), Some(face)) = (self.groups, own)
            && groups[c / 3] == 0
        {
            return face;
        }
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
    pub(super) fn around(&self, t: usize) -> DVec3 {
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

/// The interior angle at each corner (0 for degenerate triangles).
pub(super) fn corner_angles(raw: &RawMesh, faces: &[Option<DVec3>]) -> Vec<f64> {
    let mut angles = Vec::with_capacity(3 * faces.len());
    for (&tri, face) in raw.triangles.iter().zip(faces) {
        let tri_angles = triangle_angles(raw, tri);
        angles.extend(tri_angles.map(|angle| if face.is_some() { angle } else { 0.0 }));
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
pub(super) struct Sum {
    pub(super) vector: DVec3,
    pub(super) weight: f64,
}

impl Sum {
    pub(super) fn add(&mut self, normal: DVec3, weight: f64) {
        self.vector += weight * normal;
        self.weight += weight;
    }

    pub(super) fn direction(self) -> Option<DVec3> {
        if self.vector.length() <= CANCELLED * self.weight {
            return None;
        }
        self.vector.try_normalize()
    }
}
