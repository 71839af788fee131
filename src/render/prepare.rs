//! Scene to GPU-ready data, on the CPU: meshes with only the attributes the plan needs, the
//! f64 transforms rounded once to f32, lights in eye space, and the checks that refuse what
//! cannot be drawn.

use glam::{DMat3, DMat4, DVec3, DVec4, Vec3};

use super::vertex_colors;
use crate::Error;
use crate::lighting::camera;
use crate::lighting::{ColorUse, EyeLight, EyeLightKind, FrameOptions, Plan, make_plan};
use crate::mesh::{self, FileNormals, LoadNote, Mesh, MeshError, RawMesh, VertexLayout};
use crate::scene::{
    Camera, Cull, Geometry, Light, LightKind, LightSpace, NormalSource, Scene, SpecularModel,
};

/// The indices a scene may hold in all: what 32-bit indices address. Vertex and index
/// buffers are packed into as many blocks as the device needs (`render::packing`), so this is
/// gouraud's cap on a scene's size (as the file-size caps are), not a buffer's.
pub const MAX_SCENE_INDICES: u64 = u32::MAX as u64;

/// Refuses, naming object `index`, a scene whose objects up to it hold more than
/// `MAX_SCENE_INDICES` indices.
fn check_addressable(name: &str, index: usize, indices: u64) -> Result<(), Error> {
    if indices <= MAX_SCENE_INDICES {
        return Ok(());
    }
    let message = format!(
        "object[{index}]: the objects up to it hold {indices} indices, beyond gouraud's limit \
         of {MAX_SCENE_INDICES} for a scene (32-bit indices); draw fewer or smaller objects"
    );
    Err(unsupported(name, message))
}

/// The scene named `scene` cannot be drawn, as `message` says.
pub(crate) fn unsupported(scene: &str, message: impl Into<String>) -> Error {
    Error::Unsupported {
        scene: scene.to_string(),
        message: message.into(),
    }
}

/// The triangles a shape will have (0 for a mesh file, unknown until read).
fn shape_triangles(geometry: &Geometry) -> u64 {
    match geometry {
        Geometry::Sphere { stacks, slices } => 2 * u64::from(*slices) * (u64::from(*stacks) - 1),
        Geometry::Cube => 12,
        Geometry::Plane => 2,
        Geometry::Mesh(_) => 0,
    }
}

/// Lights further than this from the eye are moved in along their direction: only the
/// direction matters at that range, and f32 (max ~3.4e38) could not hold the position.
const FAR_LIGHT: f64 = 1e30;

/// An object of the scene ready for the device: its mesh with its matrices.
#[derive(Clone)]
pub struct PreparedObject {
    /// Its triangles, normals and colours as uploaded.
    pub mesh: Mesh,
    /// M = T Rz Ry Rx S.
    pub model: DMat4,
    /// view * model (camera-dependent: `PreparedScene::set_camera`).
    pub model_view: DMat4,
    /// Present when the plan lights the scene.
    pub normal_matrix: Option<DMat3>,
    /// det(M) < 0: a mirror image, whose triangles wind the other way.
    pub mirrored: bool,
    /// What the mesh's vertex colours stand for (nothing when the plan uploads none).
    pub colors: ColorUse,
    /// The largest |x|, |y|, |z| of the drawn positions: bounds what the shader computes.
    pub extent: DVec3,
    /// How the mesh's vertices are shared: `Provoking` in flat shading where its triangles'
    /// normals allow it (then a triangle's normal is its last vertex's).
    pub layout: VertexLayout,
    /// The object's index in the scene, for messages.
    pub index: usize,
}

/// A scene ready to draw: meshes loaded and finished, matrices and eye-space lights in
/// f64, the plan made; no device needed (`render::prepare`).
#[derive(Clone)]
pub struct PreparedScene {
    /// What is drawn and with which shader variant.
    pub plan: Plan,
    /// The objects, in the scene's order.
    pub objects: Vec<PreparedObject>,
    /// The lights of the plan, as the scene gives them (world or camera space).
    pub scene_lights: Vec<Light>,
    /// OpenGL's projection mapped to Vulkan's clip space (camera-dependent).
    pub projection: DMat4,
    /// The plan's lights in eye space (camera-dependent).
    pub lights: Vec<EyeLight>,
    /// I_a where the ambient term is evaluated; zero where it is not (the per-material
    /// constant then holds the emission alone).
    pub ambient: DVec3,
    /// Blinn and two-sided, for the extended variant.
    pub options: FrameOptions,
    /// The picture's width in pixels.
    pub width: u32,
    /// The picture's height in pixels.
    pub height: u32,
    /// Linear RGB of the empty pixels.
    pub background: DVec3,
    /// The frame is cleared to alpha 0 (and colour 0) instead of the background, for an RGBA
    /// PNG (`render --transparent`, `Renderer::read_rgba8`); surfaces write alpha 1.
    pub transparent: bool,
    /// Back faces are culled.
    pub cull_back: bool,
    /// Where the normals come from (`shading.normals`): per face, per vertex, the file's.
    pub normals: NormalSource,
    /// The scene's name for messages.
    pub name: String,
    /// What the loaders noticed (a missing MTL, textures not read), for the user: the
    /// binaries print them. With `scene.strict`, a warning is an error instead.
    pub notes: Vec<LoadNote>,
}

