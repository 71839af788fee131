//! Bad input, limits and faults (docs/reliability.md): each gets a defined answer, a picture or
//! a clear error with its exit status (2 bad input, 1 the machine), never a panic, and an
//! existing output file is never damaged. The fuzz targets' harness runs here too, over the
//! seed corpus, the regressions found, and a deterministic mutation loop.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::{validating, write_scene};
use gouraud::render::{self, Renderer};
use gouraud::scene::Scene;
use gouraud::vk::{ColorFormat, Gpu, VkError};

#[path = "../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod harness;

// ---------------------------------------------------------------------------------------------
// The CLI, as a user runs it.

/// Runs `gouraud` in `cwd` with the validation layer on; `env` sets (Some) or removes (None)
/// variables.
fn gouraud_env(args: &[&str], cwd: &Path, env: &[(&str, Option<&str>)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_gouraud"));
    command
        .args(args)
        .current_dir(cwd)
        .env("GOURAUD_VALIDATION", "1");
    for (name, value) in env {
        match value {
            Some(v) => command.env(name, v),
            None => command.env_remove(name),
        };
    }
    command.output().expect("run gouraud")
}

fn gouraud(args: &[&str], cwd: &Path) -> Output {
    gouraud_env(args, cwd, &[])
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts the exit status and that stderr contains every one of `needles`, and that no
/// panic message was printed.
#[track_caller]
fn assert_fails(out: &Output, status: i32, needles: &[&str]) {
    let msg = stderr(out);
    assert_eq!(
        out.status.code(),
        Some(status),
        "exit status; stderr:\n{msg}"
    );
    assert!(!msg.contains("panicked"), "a panic: {msg}");
    assert!(msg.contains("gouraud: error: "), "an error line: {msg}");
    for needle in needles {
        assert!(msg.contains(needle), "stderr names '{needle}':\n{msg}");
    }
}

/// The file names in `dir` (a temporary left by a failed write would show here).
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const PREVIOUS: &[u8] = b"previous contents";

/// A scene folder with `out.png` already holding PREVIOUS.
fn scene_with_existing_output(toml: &str, files: &[(&str, &str)]) -> (common::SceneDir, PathBuf) {
    let dir = write_scene(toml, files);
    let out = dir.dir.path().join("out.png");
    std::fs::write(&out, PREVIOUS).unwrap();
    (dir, out)
}

#[track_caller]
fn assert_untouched(out: &Path) {
    assert_eq!(
        std::fs::read(out).unwrap(),
        PREVIOUS,
        "{} must be left as it was",
        out.display()
    );
    let dir = out.parent().unwrap();
    let names = names_in(dir);
    assert!(
        names.iter().all(|n| !n.contains(".tmp")),
        "no temporary file left in {}: {names:?}",
        dir.display()
    );
}

fn png(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

const CUBE: &str = "[[object]]\nshape = \"cube\"\n";

// ---------------------------------------------------------------------------------------------
// Limits: image size.

#[test]
fn an_image_of_16384_by_1_renders_and_16385_is_refused_naming_the_key() {
    // An orthographic view 4 units wide (2^-12 * 16384) and 2^-12 high: the cube (edge 2)
    // covers the middle half of the one row, pixels 4096 to 12287.
    let scene = "[output]\nwidth = 16384\nheight = 1\nbackground = [0.0, 0.0, 1.0]\n\
                 [camera]\neye = [0.0, 0.0, 5.0]\nprojection = \"orthographic\"\n\
                 ortho_height = 0.000244140625\n[shading]\nterms = [\"ambient\"]\n\
                 [[object]]\nshape = \"cube\"\nmaterial = { ka = [1.0, 1.0, 1.0] }\n";
    let dir = write_scene(scene, &[]);
    let out = gouraud(&["render", "scene.toml", "-o", "wide.png"], dir.dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let img = png(&dir.dir.path().join("wide.png"));
    assert_eq!(img.dimensions(), (16384, 1));
    // Ia * ka = 0.2 (the default I_a) at the centre, the blue background at both ends.
    for x in [4100, 8192, 12280] {
        assert_eq!(img.get_pixel(x, 0).0, [51, 51, 51], "x = {x}");
    }
    for x in [0, 4090, 12290, 16383] {
        assert_eq!(img.get_pixel(x, 0).0, [0, 0, 255], "x = {x}");
    }

    for (key, table) in [("output.width", "width"), ("output.height", "height")] {
        let (dir, existing) =
            scene_with_existing_output(&format!("[output]\n{table} = 16385\n{CUBE}"), &[]);
        let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
        assert_fails(&out, 2, &["scene.toml:2", key, "16385", "1..=16384"]);
        assert_untouched(&existing);
    }
    for flag in ["--width", "--height"] {
        let dir = tempfile::tempdir().unwrap();
        let out = gouraud(&["render", flag, "16385", "-o", "o.png"], dir.path());
        assert_fails(&out, 2, &[flag, "16385", "16384"]);
        assert!(names_in(dir.path()).is_empty());
    }
}

#[test]
fn an_image_beyond_the_devices_max_image_dimension_is_refused_naming_the_limit() {
    // The scene format stops at 16384, lavapipe's limit too; a scene built in code can ask for
    // more, and the device's own limit refuses it.
    let gpu = Gpu::new(&validating()).unwrap();
    let max = gpu.info().limits.max_image_dimension2_d;
    let mut prepared = render::prepare(&Scene::builtin_default()).unwrap();
    prepared.width = max + 1;
    prepared.height = 1;
    let err = Renderer::new(&gpu, &prepared, ColorFormat::Unorm8)
        .err()
        .expect("refused");
    assert!(matches!(err, VkError::ImageSize { .. }), "{err:?}");
    let message = err.to_string();
    assert!(message.contains(&format!("{}x1", max + 1)), "{message}");
    assert!(message.contains("maxImageDimension2D"), "{message}");
    assert!(message.contains(&format!("1..={max}")), "{message}");
    assert!(gouraud::Error::from(err).is_bad_input());
    assert!(gpu.validation_messages().is_empty());
}

// ---------------------------------------------------------------------------------------------
// Limits: memory.

/// A 64 x 32 sphere: 65 * 33 vertices at least, each 12 bytes of position: over 16 KiB.
const SPHERE: &str = "[[object]]\nshape = \"sphere\"\nstacks = 32\nslices = 64\n";

/// A mesh beyond the largest allocation is packed into several buffers and drawn as it is
/// without the limit, byte for byte; a limit that is not a number is refused, not ignored.
/// (A limit below the image is `an_image_over_the_allocation_limit_...`; one below a
/// triangle's 36 bytes of vertices is always below the image first.)
#[test]
fn a_mesh_over_the_allocation_limit_is_drawn_in_several_buffers() {
    let (dir, existing) = scene_with_existing_output(SPHERE, &[]);
    let args = |out: &'static str| {
        [
            "render",
            "scene.toml",
            "-o",
            out,
            "--width",
            "24",
            "--height",
            "24",
        ]
    };
    let unlimited = gouraud_env(&args("whole.png"), dir.dir.path(), &[]);
    assert!(unlimited.status.success(), "{}", stderr(&unlimited));
    let limited = gouraud_env(
        &args("cut.png"),
        dir.dir.path(),
        &[("GOURAUD_MAX_ALLOCATION", Some("16384"))],
    );
    assert!(limited.status.success(), "{}", stderr(&limited));
    let (whole, cut) = (
        png(&dir.dir.path().join("whole.png")),
        png(&dir.dir.path().join("cut.png")),
    );
    assert!(
        whole == cut,
        "the mesh cut into buffers of 16 KiB draws another picture"
    );

    let out = gouraud_env(
        &args("out.png"),
        dir.dir.path(),
        &[("GOURAUD_MAX_ALLOCATION", Some("lots"))],
    );
    assert_fails(&out, 2, &["GOURAUD_MAX_ALLOCATION=lots", "number of bytes"]);
    assert_untouched(&existing);
}

/// A setting gouraud cannot use is refused naming it, before anything is drawn or written
/// (as `GOURAUD_MAX_ALLOCATION=lots` above), never taken as unset.
#[test]
fn a_setting_that_cannot_be_used_is_refused_by_name() {
    for (name, value, says) in [
        ("GOURAUD_PASS_TRIANGLES", "abc", "number of triangles"),
        ("GOURAUD_FRAMES_IN_FLIGHT", "0", "frames >= 1"),
        ("GOURAUD_NO_CULL", "yes", "1 (on) or 0 (off)"),
        (
            "GOURAUD_VALIDATION",
            "abc",
            "GOURAUD_VALIDATION must be 1 (on) or 0 (off)",
        ),
    ] {
        let (dir, existing) = scene_with_existing_output(CUBE, &[]);
        let out = quick_render(dir.dir.path(), &[(name, Some(value))]);
        let setting = format!("{name}={value}");
        let named = if name == "GOURAUD_VALIDATION" {
            // clap's message: the flag and the value, then the reason.
            "--validate"
        } else {
            setting.as_str()
        };
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        let msg = stderr(&out);
        assert!(msg.contains(named) && msg.contains(says), "{name}: {msg}");
        assert!(!msg.contains("panicked"), "{msg}");
        assert_untouched(&existing);
    }
}

#[test]
fn an_image_over_the_allocation_limit_is_refused_with_the_limit_named() {
    let (dir, existing) = scene_with_existing_output(CUBE, &[]);
    // 64 x 64 RGBA8 is 16 KiB: over a 4 KiB limit.
    let out = gouraud_env(
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--width",
            "64",
            "--height",
            "64",
        ],
        dir.dir.path(),
        &[("GOURAUD_MAX_ALLOCATION", Some("4096"))],
    );
    assert_fails(&out, 2, &["scene.toml", "target needs", "4096 bytes"]);
    assert_untouched(&existing);
}

// ---------------------------------------------------------------------------------------------
// Limits: what the scene holds.

#[test]
fn a_scene_without_lights_renders_the_ambient_term_alone() {
    let scene = "ambient = [0.8, 0.8, 0.8]\n[output]\nwidth = 32\nheight = 32\n\
                 background = [0.0, 1.0, 0.0]\n[camera]\neye = [0.0, 0.0, 5.0]\n\
                 [[object]]\nshape = \"cube\"\n\
                 material = { ka = [0.5, 0.25, 1.0], kd = [1.0, 1.0, 1.0], ks = [1.0, 1.0, 1.0], shininess = 8.0 }\n";
    let dir = write_scene(scene, &[]);
    let out = gouraud(
        &["render", "scene.toml", "-o", "out.png", "--explain"],
        dir.dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let img = png(&dir.dir.path().join("out.png"));
    // Ia * ka = (0.4, 0.2, 0.8) -> (102, 51, 204), the same over the whole cube face.
    for (x, y) in [(16, 16), (13, 13), (18, 18)] {
        assert_eq!(img.get_pixel(x, y).0, [102, 51, 204], "({x}, {y})");
    }
    assert_eq!(img.get_pixel(0, 0).0, [0, 255, 0], "background");
}

#[test]
fn a_scene_file_without_objects_is_refused() {
    // Decided (docs/reliability.md): an empty or object-less scene file is far more often a
    // mistake (a truncated or mis-generated file) than a wish for a blank image.
    for text in ["", "[[light]]\nposition = [0.0, 1.0, 0.0]\n"] {
        let (dir, existing) = scene_with_existing_output(text, &[]);
        let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
        assert_fails(&out, 2, &["scene.toml: the scene has no [[object]]"]);
        assert_untouched(&existing);
    }
}

#[test]
fn a_scene_built_in_code_without_objects_renders_the_background() {
    let mut scene = Scene::builtin_default();
    scene.objects.clear();
    scene.output.width = 16;
    scene.output.height = 8;
    scene.output.background = glam::DVec3::new(1.0, 0.6, 0.0);
    let (image, prepared) = render::render_scene(&scene, &validating()).unwrap();
    assert_eq!(prepared.triangle_count(), 0);
    assert_eq!((image.width(), image.height()), (16, 8));
    for y in 0..8 {
        for x in 0..16 {
            assert_eq!(image.get_pixel(x, y).0, [255, 153, 0]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bad meshes.

const MESH: &str = "[[object]]\nmesh = \"m.obj\"\n";
const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn an_empty_obj_is_bad_input() {
    for text in ["", "# only a comment\n\n   \n", TRIANGLE] {
        let (dir, existing) = scene_with_existing_output(MESH, &[("m.obj", text)]);
        let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
        assert_fails(&out, 2, &["m.obj: has no faces"]);
        assert_untouched(&existing);
    }
}

#[test]
fn an_obj_face_indexing_past_its_vertices_is_bad_input() {
    // Counted back from the last vertex (-4 of 3), and forward to one not defined yet.
    for (obj, line) in [
        (format!("{TRIANGLE}f -1 -2 -4\n"), "m.obj:4"),
        (
            "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n".to_string(),
            "m.obj:3",
        ),
        (format!("{TRIANGLE}vn 0 0 1\nf 1//1 2//1 3//2\n"), "m.obj:5"),
    ] {
        let (dir, existing) = scene_with_existing_output(MESH, &[("m.obj", &obj)]);
        let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
        assert_fails(&out, 2, &[line, "out of range"]);
        assert_untouched(&existing);
    }
}

#[test]
fn a_missing_mtl_warns_naming_it_and_the_obj_line_and_strict_refuses_it() {
    let obj = format!("# a mesh\nmtllib gone.mtl\n{TRIANGLE}usemtl red\nf 1 2 3\n");
    // A warning, the default material, exit 0 (as Blender, three.js and tobj go on).
    let (dir, _) = scene_with_existing_output(MESH, &[("m.obj", &obj)]);
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let msg = stderr(&out);
    assert!(
        msg.contains("gouraud: warning: ") && msg.contains("gone.mtl: cannot read"),
        "{msg}"
    );
    assert!(msg.contains("m.obj:2"), "{msg}");
    assert!(
        msg.contains("m.obj:6: usemtl red: no material library"),
        "{msg}"
    );
    let img = png(&dir.dir.path().join("out.png"));
    // No light: Ia * ka = 0.2 * 0.2 (the default material) = 10.2 / 255.
    assert_eq!(
        img.get_pixel(280, 230).0,
        [10, 10, 10],
        "drawn with the defaults"
    );
    assert_eq!(img.get_pixel(100, 100).0, [0, 0, 0], "background");
    // --strict, or strict = true in the scene: bad input, and nothing written.
    let (dir, existing) = scene_with_existing_output(MESH, &[("m.obj", &obj)]);
    let out = gouraud(
        &["render", "scene.toml", "-o", "out.png", "--strict"],
        dir.dir.path(),
    );
    assert_fails(&out, 2, &["gone.mtl: cannot read", "m.obj:2", "strict"]);
    assert_untouched(&existing);
    let strict = format!("strict = true\n{MESH}");
    let (dir, existing) = scene_with_existing_output(&strict, &[("m.obj", &obj)]);
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert_fails(&out, 2, &["gone.mtl: cannot read", "m.obj:2"]);
    assert_untouched(&existing);
    // Only the missing library is a warning; one that is there but wrong stays an error.
    let (dir, existing) = scene_with_existing_output(
        MESH,
        &[
            ("m.obj", &obj.replace("gone", "bad")),
            ("bad.mtl", "Kd 1 1\n"),
        ],
    );
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert_fails(&out, 2, &["bad.mtl:1", "Kd needs 3 numbers"]);
    assert_untouched(&existing);
}

/// A sparse file of 2 GiB: no disk space, and reading it would take seconds and 2 GiB of memory.
fn sparse_file(path: &Path, len: u64) {
    let file = std::fs::File::create(path).unwrap();
    file.set_len(len).unwrap();
}

#[test]
fn two_gigabyte_inputs_are_refused_at_once_without_being_read() {
    const TWO_GIB: u64 = 2 << 30;
    let cases: [(&str, &str, &str, &[&str]); 3] = [
        (
            MESH,
            "m.obj",
            "",
            &[
                "scene.toml: object[0].mesh = \"m.obj\": cannot read: is 2147483648 bytes (2 GiB)",
                "1 GiB",
                "OBJ",
            ],
        ),
        (
            "",
            "scene.toml",
            "",
            &[
                "scene.toml: cannot read: is 2147483648 bytes",
                "16 MiB",
                "scene file",
            ],
        ),
        (
            MESH,
            "big.mtl",
            "mtllib big.mtl\n",
            &[
                "big.mtl: cannot read: is 2147483648 bytes",
                "64 MiB",
                "material library",
            ],
        ),
    ];
    for (scene, sparse, obj_head, needles) in cases {
        let obj = format!("{obj_head}{TRIANGLE}f 1 2 3\n");
        let (dir, existing) = scene_with_existing_output(scene, &[("m.obj", &obj)]);
        sparse_file(&dir.dir.path().join(sparse), TWO_GIB);
        let started = Instant::now();
        let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
        let took = started.elapsed();
        assert_fails(&out, 2, needles);
        assert_untouched(&existing);
        // Reading 2 GiB would take seconds; the size check takes none. The bound is loose
        // for a loaded machine: it is the difference between reading and not.
        assert!(took < Duration::from_secs(10), "{sparse}: took {took:?}");
    }
}

#[test]
fn inputs_that_are_not_files_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    // An endless device is cut off at the scene-file limit; a folder is named as one; a scene
    // that is not UTF-8 says so.
    std::fs::write(dir.path().join("latin1.toml"), b"# caf\xe9\n[[object]]\n").unwrap();
    std::fs::create_dir(dir.path().join("folder.obj")).unwrap();
    std::fs::write(
        dir.path().join("folder.toml"),
        "[[object]]\nmesh = \"folder.obj\"\n",
    )
    .unwrap();
    for (scene, needles) in [
        (
            "/dev/zero",
            &["/dev/zero", "holds more than 16777216 bytes"][..],
        ),
        ("latin1.toml", &["latin1.toml", "not UTF-8", "offset 5"][..]),
        (
            "folder.toml",
            &["folder.toml: object[0].mesh = \"folder.obj\": cannot read: is a directory"][..],
        ),
        (".", &["is a directory"][..]),
    ] {
        let out = gouraud(&["render", scene, "-o", "out.png"], dir.path());
        assert_fails(&out, 2, needles);
    }
    assert!(!dir.path().join("out.png").exists());
}

// ---------------------------------------------------------------------------------------------
// Faults of the machine: exit status 1, existing output untouched.

fn quick_render(cwd: &Path, env: &[(&str, Option<&str>)]) -> Output {
    gouraud_env(
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--width",
            "8",
            "--height",
            "8",
        ],
        cwd,
        env,
    )
}

#[test]
fn no_vulkan_loader_is_a_machine_failure_naming_the_library() {
    let (dir, existing) = scene_with_existing_output(CUBE, &[]);
    let not_a_library = dir.dir.path().join("not-a-library.so");
    std::fs::write(&not_a_library, "this is text, not ELF\n").unwrap();
    let not_a_library = not_a_library.display().to_string();
    for library in ["/nonexistent/libvulkan.so.1", &not_a_library] {
        let env = [("GOURAUD_VULKAN_LIBRARY", Some(library))];
        let out = quick_render(dir.dir.path(), &env);
        assert_fails(
            &out,
            1,
            &[
                "no Vulkan loader found",
                library,
                "apt-get install libvulkan1",
            ],
        );
        assert_untouched(&existing);
        let out = gouraud_env(&["info"], dir.dir.path(), &env);
        assert_fails(&out, 1, &["no Vulkan loader found", library]);
    }
}

#[test]
fn the_vulkan_loader_can_be_named() {
    // The system's loader, named explicitly, works as the default does.
    let candidates = [
        "/usr/lib/x86_64-linux-gnu/libvulkan.so.1",
        "/usr/lib/aarch64-linux-gnu/libvulkan.so.1",
        "/usr/lib64/libvulkan.so.1",
        "/usr/lib/libvulkan.so.1",
    ];
    let library = candidates
        .iter()
        .find(|p| Path::new(p).exists())
        .unwrap_or_else(|| panic!("no libvulkan.so.1 in {candidates:?}"));
    let dir = write_scene(CUBE, &[]);
    let out = quick_render(dir.dir.path(), &[("GOURAUD_VULKAN_LIBRARY", Some(library))]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(png(&dir.dir.path().join("out.png")).dimensions(), (8, 8));
}

#[test]
fn no_vulkan_driver_is_a_machine_failure() {
    let (dir, existing) = scene_with_existing_output(CUBE, &[]);
    for var in ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"] {
        let out = quick_render(
            dir.dir.path(),
            &[
                ("VK_ICD_FILENAMES", None),
                ("VK_DRIVER_FILES", None),
                (var, Some("/nonexistent/icd.json")),
            ],
        );
        assert_fails(&out, 1, &["no usable Vulkan device", "mesa-vulkan-drivers"]);
        assert_untouched(&existing);
    }
}

#[test]
fn an_output_that_cannot_be_created_is_a_machine_failure() {
    let dir = write_scene(CUBE, &[]);
    std::fs::write(dir.dir.path().join("file.txt"), "a file, not a folder\n").unwrap();
    std::fs::create_dir(dir.dir.path().join("folder")).unwrap();
    std::fs::write(dir.dir.path().join("folder/keep"), PREVIOUS).unwrap();
    // Tests run as root here, so a read-only folder would not stop the write: a path under a
    // regular file, /proc, and an existing folder cannot be written by anyone.
    for (output, needles) in [
        (
            "file.txt/out.png",
            &["file.txt/out.png: cannot write", "Not a directory"][..],
        ),
        (
            "/proc/gouraud-out.png",
            &["/proc/gouraud-out.png: cannot write"][..],
        ),
        ("folder", &["folder: cannot write: is a directory"][..]),
    ] {
        let out = gouraud(
            &[
                "render",
                "scene.toml",
                "-o",
                output,
                "--width",
                "8",
                "--height",
                "8",
            ],
            dir.dir.path(),
        );
        assert_fails(&out, 1, needles);
    }
    assert_eq!(
        std::fs::read_to_string(dir.dir.path().join("file.txt")).unwrap(),
        "a file, not a folder\n"
    );
    assert_eq!(names_in(&dir.dir.path().join("folder")), ["keep"]);
    assert_untouched(&dir.dir.path().join("folder/keep"));
}

/// A 64 KiB tmpfs, unmounted when dropped. None where mounting is not allowed (not root, or
/// a container without CAP_SYS_ADMIN).
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    fn mount() -> Option<SmallDisk> {
        let dir = tempfile::tempdir().ok()?;
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(dir.path())
            .stderr(std::process::Stdio::null())
            .status()
            .ok()?;
        status.success().then_some(SmallDisk { dir })
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Writes a filler file until the disk refuses more.
    fn fill(&self) {
        use std::io::Write;
        let mut filler = std::fs::File::create(self.path().join("filler")).unwrap();
        let chunk = [0xA5u8; 4096];
        let mut written = 0;
        loop {
            match filler.write(&chunk) {
                Ok(0) | Err(_) => break,
                Ok(n) => written += n,
            }
            assert!(written <= 1 << 20, "a 64 KiB disk took 1 MiB");
        }
        let _ = filler.sync_all();
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

#[test]
fn a_full_disk_is_a_machine_failure_that_leaves_the_existing_file_untouched() {
    let Some(disk) = SmallDisk::mount() else {
        eprintln!("SKIPPED: cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)");
        return;
    };
    let out_path = disk.path().join("out.png");
    std::fs::write(&out_path, PREVIOUS).unwrap();
    disk.fill();
    let dir = write_scene(CUBE, &[]);
    let target = out_path.display().to_string();
    let render = || {
        gouraud(
            &[
                "render",
                "scene.toml",
                "-o",
                &target,
                "--width",
                "64",
                "--height",
                "64",
            ],
            dir.dir.path(),
        )
    };
    let out = render();
    assert_fails(
        &out,
        1,
        &[&format!("{target}: cannot write"), "No space left"],
    );
    assert_untouched(&out_path);
    assert_eq!(names_in(disk.path()), ["filler", "out.png"]);

    // With no existing file, nothing at all is left behind.
    std::fs::remove_file(&out_path).unwrap();
    disk.fill();
    let out = render();
    assert_fails(&out, 1, &["No space left"]);
    assert_eq!(names_in(disk.path()), ["filler"]);

    // Once there is room, the same command succeeds: the failure was the disk's.
    std::fs::remove_file(disk.path().join("filler")).unwrap();
    let out = render();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(png(&out_path).dimensions(), (64, 64));
}

// ---------------------------------------------------------------------------------------------
// Regressions found by fuzzing (fuzz/regressions/, docs/reliability.md).

/// A sphere lit from +x: its left half faces away from the light.
fn side_lit_sphere(light: &str, material: &str) -> String {
    format!(
        "ambient = [0.5, 0.5, 0.5]\n[output]\nwidth = 64\nheight = 64\n\
         [[light]]\nposition = [100.0, 0.0, 0.0]\ncolor = {light}\n\
         [[object]]\nshape = \"sphere\"\nmaterial = {{ ka = [0.4, 0.4, 0.4], {material} }}\n"
    )
}

#[test]
fn a_colour_beyond_float32_is_refused_naming_the_key() {
    // Found by scene_parse: light[0].color = [1.1e93, 1, 0] parsed (finite in f64), became
    // infinity in the float32 frame block, and inf * 0 = NaN drew the whole sphere black.
    for (light, material, key) in [
        (
            "[1.1e93, 1.0, 0.0]",
            "kd = [1.0, 1.0, 1.0]",
            "light[0].color",
        ),
        (
            "[1.0, 1.0, 1.0]",
            "kd = [1.0, 1e16, 1.0]",
            "object[0].material.kd",
        ),
        (
            "[1.0, 1.0, 1.0]",
            "shininess = 1e300",
            "object[0].material.shininess",
        ),
    ] {
        let (dir, existing) = scene_with_existing_output(&side_lit_sphere(light, material), &[]);
        let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
        assert_fails(&out, 2, &["scene.toml:", key, "must be <= 1e15", "float32"]);
        assert_untouched(&existing);
    }
    // The same bound holds for an MTL's constants.
    let obj = format!("mtllib m.mtl\n{TRIANGLE}usemtl hot\nf 1 2 3\n");
    let (dir, existing) = scene_with_existing_output(
        MESH,
        &[("m.obj", &obj), ("m.mtl", "newmtl hot\nKd 1e20 1 1\n")],
    );
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert_fails(&out, 2, &["m.mtl:2", "Kd needs values in 0..=1e15"]);
    assert_untouched(&existing);
}

#[test]
fn vertices_that_overflow_float32_once_transformed_are_refused() {
    // Found by the harness's shader-arithmetic check: view * model was checked entry by
    // entry, but a cube scaled by 2e38 and rotated has vertices at 2e38 * (1 + sqrt 2) in eye
    // space, beyond float32: the GPU drew whatever infinity gave.
    let (dir, existing) = scene_with_existing_output(
        "[[object]]\nshape = \"cube\"\nscale = [2e38, 2e38, 2e38]\nrotate = [45.0, 45.0, 0.0]\n",
        &[],
    );
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert_fails(
        &out,
        2,
        &[
            "scene.toml: cannot draw: object[0]",
            "overflow float32 once transformed",
        ],
    );
    assert_untouched(&existing);
    // At 1e38, unrotated, every term stays below float32's 3.4e38: drawn.
    let dir = write_scene(
        "[[object]]\nshape = \"cube\"\nscale = [1e38, 1e38, 1e38]\n",
        &[],
    );
    let out = gouraud(
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--width",
            "8",
            "--height",
            "8",
        ],
        dir.dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn the_brightest_colours_allowed_still_draw_the_unlit_side_at_ambient() {
    // At the bound every product stays finite: the lit half saturates to white and the half
    // facing away keeps exactly I_a * ka = 0.5 * 0.4 = 0.2 -> 51 (no NaN anywhere).
    let scene = side_lit_sphere(
        "[1e15, 1e15, 1e15]",
        "kd = [1e15, 1e15, 1e15], ks = [1e15, 1e15, 1e15], shininess = 1e15",
    );
    let dir = write_scene(&scene, &[]);
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let img = png(&dir.dir.path().join("out.png"));
    assert_eq!(img.get_pixel(16, 32).0, [51, 51, 51], "unlit half");
    assert_eq!(img.get_pixel(48, 32).0, [255, 255, 255], "lit half");
    assert_eq!(img.get_pixel(1, 1).0, [0, 0, 0], "background");
}

// ---------------------------------------------------------------------------------------------
// The fuzz targets' harness, in the ordinary test suite.

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz")
}

/// Every file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/`.
fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    for folder in ["corpus", "regressions"] {
        let dir = fuzz_dir().join(folder).join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            files.push((path, bytes));
        }
    }
    files.sort();
    files
}

/// Runs `check` on `input`; on a panic, saves the input and fails naming the file.
fn run_input(target: &str, name: &str, input: &[u8], check: Check) {
    let result = std::panic::catch_unwind(|| check(input));
    if result.is_err() {
        let saved = std::env::temp_dir().join(format!("gouraud-{target}-{name}.crash"));
        std::fs::write(&saved, input).unwrap();
        panic!(
            "{target}: input {name} fails the harness (saved to {}): {:?}",
            saved.display(),
            String::from_utf8_lossy(input)
        );
    }
}

/// A fuzz target's check of one input.
type Check = fn(&[u8]);

const TARGETS: [(&str, Check); 5] = [
    ("scene_parse", harness::scene),
    ("obj_load", harness::obj),
    ("ply_load", harness::ply),
    ("stl_load", harness::stl),
    ("gltf_load", harness::gltf),
];

#[test]
fn the_fuzz_corpus_and_regressions_pass_the_harness() {
    for (target, check) in TARGETS {
        let files = corpus(target);
        assert!(files.len() >= 5, "{target}: seed corpus missing: {files:?}");
        for (path, bytes) in files {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            run_input(target, &name, &bytes, check);
        }
    }
    harness::remove_scratch();
}

/// SplitMix64: a small, deterministic generator, so that a failure here reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that tend to reach edge cases of both formats.
const TOKENS: &[&str] = &[
    "0",
    "-1",
    "1e309",
    "-0",
    "nan",
    "inf",
    "1e-320",
    "340282366920938463463374607431768211456",
    "9223372036854775808",
    "\n",
    " ",
    "/",
    "//",
    "f ",
    "v ",
    "vn ",
    "l ",
    "mtllib m.mtl\n",
    "usemtl ",
    "newmtl m\n",
    "Kd ",
    "Ns ",
    "\0",
    "[[object]]\n",
    "[[light]]\n",
    "=",
    "[",
    "]",
    "\"",
    "shape = \"sphere\"\n",
    "scale = [0, 0, 0]\n",
    "far = 1e308\n",
    "fovy = 179.9999\n",
    "position = [1e300, 0, 0]\n",
    "color = [1e300, 1, 1]\n",
    "ambient = [1e300, 1, 1]\n",
    "stacks = 65536\n",
    "eye = [0, 0, 0]\n",
    "up = [0, 0, 1]\n",
    "\r\n",
    " # ",
    " \\\n",
    "s off\n",
    "\u{a0}",
    "\u{feff}",
    "é",
    // PLY, STL, glTF.
    "element vertex 4294967295\n",
    "element face 3\n",
    "property double nx\n",
    "property list uint uint vertex_indices\n",
    "property uchar red\n",
    "end_header\n",
    "format binary_big_endian 1.0\n",
    "facet normal 0 0 0\n",
    "outer loop\n",
    "vertex 1e38 1e38 1e38\n",
    "endloop\nendfacet\n",
    "endsolid\n",
    "\"count\": 4294967295",
    "\"byteStride\": 252",
    "\"byteOffset\": 9007199254740993",
    "\"mode\": 5",
    "\"children\": [0]",
    "\"sparse\": {}",
    "\u{ff}\u{ff}\u{ff}\u{7f}",
];

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut data = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(data.len() + 1);
        match rng.below(5) {
            0 if !data.is_empty() => {
                let i = rng.below(data.len());
                data[i] ^= 1 << rng.below(8);
            }
            1 if !data.is_empty() => {
                let end = (at + 1 + rng.below(16)).min(data.len());
                data.drain(at.min(end)..end);
            }
            2 => {
                let token = TOKENS[rng.below(TOKENS.len())].as_bytes();
                data.splice(at..at, token.iter().copied());
            }
            3 if !data.is_empty() => {
                // Duplicate a slice (repeats lines, faces, tables).
                let start = rng.below(data.len());
                let end = (start + 1 + rng.below(64)).min(data.len());
                let copy = data[start..end].to_vec();
                data.splice(at..at, copy);
            }
            _ => data.insert(at, rng.next() as u8),
        }
    }
    data
}

#[test]
fn mutated_inputs_keep_the_harness_promises() {
    // GOURAUD_FUZZ_ITERATIONS=100000 for a longer run; the default keeps `cargo test` short.
    let iterations: usize = std::env::var("GOURAUD_FUZZ_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    for (target, check) in TARGETS {
        let seeds: Vec<Vec<u8>> = corpus(target).into_iter().map(|(_, b)| b).collect();
        let mut rng = Rng(0x6F75_7261_7564 ^ target.len() as u64);
        for i in 0..iterations {
            let seed = &seeds[rng.below(seeds.len())];
            let input = mutate(&mut rng, seed);
            run_input(target, &format!("mutation-{i}"), &input, check);
        }
    }
    harness::remove_scratch();
}
