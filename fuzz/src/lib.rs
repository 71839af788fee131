//! What each fuzz target does with one input, and what must hold of the result. Shared by the
//! cargo-fuzz targets (`fuzz_targets/`) and by `tests/robustness.rs`, which replays the seed
//! corpus, the regressions and a mutation loop through the same functions in `cargo test`.
//!
//! A panic here is a finding: either the library panicked on user input, or it returned
//! something that breaks its own documented guarantees (an error that names no file, a bad-input
//! error classed as a machine failure, an index past the vertices, a normal that is not unit
//! length).

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use gouraud::mesh::{self, NormalOptions};
use gouraud::render;
use gouraud::scene::{self, Geometry, MaterialOverride, NormalSource};

/// The name the scene target gives its input; mesh paths resolve under this folder, which does
/// not exist, so a scene never reads a real file.
pub const SCENE_FILE: &str = "/nonexistent-gouraud-fuzz/scene.toml";
const SCENE_DIR: &str = "/nonexistent-gouraud-fuzz/";

/// Spheres above this many quads are parsed but not prepared: they are valid and merely slow
/// (up to 2^26 quads), which is a limit, not a finding.
const MAX_PREPARED_SPHERE_QUADS: u64 = 1 << 14;

/// Scene parser, then the CPU half of rendering (meshes, plan, f64 transforms) on what parses.
pub fn scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        // Scene::from_file refuses non-UTF-8 before parsing.
        return;
    };
    let scene = match scene::parse_scene_str(text, Path::new(SCENE_FILE)) {
        Ok(scene) => scene,
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.starts_with(SCENE_FILE),
                "a scene error must start with the file's name: {message}"
            );
            assert!(
                gouraud::Error::from(e).is_bad_input(),
                "a scene error is bad input"
            );
            return;
        }
    };
    check_scene(&scene);
    let quads: u64 = scene
        .objects
        .iter()
        .map(|o| match o.geometry {
            Geometry::Sphere { stacks, slices } => u64::from(stacks) * u64::from(slices),
            _ => 0,
        })
        .sum();
    if quads > MAX_PREPARED_SPHERE_QUADS {
        return;
    }
    // A mesh path that leaves the (nonexistent) scene folder names a real file of this
    // machine: what it holds is not the input's, so the scene is not prepared.
    let outside = |p: &Path| {
        !p.starts_with(SCENE_DIR) || p.components().any(|c| c == std::path::Component::ParentDir)
    };
    if scene
        .objects
        .iter()
        .any(|o| matches!(&o.geometry, Geometry::Mesh(p) if outside(p)))
    {
        return;
    }
    match render::prepare(&scene) {
        Ok(prepared) => {
            assert_eq!(
                (prepared.width, prepared.height),
                (scene.output.width, scene.output.height)
            );
            let finite = |m: &glam::DMat4| {
                m.to_cols_array()
                    .iter()
                    .all(|v| v.is_finite() && v.abs() < f32::MAX as f64)
            };
            assert!(finite(&prepared.projection), "projection overflows f32");
            for o in &prepared.objects {
                assert!(finite(&o.model_view), "model-view overflows f32");
                check_mesh(&o.mesh, prepared.plan.normals);
                check_transformed(&o.mesh, &o.model_view, &prepared.projection, o.index);
            }
            check_blocks(&prepared);
        }
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.starts_with(SCENE_DIR),
                "a prepare error must name the file: {message}"
            );
            assert!(
                e.is_bad_input(),
                "prepare refused valid-looking input as a machine failure: {message}"
            );
        }
    }
}

/// Every number the shader reads (the frame block and each draw's object block) is a finite
/// f32: an infinity there turns into NaN colours (inf * 0) on the GPU.
fn check_blocks(prepared: &render::PreparedScene) {
    let variant = &prepared.plan.variant;
    let mut blocks = vec![(
        "frame block".to_string(),
        gouraud::lighting::std140::frame_block(
            variant,
            &prepared.projection,
            &prepared.lights,
            prepared.options,
        ),
    )];
    for o in &prepared.objects {
        for g in &o.mesh.groups {
            let block = gouraud::lighting::std140::object_block(
                variant,
                &o.model_view,
                o.normal_matrix.as_ref(),
                &g.material,
                prepared.ambient,
                o.colors,
            );
            blocks.push((format!("object[{}] block", o.index), block));
        }
    }
    for (name, bytes) in blocks {
        for (i, word) in bytes.chunks_exact(4).enumerate() {
            let x = f32::from_le_bytes([word[0], word[1], word[2], word[3]]);
            assert!(x.is_finite(), "{name}: float {i} is {x}");
        }
    }
}