impl PreparedScene {
    /// Triangles over every object.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// Vertices over every object (what is uploaded, one per distinct corner).
    pub fn vertex_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.positions.len()).sum()
    }

    fn unsupported(&self, message: impl Into<String>) -> Error {
        unsupported(&self.name, message)
    }

    /// Recomputes what depends on the camera and the image size: the projection, every
    /// object's view * model and normal matrix (in f64), and the eye-space lights. The
    /// meshes stay as they are, so a viewer or a turntable moves the camera at no upload cost.
    pub fn set_camera(&mut self, camera: &Camera, width: u32, height: u32) -> Result<(), Error> {
        let view = camera::view_matrix(camera);
        let aspect = width as f64 / height as f64;
        let projection = camera::vulkan_projection(camera, aspect);
        if !finite_f32(&projection) {
            return Err(self.unsupported(
                "camera: the projection matrix overflows float32 (near, far or fovy too extreme)",
            ));
        }
        let lit = self.plan.normals.is_some();
        let mut updated = Vec::with_capacity(self.objects.len());
        for object in &self.objects {
            let model_view = view * object.model;
            if !finite_f32(&model_view) {
                return Err(self.unsupported(format!(
                    "object[{}]: view * model overflows float32 (translate or scale too large)",
                    object.index
                )));
            }
            if !transform_fits_f32(&model_view, &projection, object.extent) {
                return Err(self.unsupported(format!(
                    "object[{}]: its vertices overflow float32 once transformed (translate, \
                     scale or the camera too extreme for a mesh of this size)",
                    object.index
                )));
            }
            let normal_matrix = if lit {
                Some(camera::normal_matrix(&model_view).ok_or_else(|| {
                    self.unsupported(format!(
                        "object[{}]: its transform is singular (a zero scale), so its surface \
                         has no normal to light; make every scale component non-zero, or use \
                         terms = [\"ambient\"]",
                        object.index
                    ))
                })?)
            } else {
                None
            };
            updated.push((model_view, normal_matrix));
        }
        for (object, (model_view, normal_matrix)) in self.objects.iter_mut().zip(updated) {
            object.model_view = model_view;
            object.normal_matrix = normal_matrix;
        }
        self.lights = self
            .scene_lights
            .iter()
            .map(|l| {
                let (mut position, direction) = match l.space {
                    LightSpace::World => (
                        (view * DVec4::from((l.position, 1.0))).truncate(),
                        DMat3::from_mat4(view) * l.direction,
                    ),
                    LightSpace::Camera => (l.position, l.direction),
                };
                let distance = position.length();
                if distance > FAR_LIGHT {
                    position *= FAR_LIGHT / distance;
                }
                EyeLight {
                    kind: match l.kind {
                        LightKind::Point => EyeLightKind::Point,
                        LightKind::Directional => EyeLightKind::Directional,
                        // OpenGL: a cutoff of 180 is no cone at all, a point light.
                        LightKind::Spot {
                            cutoff_deg: 180.0, ..
                        } => EyeLightKind::Point,
                        LightKind::Spot {
                            cutoff_deg,
                            exponent,
                        } => EyeLightKind::Spot {
                            cos_cutoff: cutoff_deg.to_radians().cos(),
                            exponent,
                        },
                    },
                    position,
                    direction: direction.normalize_or(DVec3::NEG_Z),
                    color: l.color,
                    attenuation: l.attenuation,
                }
            })
            .collect();
        self.projection = projection;
        self.width = width;
        self.height = height;
        Ok(())
    }
}

fn finite_f32(m: &DMat4) -> bool {
    m.to_cols_array()
        .iter()
        .all(|v| v.is_finite() && v.abs() < f32::MAX as f64)
}

