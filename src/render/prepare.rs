//! Scene to GPU-ready data, on the CPU: meshes with only the attributes the plan needs, the
//! f64 transforms rounded once to f32, lights in eye space, and the checks that refuse what
//! cannot be drawn.

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::Error;
use crate::lighting::transform::{self, gl_to_vulkan_clip};
use crate::lighting::{EyeLight, Plan, make_plan};
use crate::mesh::{self, Mesh, RawMesh};
use crate::scene::{Cull, LightSpace, Scene};

/// Lights further than this from the eye are moved in along their direction: only the
/// direction matters at that range, and f32 (max ~3.4e38) could not hold the position.
const FAR_LIGHT: f64 = 1e30;

pub struct PreparedObject {
    pub mesh: Mesh,
    pub model_view: DMat4,
    /// Present when the plan lights the scene.
    pub normal_matrix: Option<DMat3>,
    /// det(M) < 0: a mirror image, whose triangles wind the other way.
    pub mirrored: bool,
}

pub struct PreparedScene {
    pub plan: Plan,
    pub objects: Vec<PreparedObject>,
    /// OpenGL's projection mapped to Vulkan's clip space.
    pub projection: DMat4,
    pub lights: Vec<EyeLight>,
    /// I_a.
    pub ambient: DVec3,
    pub width: u32,
    pub height: u32,
    pub background: DVec3,
    pub cull_back: bool,
    /// The scene's name for messages.
    pub name: String,
}

impl PreparedScene {
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }
}

fn finite_f32(m: &DMat4) -> bool {
    m.to_cols_array()
        .iter()
        .all(|v| v.is_finite() && v.abs() < f32::MAX as f64)
}

pub fn prepare(scene: &Scene) -> Result<PreparedScene, Error> {
    let name = scene.display_name();
    let raws: Vec<RawMesh> = scene
        .objects
        .iter()
        .map(|o| mesh::load_raw(&o.geometry, &o.material))
        .collect::<Result<_, _>>()?;
    let materials: Vec<_> = raws
        .iter()
        .flat_map(|r| r.materials.iter().copied())
        .collect();
    let plan = make_plan(scene, &materials).map_err(|e| Error::Unsupported {
        scene: name.clone(),
        message: e.to_string(),
    })?;

    let view = transform::view_matrix(&scene.camera);
    let aspect = scene.output.width as f64 / scene.output.height as f64;
    let projection = gl_to_vulkan_clip() * transform::gl_projection(&scene.camera, aspect);
    if !finite_f32(&projection) {
        return Err(Error::Unsupported {
            scene: name,
            message:
                "camera: the projection matrix overflows float32 (near, far or fovy too extreme)"
                    .to_string(),
        });
    }

    let mut objects = Vec::with_capacity(raws.len());
    for (i, (object, raw)) in scene.objects.iter().zip(raws).enumerate() {
        let model = transform::model_matrix(object);
        let model_view = view * model;
        if !finite_f32(&model_view) {
            return Err(Error::Unsupported {
                scene: name,
                message: format!(
                    "object[{i}]: view * model overflows float32 (translate or scale too large)"
                ),
            });
        }
        let normal_matrix = match plan.normals {
            None => None,
            Some(_) => Some(transform::normal_matrix(&model_view).ok_or_else(|| {
                Error::Unsupported {
                    scene: name.clone(),
                    message: format!(
                        "object[{i}]: scale {:?} is singular, so its surface has no normal to light \
                         (make every scale component non-zero, or use terms = [\"ambient\"])",
                        object.scale.to_array()
                    ),
                }
            })?),
        };
        let mirrored = glam::DMat3::from_mat4(model).determinant() < 0.0;
        let mesh = mesh::finish_mesh(raw, plan.normals)?;
        objects.push(PreparedObject {
            mesh,
            model_view,
            normal_matrix,
            mirrored,
        });
    }

    let lights = plan
        .lights
        .iter()
        .map(|&i| {
            let l = &scene.lights[i];
            let mut position = match l.space {
                LightSpace::World => (view * DVec4::from((l.position, 1.0))).truncate(),
                LightSpace::Camera => l.position,
            };
            let distance = position.length();
            if distance > FAR_LIGHT {
                position *= FAR_LIGHT / distance;
            }
            EyeLight {
                position,
                color: l.color,
            }
        })
        .collect();

    Ok(PreparedScene {
        plan,
        objects,
        projection,
        lights,
        ambient: scene.ambient,
        width: scene.output.width,
        height: scene.output.height,
        background: scene.output.background,
        cull_back: scene.shading.cull == Cull::Back,
        name,
    })
}