/// The vertex shader's f32 arithmetic (eye = MV * p, clip = P * eye) stays finite for every
/// vertex: each product term, bounded in f64 by |matrix| * |vector|, is below f32::MAX.
fn check_transformed(
    mesh: &mesh::Mesh,
    model_view: &glam::DMat4,
    projection: &glam::DMat4,
    index: usize,
) {
    let abs = |m: &glam::DMat4| glam::DMat4::from_cols_array(&m.to_cols_array().map(f64::abs));
    let (mv, p) = (abs(model_view), abs(projection));
    let limit = f32::MAX as f64;
    for v in &mesh.positions {
        let v = glam::DVec4::new(v[0].into(), v[1].into(), v[2].into(), 1.0).abs();
        let eye = mv * v;
        let clip = p * eye;
        assert!(
            eye.max_element() < limit && clip.max_element() < limit,
            "object[{index}]: vertex {v:?} overflows float32 in the shader (eye {eye:?}, clip {clip:?})"
        );
    }
}

/// What the parser promises about every scene it accepts.
fn check_scene(scene: &scene::Scene) {
    let o = &scene.output;
    assert!((1..=16384).contains(&o.width) && (1..=16384).contains(&o.height));
    assert!(o.background.is_finite() && scene.ambient.is_finite());
    let c = &scene.camera;
    assert!(c.eye.is_finite() && c.target.is_finite() && c.up.is_finite());
    assert!(c.near > 0.0 && c.far > c.near && c.far.is_finite());
    assert!(c.eye != c.target);
    for l in &scene.lights {
        assert!(l.position.is_finite() && l.color.is_finite() && l.color.min_element() >= 0.0);
    }
    assert!(!scene.objects.is_empty());
    for obj in &scene.objects {
        assert!(obj.translate.is_finite() && obj.rotate_deg.is_finite() && obj.scale.is_finite());
    }
}

thread_local! {
    /// A scratch folder per thread (the test suite runs the harness on several threads).
    static SCRATCH: RefCell<Option<PathBuf>> = const { RefCell::new(None) };
}

fn scratch() -> PathBuf {
    SCRATCH.with(|s| {
        s.borrow_mut()
            .get_or_insert_with(|| {
                static NEXT: std::sync::atomic::AtomicUsize =
                    std::sync::atomic::AtomicUsize::new(0);
                let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let dir =
                    std::env::temp_dir().join(format!("gouraud-fuzz-{}-{n}", std::process::id()));
                std::fs::create_dir_all(&dir).expect("scratch folder");
                dir
            })
            .clone()
    })
}

/// Removes this thread's scratch folder (the test suite calls it when done).
pub fn remove_scratch() {
    SCRATCH.with(|s| {
        if let Some(dir) = s.borrow_mut().take() {
            let _ = std::fs::remove_dir_all(dir);
        }
    });
}

/// The name of the material library an OBJ input can use (`mtllib m.mtl`).
pub const MTL_NAME: &str = "m.mtl";

/// The normal options the CLI can ask for: none (ambient only), face, vertex and file, each
/// with a crease angle of 180 (share all) and one below it (the per-corner path).
pub const NORMAL_MODES: [Option<NormalOptions>; 7] = [
    None,
    Some(NormalOptions {
        source: NormalSource::Face,
        crease_angle_deg: 180.0,
    }),
    Some(NormalOptions {
        source: NormalSource::Vertex,
        crease_angle_deg: 180.0,
    }),
    Some(NormalOptions {
        source: NormalSource::Vertex,
        crease_angle_deg: 30.0,
    }),
    Some(NormalOptions {
        source: NormalSource::Vertex,
        crease_angle_deg: 0.0,
    }),
    Some(NormalOptions {
        source: NormalSource::File,
        crease_angle_deg: 180.0,
    }),
    Some(NormalOptions {
        source: NormalSource::File,
        crease_angle_deg: 60.0,
    }),
];

