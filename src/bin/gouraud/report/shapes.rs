//! The sweep of a scene of spheres and planes: their tessellation (spheres 4x8 ... 512x1024,
//! planes 1x1 ... 256x256), against the exact picture (a ray cast of the true surfaces, which
//! depends on neither the tessellation nor the mode: cast once).

use gouraud::mesh;
use gouraud::reference;
use gouraud::render::{self, PreparedScene, RgbImage};
use gouraud::scene::{Geometry, Scene};

use super::{
    Against, Bench, MODES, MadeReference, ReferenceKind, Run, RunImages, RunSpec, Sweep, measured,
    timing::render_timed,
};
use crate::{Failure, bad_input};

/// Spheres from 4x8 to 512x1024 stacks x slices.
const SPHERE_LEVELS: [(u32, u32); 8] = [
    (4, 8),
    (8, 16),
    (16, 32),
    (32, 64),
    (64, 128),
    (128, 256),
    (256, 512),
    (512, 1024),
];
/// Plane grids from 1x1 to 256x256 cells.
const PLANE_LEVELS: [u32; 9] = [1, 2, 4, 8, 16, 32, 64, 128, 256];
const QUICK_LEVELS: usize = 5;

/// The exact picture, as the runs are measured against it.
struct Exact {
    covered: Vec<bool>,
    rgb: RgbImage,
    peak: Option<(u32, u32)>,
}

pub struct Shapes {
    scene: Scene,
    sphere_levels: usize,
    plane_levels: usize,
    levels: usize,
    /// The scene as given, prepared: what the exact picture is cast for.
    base: PreparedScene,
    objects: Vec<reference::AnalyticObject>,
    exact: Option<Exact>,
}

impl Shapes {
    /// Refuses (bad input) a scene without a sphere or a plane, or one the ray caster cannot
    /// cast (a singular transform).
    pub fn new(scene: &Scene, quick: bool) -> Result<Shapes, Failure> {
        let has = |f: fn(&Geometry) -> bool| scene.objects.iter().any(|o| f(&o.geometry));
        let spheres = has(|g| matches!(g, Geometry::Sphere { .. }));
        let planes = has(|g| *g == Geometry::Plane);
        let cap = if quick { QUICK_LEVELS } else { usize::MAX };
        let sphere_levels = SPHERE_LEVELS.len().min(cap);
        let plane_levels = PLANE_LEVELS.len().min(cap);
        let levels = [(spheres, sphere_levels), (planes, plane_levels)]
            .into_iter()
            .filter_map(|(has, levels)| has.then_some(levels))
            .max()
            .unwrap_or(0);
        let base = render::prepare(scene)?;
        let objects = reference::analytic_objects(scene, &base)
            .map_err(|e| bad_input(format!("{}: {e}", scene.display_name())))?;
        if levels == 0 {
            return Err(bad_input(format!(
                "{}: no mesh, sphere or plane to report on",
                scene.display_name()
            )));
        }
        Ok(Shapes {
            scene: scene.clone(),
            sphere_levels,
            plane_levels,
            levels,
            base,
            objects,
            exact: None,
        })
    }
}

impl Sweep for Shapes {
    fn levels(&self) -> usize {
        self.levels
    }

    /// Casts the exact picture.
    fn reference(&mut self, _: &Bench) -> MadeReference {
        let exact = reference::render_exact(&self.base, &self.objects);
        let peak = exact.highlight_peak();
        let rgb = exact.to_rgb8();
        self.exact = Some(Exact {
            covered: exact.covered,
            rgb: rgb.clone(),
            peak,
        });
        (rgb, ReferenceKind::Exact, peak, Vec::new())
    }

    fn run(&mut self, spec: RunSpec, bench: &Bench) -> Result<(Run, RunImages), Failure> {
        let exact = self.exact.as_ref().expect("prepare_reference first");
        let s_level = spec.level.min(self.sphere_levels - 1);
        let p_level = spec.level.min(self.plane_levels - 1);
        let (mut scene, tessellation) = tessellate(&self.scene, s_level, p_level);
        scene.shading.mode = MODES[spec.mode].0;
        let prepared = prepare_tessellated(&scene, p_level)?;
        let (image, times) = render_timed(bench, &prepared)?;
        let f64_reference = reference::render_f64(&prepared, bench.raster);
        let against = Against {
            reference: &exact.rgb,
            peak: exact.peak,
            f64_image: &f64_reference.to_rgb8(),
            coverage: [&f64_reference.covered, &exact.covered],
        };
        let measured = measured(spec, bench, &prepared, tessellation, image, times, against);
        Ok(measured)
    }
}

/// The scene with every sphere at sphere level `s` (planes are re-meshed after `prepare`,
/// see `prepare_tessellated`), and a description of the tessellation.
fn tessellate(scene: &Scene, s: usize, p: usize) -> (Scene, String) {
    let mut out = scene.clone();
    let mut parts = Vec::new();
    let (stacks, slices) = SPHERE_LEVELS[s];
    let n = PLANE_LEVELS[p];
    for object in &mut out.objects {
        match object.geometry {
            Geometry::Sphere { .. } => {
                object.geometry = Geometry::Sphere { stacks, slices };
                parts.push(format!("sphere {stacks}x{slices}"));
            }
            Geometry::Plane => parts.push(format!("plane {n}x{n}")),
            _ => {}
        }
    }
    parts.dedup();
    (out, parts.join(", "))
}

/// `prepare`, then every plane replaced by the n x n grid of plane level `p` (same
/// material, same normals option).
fn prepare_tessellated(scene: &Scene, p: usize) -> Result<PreparedScene, Failure> {
    let mut prepared = render::prepare(scene)?;
    let n = PLANE_LEVELS[p];
    let normals = prepared.plan.normals;
    for object in &mut prepared.objects {
        let source = &scene.objects[object.index];
        if source.geometry == Geometry::Plane && n > 1 {
            let materials = mesh::load_raw(&Geometry::Plane, &source.material)?.materials;
            object.mesh = mesh::finish_mesh(reference::grid::plane_grid(n, materials), normals)?;
        }
    }
    Ok(prepared)
}
