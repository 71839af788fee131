//! Where the scene comes from (a scene file, a bare OBJ, or the built-in scene), loading it,
//! and noticing when its files change on disk.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::meshes::MeshCache;
use glam::{DVec3, Vec3};
use gouraud::scene::{
    Camera, Cull, Geometry, Light, LightSpace, MaterialOverride, NormalSource, Object, Output,
    Projection, Scene, Shading, ShadingMode, SpecularModel, Terms,
};

pub enum Source {
    Builtin,
    SceneFile(PathBuf),
    /// A bare OBJ, shown in a default scene framed around it.
    Obj(PathBuf),
}

impl Source {
    pub fn from_arg(arg: Option<PathBuf>) -> Source {
        match arg {
            None => Source::Builtin,
            Some(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) => {
                Source::Obj(p)
            }
            Some(p) => Source::SceneFile(p),
        }
    }

    /// The scene, with its meshes read (or generated) into a new cache: everything an edit
    /// re-plans from.
    pub fn load(&self) -> Result<(Scene, MeshCache), gouraud::Error> {
        let mut meshes = MeshCache::default();
        let scene = match self {
            Source::Builtin => Scene::builtin_default(),
            Source::SceneFile(path) => Scene::from_file(path)?,
            Source::Obj(path) => return scene_around_obj(path),
        };
        meshes.raws(&scene)?;
        Ok((scene, meshes))
    }
}

/// The OBJ's default scene: the camera looks at the centre of its bounding box from the front
/// (+z) and a little above, far enough for the bounding sphere to fill 90% of a 45° view; one
/// white light above and to the right of the camera, moving with it; the MTL's materials (or
/// OpenGL's defaults); smooth shading with the file's normals (generated where it has none).
/// The mesh is loaded once, and framed by the positions its faces use (its model matrix is
/// the identity).
pub fn scene_around_obj(path: &Path) -> Result<(Scene, MeshCache), gouraud::Error> {
    let fovy_deg: f64 = 45.0;
    let mut scene = Scene {
        source: Some(path.to_path_buf()),
        ambient: DVec3::splat(0.2),
        output: Output {
            width: 800,
            height: 600,
            background: DVec3::ZERO,
        },
        camera: Camera {
            eye: DVec3::Z,
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg },
            near: 0.1,
            far: 10.0,
        },
        shading: Shading {
            mode: ShadingMode::Smooth,
            normals: NormalSource::File,
            crease_angle_deg: 180.0,
            cull: Cull::Back,
            terms: Terms::ALL,
            specular: SpecularModel::Phong,
            two_sided: false,
        },
        lights: vec![Light::point(DVec3::ZERO, LightSpace::Camera, DVec3::ONE)],
        objects: vec![Object {
            geometry: Geometry::Mesh(path.to_path_buf()),
            translate: DVec3::ZERO,
            rotate_deg: DVec3::ZERO,
            scale: DVec3::ONE,
            material: MaterialOverride::default(),
        }],
    };
    let mut meshes = MeshCache::default();
    let raws = meshes.raws(&scene)?;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for raw in &raws {
        for &v in raw.triangles.iter().flatten() {
            let p = Vec3::from_array(raw.positions[v as usize]).as_dvec3();
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return Err(gouraud::Error::Unsupported {
            scene: path.display().to_string(),
            message: "the OBJ has no triangle to show".to_string(),
        });
    }
    let centre = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-6);
    let distance = radius / (0.9 * (fovy_deg.to_radians() / 2.0).sin());
    scene.camera = Camera {
        eye: centre + DVec3::new(0.0, 0.25, 1.0).normalize() * distance,
        target: centre,
        up: DVec3::Y,
        projection: Projection::Perspective { fovy_deg },
        near: (distance - 2.0 * radius).max(distance * 1e-3),
        far: distance + 2.0 * radius,
    };
    // The light sits relative to the camera, so it scales with the model too.
    scene.lights[0].position = DVec3::new(distance, distance, 0.0);
    Ok((scene, meshes))
}

/// The files a scene is made of, and the state (modification time, length) each had when
/// last looked at.
pub struct Watch {
    files: Vec<(PathBuf, Option<(SystemTime, u64)>)>,
}

fn stamp(path: &Path) -> Option<(SystemTime, u64)> {
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.modified().ok()?, meta.len()))
}

impl Watch {
    /// Watches the scene file itself (or the bare OBJ) and every OBJ the scene names.
    pub fn new(source: &Source, scene: Option<&Scene>) -> Watch {
        let mut paths = match source {
            Source::Builtin => vec![],
            Source::SceneFile(p) | Source::Obj(p) => vec![p.clone()],
        };
        if let Some(scene) = scene {
            for object in &scene.objects {
                if let Geometry::Mesh(p) = &object.geometry
                    && !paths.contains(p)
                {
                    paths.push(p.clone());
                }
            }
        }
        Watch {
            files: paths.into_iter().map(|p| (p.clone(), stamp(&p))).collect(),
        }
    }

    /// Whether any file changed (or appeared, or went) since the last call; records the new
    /// states.
    pub fn changed(&mut self) -> bool {
        let mut changed = false;
        for (path, last) in &mut self.files {
            let now = stamp(path);
            if now != *last {
                *last = now;
                changed = true;
            }
        }
        changed
    }
}