/// OBJ + MTL loading through the CLI's path: the input is written to `mesh.obj` (and, after
/// its first NUL byte, the rest to `m.mtl`; without a NUL there is no `m.mtl`), loaded with
/// `mesh::load_raw` and finished with `mesh::finish_mesh` in every normal mode.
pub fn obj(data: &[u8]) {
    let dir = scratch();
    let obj_path = dir.join("mesh.obj");
    let mtl_path = dir.join(MTL_NAME);
    let (obj_bytes, mtl_bytes) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    std::fs::write(&obj_path, obj_bytes).expect("write mesh.obj");
    match mtl_bytes {
        Some(m) => std::fs::write(&mtl_path, m).expect("write m.mtl"),
        None => {
            let _ = std::fs::remove_file(&mtl_path);
        }
    }
    let geometry = Geometry::Mesh(obj_path.clone());
    let raw = match mesh::load_raw(&geometry, &MaterialOverride::default()) {
        Ok(raw) => raw,
        Err(e) => {
            let message = e.to_string();
            // The OBJ's own errors start with its name; a material library's start with the
            // library's and name the OBJ after.
            let obj_name = obj_path.display().to_string();
            assert!(
                message.starts_with(&dir.display().to_string()) && message.contains(&obj_name),
                "a mesh error must name the file: {message}"
            );
            assert!(gouraud::Error::from(e).is_bad_input());
            return;
        }
    };
    assert!(!raw.triangles.is_empty(), "a loaded mesh has faces");
    if let Some(groups) = &raw.smoothing_groups {
        assert_eq!(
            groups.len(),
            raw.triangles.len(),
            "one smoothing group per triangle"
        );
    }
    if let Some(colors) = &raw.vertex_colors {
        assert_eq!(colors.len(), raw.positions.len(), "one colour per position");
        for c in colors {
            let given = c.iter().all(|x| x.is_finite());
            assert!(given || c.iter().all(|x| x.is_nan()), "vertex colour {c:?}");
        }
    }
    assert!(!raw.materials.is_empty(), "a loaded mesh has a material");
    for m in &raw.materials {
        for c in [m.ka, m.kd, m.ks] {
            assert!(c.is_finite() && c.min_element() >= 0.0, "material {m:?}");
        }
        assert!(
            m.shininess.is_finite() && m.shininess >= 0.0,
            "material {m:?}"
        );
    }
    for options in NORMAL_MODES {
        let mesh = mesh::finish_mesh(raw.clone(), options)
            .unwrap_or_else(|e| panic!("finish_mesh refused a loaded mesh ({options:?}): {e}"));
        assert_eq!(mesh.triangle_count(), raw.triangles.len(), "{options:?}");
        check_mesh(&mesh, options);
    }
}

/// PLY loading through the CLI's path (`mesh.ply`), in every normal mode.
pub fn ply(data: &[u8]) {
    model(data, "mesh.ply");
}

/// STL loading through the CLI's path (`mesh.stl`), in every normal mode.
pub fn stl(data: &[u8]) {
    model(data, "mesh.stl");
}

/// glTF loading through the CLI's path: `mesh.glb` when the input starts with the GLB magic,
/// else `mesh.gltf` (its buffers embedded, or files beside it in the scratch folder).
pub fn gltf(data: &[u8]) {
    // A buffer path through `..`, absolute or percent-encoded out of the scratch folder is
    // refused by the reader (references stay in the model's folder), so no input names a file
    // of this machine.
    let name = if data.starts_with(b"glTF") {
        "mesh.glb"
    } else {
        "mesh.gltf"
    };
    model(data, name);
}