/// Whether every term of the vertex shader's f32 products, eye = MV * p and clip = P * eye,
/// stays below f32::MAX for every vertex within `extent`: |MV| |p| bounds each term of eye,
/// and |P| |MV| |p| each term of clip.
fn transform_fits_f32(model_view: &DMat4, projection: &DMat4, extent: DVec3) -> bool {
    let abs = |m: &DMat4| DMat4::from_cols_array(&m.to_cols_array().map(f64::abs));
    let eye = abs(model_view) * DVec4::from((extent, 1.0));
    let clip = abs(projection) * eye;
    let limit = f32::MAX as f64;
    eye.max_element() < limit && clip.max_element() < limit
}

/// Loads every mesh of `scene` and prepares it (`prepare_meshes` with meshes read here).
pub fn prepare(scene: &Scene) -> Result<PreparedScene, Error> {
    check_shape_sizes(scene)?;
    // Only `normals = "file"` reads the file's normals: the others never hold them.
    let file_normals = if scene.shading.normals == NormalSource::File {
        FileNormals::Keep
    } else {
        FileNormals::Skip
    };
    let raws: Vec<RawMesh> = scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            mesh::load_raw_for(&o.geometry, &o.material, file_normals, scene.references())
                .map_err(|e| name_the_key(scene, i, &o.geometry, e))
        })
        .collect::<Result<_, _>>()?;
    prepare_meshes(scene, raws)
}

/// A mesh file a scene file names that cannot be read: the scene file and its key in front
/// (`s.toml: object[0].mesh = "nothere.obj": cannot read: ...`), the path as written where it
/// is relative to the scene's folder.
pub fn name_the_key(scene: &Scene, index: usize, geometry: &Geometry, e: MeshError) -> MeshError {
    let (Some(source), Geometry::Mesh(path)) = (&scene.source, geometry) else {
        return e;
    };
    match e {
        MeshError::Io { file, message } if file == *path => {
            let folder = source.parent().unwrap_or(std::path::Path::new(""));
            let written = path.strip_prefix(folder).unwrap_or(path);
            MeshError::Reference {
                what: format!(
                    "{}: object[{index}].mesh = {:?}",
                    source.display(),
                    written.display().to_string()
                ),
                message: format!("cannot read: {message}"),
            }
        }
        other => other,
    }
}

/// A bare model file's default scene (`scene::scene_around`), framed around what the file
/// draws, and its mesh as loaded (for `prepare_meshes`, so the file is read once). The files
/// the model names are confined to its folder unless `references` says otherwise.
pub fn model_scene(
    path: &std::path::Path,
    references: mesh::References,
) -> Result<(Scene, RawMesh), Error> {
    let raw = mesh::load_raw_for(
        &crate::scene::Geometry::Mesh(path.to_path_buf()),
        &crate::scene::MaterialOverride::default(),
        FileNormals::Keep,
        references,
    )?;
    let mut scene = framed_scene(path, &raw)?;
    scene.allow_outside = references == mesh::References::Anywhere;
    Ok((scene, raw))
}

/// As `model_scene`, for a model of `format` read from `reader` (standard input), named
/// `name` in messages and in the scene (whose object names that path: such a scene cannot be
/// drawn again from its file).
pub fn model_scene_from(
    reader: Box<dyn std::io::Read + Send>,
    format: mesh::ModelFormat,
    name: &std::path::Path,
) -> Result<(Scene, RawMesh), Error> {
    let raw = mesh::load_raw_from(reader, format, name)?;
    Ok((framed_scene(name, &raw)?, raw))
}

/// The default scene of the model `raw` read from `path`, framed around what it draws.
fn framed_scene(path: &std::path::Path, raw: &RawMesh) -> Result<Scene, Error> {
    let (lo, hi) = raw.drawn_bounds().ok_or_else(|| {
        unsupported(
            &path.display().to_string(),
            "the model has no triangle to show",
        )
    })?;
    Ok(crate::scene::scene_around(path, lo, hi))
}

/// Shapes know their size before they are made: a scene too large to address is refused
/// before anything is generated.
pub fn check_shape_sizes(scene: &Scene) -> Result<(), Error> {
    let name = scene.display_name();
    let mut shape_indices = 0u64;
    for (index, object) in scene.objects.iter().enumerate() {
        shape_indices += 3 * shape_triangles(&object.geometry);
        check_addressable(&name, index, shape_indices)?;
    }
    Ok(())
}

