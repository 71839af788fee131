//! The sweep of a scene with meshes: a level-of-detail ladder of each mesh (1/64, 1/16, 1/4,
//! 1/2 of its triangles and the full mesh; `reference::lod`), against the full-resolution
//! scene shaded per fragment by the f64 pipeline. A mesh has no exact surface, so this
//! reference is the best picture of the model there is; each run's error against it splits
//! into its shading (the run against the same level's geometry shaded per fragment in f64)
//! and its geometry (that per-fragment picture against the reference: what the ladder
//! removed). Spheres and planes beside a mesh keep the scene's own tessellation.

use gouraud::mesh::{self, Mesh, RawMesh};
use gouraud::reference::{self, Reference, lod};
use gouraud::render::{self, PreparedScene, RgbImage};
use gouraud::scene::{Geometry, Scene};

use super::{
    Against, Bench, MODES, MadeReference, ReferenceKind, Run, RunImages, RunSpec, Sweep, measured,
    timing::render_timed,
};
use crate::Failure;

const FRAGMENT: usize = 2;

/// One rung of the ladder.
struct Level {
    label: String,
    /// Per scene object: its simplified mesh, or None for the object as prepared (the full
    /// mesh, or a shape).
    raws: Vec<Option<RawMesh>>,
}

pub struct Ladder {
    /// One prepared scene per mode (MODES' order), whose meshes are swapped per level.
    prepared: Vec<PreparedScene>,
    /// Which level each prepared scene holds now.
    holds: Vec<usize>,
    /// Per mode, per object: the mesh as prepared (full resolution).
    full: Vec<Vec<Mesh>>,
    levels: Vec<Level>,
    notes: Vec<String>,
    /// The reference and its 8-bit picture.
    reference: Option<(Reference, RgbImage)>,
    /// The current level's geometry shaded per fragment in f64.
    level_fragment: Option<(usize, Reference, RgbImage)>,
}

impl Ladder {
    pub fn new(scene: &Scene) -> Result<Ladder, Failure> {
        let mut prepared = Vec::new();
        for (mode, _) in MODES {
            let mut s = scene.clone();
            s.shading.mode = mode;
            prepared.push(render::prepare(&s)?);
        }
        let full: Vec<Vec<Mesh>> = prepared
            .iter()
            .map(|p| p.objects.iter().map(|o| o.mesh.clone()).collect())
            .collect();
        // The meshes as loaded, with the scene's material overrides, before normals.
        let mut raws: Vec<Option<(String, RawMesh)>> = Vec::new();
        for (index, object) in scene.objects.iter().enumerate() {
            raws.push(match &object.geometry {
                Geometry::Mesh(path) => Some((path.display().to_string(), {
                    let mut raw = mesh::load_raw(&object.geometry, &object.material)?;
                    // Every vertex given a colour, as `render::prepare` gives them.
                    render::vertex_colors::object_colors(object, &mut raw);
                    raw
                })),
                Geometry::Cube => Some((
                    format!("object[{index}] (cube)"),
                    mesh::load_raw(&object.geometry, &object.material)?,
                )),
                _ => None,
            });
        }
        // The whole ladder even with --quick: on lavapipe it costs little next to the
        // smaller picture's saving (docs/performance.md).
        let (levels, notes) = build_levels(&raws);
        Ok(Ladder {
            holds: vec![usize::MAX; MODES.len()],
            prepared,
            full,
            levels,
            notes,
            reference: None,
            level_fragment: None,
        })
    }

    /// Puts level `level`'s meshes into the scene of mode `mode`.
    fn hold(&mut self, mode: usize, level: usize) -> Result<(), Failure> {
        if self.holds[mode] == level {
            return Ok(());
        }
        let prepared = &mut self.prepared[mode];
        let normals = prepared.plan.normals;
        for (j, object) in prepared.objects.iter_mut().enumerate() {
            object.mesh = match &self.levels[level].raws[object.index] {
                Some(raw) => {
                    let mut raw = raw.clone();
                    if !object.colors.any() {
                        raw.vertex_colors = None;
                    }
                    mesh::finish_mesh(raw, normals)?
                }
                None => self.full[mode][j].clone(),
            };
        }
        self.holds[mode] = level;
        Ok(())
    }
}

impl Sweep for Ladder {
    fn levels(&self) -> usize {
        self.levels.len()
    }