/// A model file `name` holding `data`, loaded with `mesh::load_raw` and finished in every
/// normal mode: an error names the file and is bad input; a mesh keeps the raw mesh's
/// promises.
fn model(data: &[u8], name: &str) {
    let dir = scratch();
    let path = dir.join(name);
    std::fs::write(&path, data).expect("write the model");
    let geometry = Geometry::Mesh(path.clone());
    let raw = match mesh::load_raw(&geometry, &MaterialOverride::default()) {
        Ok(raw) => raw,
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.starts_with(&path.display().to_string()),
                "a model error must start with the file's name: {message}"
            );
            assert!(gouraud::Error::from(e).is_bad_input());
            return;
        }
    };
    check_raw(&raw);
    for options in NORMAL_MODES {
        let mesh = mesh::finish_mesh(raw.clone(), options)
            .unwrap_or_else(|e| panic!("finish_mesh refused a loaded mesh ({options:?}): {e}"));
        assert_eq!(mesh.triangle_count(), raw.triangles.len(), "{options:?}");
        check_mesh(&mesh, options);
    }
}

/// What every loader promises of the raw mesh it returns.
fn check_raw(raw: &mesh::RawMesh) {
    assert!(!raw.triangles.is_empty(), "a loaded mesh has faces");
    assert!(
        raw.positions.iter().flatten().all(|c| c.is_finite()),
        "non-finite position"
    );
    let n = raw.positions.len();
    assert!(
        raw.triangles.iter().flatten().all(|&v| (v as usize) < n),
        "a triangle past the {n} positions"
    );
    assert_eq!(raw.triangle_materials.len(), raw.triangles.len());
    assert!(
        raw.triangle_materials
            .iter()
            .all(|&m| (m as usize) < raw.materials.len())
    );
    if let Some(normals) = &raw.corner_normals {
        assert_eq!(
            normals.len(),
            3 * raw.triangles.len(),
            "3 normals per triangle"
        );
    }
    if let Some(groups) = &raw.smoothing_groups {
        assert_eq!(groups.len(), raw.triangles.len(), "one group per triangle");
    }
    if let Some(colors) = &raw.vertex_colors {
        assert_eq!(colors.len(), n, "one colour per position");
        for c in colors {
            let given = c.iter().all(|x| x.is_finite() && (0.0..=1e15).contains(x));
            assert!(given || c.iter().all(|x| x.is_nan()), "vertex colour {c:?}");
        }
    }
    assert!(!raw.materials.is_empty(), "a loaded mesh has a material");
    for m in &raw.materials {
        for c in [m.ka, m.kd, m.ks, m.ke] {
            assert!(
                c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= 1e15,
                "material {m:?}"
            );
        }
        assert!(
            m.shininess.is_finite() && (0.0..=1e15).contains(&m.shininess),
            "material {m:?}"
        );
    }
    for note in &raw.notes {
        assert!(
            note.message.contains("mesh."),
            "a note names the file: {note:?}"
        );
    }
}

/// What a finished mesh promises: indices in range, groups covering the index buffer, finite
/// positions, and unit, finite normals exactly when they were asked for.
pub fn check_mesh(mesh: &mesh::Mesh, options: Option<NormalOptions>) {
    assert_eq!(mesh.indices.len() % 3, 0);
    let n = mesh.positions.len();
    assert!(
        mesh.indices.iter().all(|&i| (i as usize) < n),
        "an index past the {n} vertices"
    );
    assert!(
        mesh.positions.iter().flatten().all(|c| c.is_finite()),
        "non-finite position"
    );
    let mut next = 0u32;
    for g in &mesh.groups {
        assert_eq!(g.first_index, next, "groups must tile the index buffer");
        assert!(g.index_count > 0 && g.index_count % 3 == 0);
        next += g.index_count;
    }
    assert_eq!(
        next as usize,
        mesh.indices.len(),
        "groups must cover the index buffer"
    );
    match (&mesh.normals, options) {
        (None, None) => {}
        (Some(normals), Some(_)) => {
            assert_eq!(normals.len(), n, "one normal per vertex");
            for v in normals {
                let len = glam::Vec3::from_array(*v).length();
                assert!(
                    v.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-4,
                    "normal {v:?} is not unit length"
                );
            }
        }
        (normals, options) => panic!(
            "normals {} but {options:?} asked",
            if normals.is_some() {
                "present"
            } else {
                "absent"
            }
        ),
    }
}