/// The plan of `scene` drawn with `raws` (one per object), and what each object's vertex
/// colours stand for.
fn plan_meshes(
    scene: &Scene,
    raws: &mut [RawMesh],
    name: &str,
) -> Result<(Plan, Vec<ColorUse>), Error> {
    let uses: Vec<ColorUse> = scene
        .objects
        .iter()
        .zip(raws.iter_mut())
        .map(|(o, r)| vertex_colors::object_colors(o, r))
        .collect();
    let materials: Vec<_> = raws
        .iter()
        .zip(&uses)
        .flat_map(|(r, &u)| vertex_colors::plan_materials(r, u))
        .collect();
    let any_use = uses.iter().fold(ColorUse::default(), |a, u| ColorUse {
        kd: a.kd || u.kd,
        ka: a.ka || u.ka,
    });
    let plan =
        make_plan(scene, &materials, any_use).map_err(|e| unsupported(name, e.to_string()))?;
    Ok((plan, uses))
}

/// The objects of `scene` as `plan` draws them, from their meshes `raws` (finished: normals
/// as planned, laid out for the shading mode), each checked to be addressable.
fn prepare_objects(
    scene: &Scene,
    raws: Vec<RawMesh>,
    uses: Vec<ColorUse>,
    plan: &Plan,
    name: &str,
) -> Result<Vec<PreparedObject>, Error> {
    // Flat shading reads a triangle's last vertex only: about one vertex per triangle
    // (`mesh::provoking`), the same picture as one per distinct position and normal.
    let layout = if plan.variant.flat {
        VertexLayout::Provoking
    } else {
        VertexLayout::PerCorner
    };
    let mut objects = Vec::with_capacity(raws.len());
    let mut indices = 0u64;
    for (index, ((object, mut raw), use_)) in scene.objects.iter().zip(raws).zip(uses).enumerate() {
        let colors = if plan.vertex_colors {
            use_
        } else {
            ColorUse::default()
        };
        if !colors.any() {
            raw.vertex_colors = None;
        }
        let model = camera::model_matrix(object);
        // Over the vertices drawn: an OBJ may define positions no face uses.
        let extent = raw.triangles.iter().flatten().fold(DVec3::ZERO, |e, &v| {
            e.max(Vec3::from_array(raw.positions[v as usize]).as_dvec3().abs())
        });
        let (mesh, layout) = mesh::finish_mesh_laid_out(raw, plan.normals, layout)?;
        indices += mesh.indices.len() as u64;
        check_addressable(name, index, indices)?;
        objects.push(PreparedObject {
            extent,
            mesh,
            model,
            model_view: DMat4::IDENTITY,
            normal_matrix: None,
            mirrored: DMat3::from_mat4(model).determinant() < 0.0,
            colors,
            layout,
            index,
        });
    }
    Ok(objects)
}

/// `prepare` from meshes already loaded, one per object in order, each with its object's
/// material override applied (as `mesh::load_raw` gives them): a viewer re-plans an edited
/// scene without reading its files again.
pub fn prepare_meshes(scene: &Scene, mut raws: Vec<RawMesh>) -> Result<PreparedScene, Error> {
    let name = scene.display_name();
    if raws.len() != scene.objects.len() {
        let message = format!("{} meshes for {} objects", raws.len(), scene.objects.len());
        return Err(unsupported(&name, message));
    }
    if scene.shading.normals != NormalSource::File {
        // Only `normals = "file"` reads them (`prepare` did not load them at all).
        for raw in &mut raws {
            raw.corner_normals = None;
            raw.position_normals = None;
        }
    }
    let notes: Vec<LoadNote> = raws.iter_mut().flat_map(|r| r.notes.drain(..)).collect();
    if scene.strict
        && let Some(warning) = notes.iter().find(|n| n.warning)
    {
        return Err(MeshError::Strict {
            message: warning.message.clone(),
        }
        .into());
    }
    let (plan, uses) = plan_meshes(scene, &mut raws, &name)?;
    let objects = prepare_objects(scene, raws, uses, &plan, &name)?;
    let scene_lights = plan
        .lights
        .iter()
        .map(|&i| scene.lights[i].clone())
        .collect();
    let ambient = if plan.used.ambient {
        scene.ambient
    } else {
        DVec3::ZERO
    };
    let mut prepared = PreparedScene {
        plan,
        objects,
        scene_lights,
        projection: DMat4::IDENTITY,
        lights: Vec::new(),
        ambient,
        options: FrameOptions {
            blinn: scene.shading.specular == SpecularModel::Blinn,
            two_sided: scene.shading.two_sided && scene.shading.cull == Cull::None,
        },
        width: scene.output.width,
        height: scene.output.height,
        background: scene.output.background,
        transparent: false,
        cull_back: scene.shading.cull == Cull::Back,
        normals: scene.shading.normals,
        name,
        notes,
    };
    prepared.set_camera(&scene.camera, scene.output.width, scene.output.height)?;
    Ok(prepared)
}