    /// Shades the full scene per fragment in f64.
    fn reference(&mut self, bench: &Bench) -> MadeReference {
        // The fragment scene holds the full meshes until a level is set.
        let reference = reference::render_f64(&self.prepared[FRAGMENT], bench.raster);
        let rgb = reference.to_rgb8();
        self.reference = Some((reference, rgb.clone()));
        let kind = ReferenceKind::FullMeshPerFragment;
        (rgb, kind, None, self.notes.clone())
    }

    fn run(&mut self, spec: RunSpec, bench: &Bench) -> Result<(Run, RunImages), Failure> {
        let (reference, _) = self.reference.as_ref().expect("prepare_reference first");
        let full_level = self.levels[spec.level].raws.iter().all(Option::is_none);
        if self.level_fragment.as_ref().map(|l| l.0) != Some(spec.level) {
            let picture = if full_level {
                reference.clone()
            } else {
                self.hold(FRAGMENT, spec.level)?;
                reference::render_f64(&self.prepared[FRAGMENT], bench.raster)
            };
            let rgb = picture.to_rgb8();
            self.level_fragment = Some((spec.level, picture, rgb));
        }
        self.hold(spec.mode, spec.level)?;
        let (reference, reference_rgb) = self.reference.as_ref().expect("prepare_reference first");
        let (_, level_fragment, level_rgb) = self.level_fragment.as_ref().expect("set above");
        let prepared = &self.prepared[spec.mode];
        let (image, times) = render_timed(bench, prepared)?;
        let same_mode = if spec.mode == FRAGMENT {
            level_rgb.clone()
        } else {
            reference::render_f64(prepared, bench.raster).to_rgb8()
        };
        let against = Against {
            reference: reference_rgb,
            peak: None,
            f64_image: &same_mode,
            coverage: [&reference.covered, &level_fragment.covered],
        };
        let label = self.levels[spec.level].label.clone();
        let shading = reference::compare(&image, level_rgb, None);
        let (mut run, images) = measured(spec, bench, prepared, label, image, times, against);
        run.shading = Some(shading);
        run.geometry = Some(reference::compare(level_rgb, reference_rgb, None));
        Ok((run, images))
    }
}

/// The ladder's levels (coarse to full), and a note for each level left out: one no mesh is large enough for (a mesh of fewer than 64
/// triangles has no 64th), or one the simplifier could not bring below the next finer level.
fn build_levels(raws: &[Option<(String, RawMesh)>]) -> (Vec<Level>, Vec<String>) {
    // Each object's mesh at the level, or else as loaded (none for a shape).
    let count = |level: &[Option<RawMesh>]| -> usize {
        level
            .iter()
            .zip(raws)
            .map(|(l, r)| l.as_ref().or(r.as_ref().map(|(_, r)| r)))
            .map(|mesh| mesh.map_or(0, |m| m.triangles.len()))
            .sum()
    };
    let mut notes = Vec::new();
    // From the full mesh down, so that each level can be checked against the finer one.
    let mut kept: Vec<(Level, usize)> = Vec::new();
    for &(denominator, label) in lod::LADDER.iter().rev() {
        let denominator = denominator as usize;
        let meshes: Vec<&(String, RawMesh)> = raws.iter().flatten().collect();
        if denominator > 1 && meshes.iter().all(|(_, r)| r.triangles.len() < denominator) {
            let (name, largest) = meshes
                .iter()
                .map(|(n, r)| (n, r.triangles.len()))
                .max_by_key(|(_, t)| *t)
                .expect("a ladder has a mesh");
            notes.push(format!(
                "{label} left out: {name} has {largest} triangles, too few to keep {label} of \
                 them (that needs at least {denominator})"
            ));
            continue;
        }
        // The full level (1/1) is each object as prepared.
        let level: Vec<Option<RawMesh>> = raws
            .iter()
            .map(|r| {
                let (_, raw) = r.as_ref().filter(|_| denominator > 1)?;
                let target = (raw.triangles.len() / denominator).max(1);
                Some(lod::simplify(raw, target))
            })
            .collect();
        let n = count(&level);
        let finer = kept.last().map(|(_, n)| *n).unwrap_or(usize::MAX);
        if n >= finer {
            notes.push(format!(
                "{label} left out: the simplifier stopped at {n} triangles, no fewer than the \
                 next finer level ({finer}; the mesh's topology allows no more collapses)"
            ));
            continue;
        }
        kept.push((
            Level {
                label: label.to_string(),
                raws: level,
            },
            n,
        ));
    }
    kept.reverse();
    notes.reverse();
    (kept.into_iter().map(|(l, _)| l).collect(), notes)
}
