//! The `gouraud` command as a user runs it: exit statuses, messages, files on disk.

mod common;

use common::{gouraud, stderr, write_scene};

#[test]
fn render_with_no_scene_writes_the_default_scene_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(
        &[
            "render",
            "-o",
            "default.png",
            "--width",
            "96",
            "--height",
            "64",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("validation"), "{}", stderr(&out));
    let img = image::open(dir.path().join("default.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), (96, 64));
    // Only the final file is left: no temporary beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

fn assert_bad_input(scene: &str, files: &[(&str, &str)], must_name: &str) {
    let dir = write_scene(scene, files);
    let existing = dir.dir.path().join("out.png");
    std::fs::write(&existing, b"previous contents").unwrap();
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit status for bad input; stderr: {}",
        stderr(&out)
    );
    let msg = stderr(&out);
    assert!(
        msg.contains(must_name),
        "message names '{must_name}': {msg}"
    );
    assert!(
        msg.contains("scene.toml") || msg.contains(".obj"),
        "message names the file: {msg}"
    );
    assert_eq!(
        std::fs::read(&existing).unwrap(),
        b"previous contents",
        "existing output untouched"
    );
    let names: Vec<_> = std::fs::read_dir(dir.dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        names.iter().all(|n| !n.to_string_lossy().contains(".tmp")),
        "no temporary left: {names:?}"
    );
}

const OBJECT: &str = "[[object]]\nshape = \"cube\"\n";

#[test]
fn an_unknown_key_is_bad_input_that_names_the_key() {
    assert_bad_input(&format!("[camera]\nfov = 45.0\n{OBJECT}"), &[], "fov");
}

#[test]
fn a_non_finite_number_is_bad_input() {
    assert_bad_input(
        &format!("[camera]\nfovy = nan\n{OBJECT}"),
        &[],
        "camera.fovy",
    );
}

#[test]
fn an_out_of_range_number_is_bad_input() {
    assert_bad_input(
        &format!("[output]\nwidth = 0\n{OBJECT}"),
        &[],
        "output.width",
    );
}

#[test]
fn a_missing_mesh_is_bad_input_that_names_the_file() {
    assert_bad_input("[[object]]\nmesh = \"nowhere.obj\"\n", &[], "nowhere.obj");
}

#[test]
fn a_bad_obj_line_is_bad_input_that_names_the_line() {
    assert_bad_input(
        "[[object]]\nmesh = \"bad.obj\"\n",
        &[("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")],
        "bad.obj:4",
    );
}

#[test]
fn a_missing_scene_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(&["render", "absent.toml", "-o", "out.png"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("absent.toml"));
    assert!(!dir.path().join("out.png").exists());
}

#[test]
fn bad_overrides_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["render", "--width", "0", "-o", "o.png"][..],
        &["render", "--terms", "ambient,glow", "-o", "o.png"][..],
        &["render", "--mode", "wireframe", "-o", "o.png"][..],
    ] {
        let out = gouraud(args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
    assert!(!dir.path().join("o.png").exists());
}

#[test]
fn an_unwritable_output_is_a_runtime_failure() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(
        &[
            "render",
            "-o",
            "no/such/dir/out.png",
            "--width",
            "8",
            "--height",
            "8",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("out.png"));
}

/// `gouraud render` of the built-in scene at 16x16 with `option value` and `--explain`: what
/// it printed.
fn explain(option: &str, value: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "render",
        option,
        value,
        "--explain",
        "-o",
        "e.png",
        "--width",
        "16",
        "--height",
        "16",
    ];
    let out = gouraud(&args, dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn explain_says_what_an_ambient_only_scene_leaves_out() {
    let text = explain("--terms", "ambient");
    assert!(text.contains("evaluated: [ambient]"), "{text}");
    assert!(
        text.contains("normals not allocated") || text.contains("normals: none"),
        "{text}"
    );
    assert!(text.contains("lit_a--_0_smooth"), "{text}");
    assert!(
        text.contains("light[0]"),
        "the unused light is named: {text}"
    );
}

#[test]
fn explain_says_whether_the_files_own_normals_are_read() {
    for (normals, read) in [("vertex", false), ("face", false), ("file", true)] {
        let text = explain("--normals", normals);
        assert!(text.contains("normals: "), "{text}");
        assert_eq!(
            !text.contains("own normals are left out"),
            read,
            "{normals}: {text}"
        );
    }
}

#[test]
fn info_lists_lavapipe() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(&["info"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("llvmpipe") || text.contains("device 0"),
        "{text}"
    );
}

/// `gouraud info` lists the extensions it enables: portability enumeration wherever the loader
/// offers it (so that MoltenVK would be listed), the portability subset on each device that
/// offers it, provoking-vertex control where the device has provokingVertexLast. What is
/// offered is asked of the loader here, through ash, not of gouraud.
#[test]
fn info_lists_the_extensions_enabled_as_the_loader_offers_them() {
    use ash::vk;
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(&["info"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let listed = |prefix: &str, from: &str| -> Vec<String> {
        let line = from
            .lines()
            .map(str::trim)
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no '{prefix}' line in: {text}"));
        line.split(", ").map(|s| s.trim().to_string()).collect()
    };

    // SAFETY: the system's loader, kept loaded for the test; plain queries.
    let entry = unsafe { ash::Entry::load() }.expect("a Vulkan loader");
    let offered = unsafe { entry.enumerate_instance_extension_properties(None) }.unwrap();
    let enumeration = c"VK_KHR_portability_enumeration";
    let loader_offers = offered
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(enumeration));
    let instance_extensions = listed("instance extensions enabled: ", &text);
    eprintln!("loader offers portability enumeration: {loader_offers}; {instance_extensions:?}");
    assert_eq!(
        instance_extensions.contains(&"VK_KHR_portability_enumeration".to_string()),
        loader_offers,
        "{text}"
    );

    // The devices as the loader lists them to an instance made the same way.
    let names = [enumeration.as_ptr()];
    let mut info = vk::InstanceCreateInfo::default();
    if loader_offers {
        info = info
            .enabled_extension_names(&names)
            .flags(vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR);
    }
    let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_1);
    let info = info.application_info(&app);
    // SAFETY: a valid create info; the instance is destroyed below.
    let instance = unsafe { entry.create_instance(&info, None) }.unwrap();
    let physicals = unsafe { instance.enumerate_physical_devices() }.unwrap();
    assert!(!physicals.is_empty());
    for (i, &physical) in physicals.iter().enumerate() {
        // SAFETY: queries on a live instance and its device.
        let (name, offers) = unsafe {
            let props = instance.get_physical_device_properties(physical);
            let name = props
                .device_name_as_c_str()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let exts = instance
                .enumerate_device_extension_properties(physical)
                .unwrap();
            let offers =
                |n: &std::ffi::CStr| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(n));
            let mut pv = vk::PhysicalDeviceProvokingVertexFeaturesEXT::default();
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut pv);
            if offers(c"VK_EXT_provoking_vertex") {
                instance.get_physical_device_features2(physical, &mut f2);
            }
            (
                name,
                [
                    (
                        "VK_KHR_portability_subset",
                        offers(c"VK_KHR_portability_subset"),
                    ),
                    (
                        "VK_EXT_provoking_vertex",
                        pv.provoking_vertex_last == vk::TRUE,
                    ),
                ],
            )
        };
        let block = text
            .split(&format!("device {i}: "))
            .nth(1)
            .unwrap_or_else(|| panic!("no device {i} in: {text}"));
        assert!(block.starts_with(&name), "device {i} is {name}: {text}");
        let block = block.split("\ndevice ").next().unwrap();
        let enabled = listed("device extensions enabled: ", block);
        for (extension, expected) in offers {
            assert_eq!(
                enabled.iter().any(|e| e.starts_with(extension)),
                expected,
                "{name}: {extension}: {text}"
            );
        }
        assert_eq!(
            block.contains("portability subset: yes"),
            offers[0].1,
            "{text}"
        );
    }
    // SAFETY: nothing was made from the instance.
    unsafe { instance.destroy_instance(None) };
}

#[test]
fn an_unknown_device_name_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(
        &["render", "--device", "no-such-gpu", "-o", "x.png"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("no-such-gpu"));
}

#[test]
fn decompose_writes_each_term_and_they_sum_to_the_final_image() {
    // Two lights, moderate intensities: nothing clamps, so the parts must add up.
    let scene = r#"
ambient = [0.1, 0.1, 0.1]
[output]
width = 64
height = 64
[[light]]
position = [2.0, 2.0, 2.0]
color = [0.4, 0.4, 0.4]
[[light]]
position = [-2.0, 0.5, 1.0]
space = "camera"
color = [0.2, 0.3, 0.4]
[[object]]
shape = "sphere"
stacks = 12
slices = 24
material = { ka = [0.5, 0.5, 0.5], kd = [0.6, 0.5, 0.4], ks = [0.4, 0.4, 0.4], shininess = 20.0 }
"#;
    let dir = write_scene(scene, &[]);
    let out = gouraud(
        &["render", "scene.toml", "-o", "r.png", "--decompose"],
        dir.dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let load = |name: &str| image::open(dir.dir.path().join(name)).unwrap().to_rgb8();
    let final_image = load("r.png");
    let parts: Vec<_> = [
        "r.ambient.png",
        "r.light0.diffuse.png",
        "r.light0.specular.png",
        "r.light1.diffuse.png",
        "r.light1.specular.png",
    ]
    .iter()
    .map(|n| load(n))
    .collect();
    let mut compared = 0;
    for (i, px) in final_image.as_raw().iter().enumerate() {
        if *px == 255 {
            continue; // clamped: the sum may exceed it
        }
        let sum: i32 = parts.iter().map(|p| p.as_raw()[i] as i32).sum();
        // Each part is rounded to 8 bits on its own: up to 1/2 level each.
        assert!(
            (sum - *px as i32).abs() <= 3,
            "pixel byte {i}: parts sum to {sum}, final {px}"
        );
        compared += 1;
    }
    assert!(compared > 3000);
    // Each part is what it says: the diffuse of light 0 has no highlight where its specular
    // peaks, and the specular images are black outside the highlights.
    let spec = &parts[2];
    assert!(spec.as_raw().iter().filter(|v| **v == 0).count() > spec.as_raw().len() / 2);
}

/// A scene whose objects together hold more indices than one 32-bit index buffer can address
/// is bad input, refused before any mesh is generated: 11 spheres of 2^26 quads are 11 x 2^27
/// triangles, 4.4e9 indices, past 2^32 - 1 at the eleventh.
#[test]
fn a_scene_beyond_32_bit_indices_is_bad_input_naming_the_object_and_the_limit() {
    let sphere = "[[object]]\nshape = \"sphere\"\nstacks = 8192\nslices = 8192\n";
    let scene = format!(
        "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
         fovy = 40.0\n\n{}",
        sphere.repeat(11)
    );
    let started = std::time::Instant::now();
    assert_bad_input(&scene, &[], "object[10]");
    let dir = write_scene(&scene, &[]);
    let out = gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path());
    let msg = stderr(&out);
    assert!(msg.contains("4294967295"), "names the limit: {msg}");
    assert!(msg.contains("32-bit indices"), "says why: {msg}");
    // Refused from the shapes' sizes, before generating 1.4 billion triangles.
    assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
}

/// `gouraud ... | head -1`: the reader closes the pipe after the first line; gouraud must end
/// as Unix tools do (SIGPIPE, or an ordinary exit), never by a panic (exit status 101).
#[cfg(unix)]
#[test]
fn a_closed_stdout_pipe_is_no_panic() {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    // Sixty-four probed pixels print well over the pipe's 64 KiB buffer, so gouraud is still
    // writing when the reader goes.
    let mut args = vec!["probe".to_string()];
    for i in 0..64 {
        args.push("--pixel".into());
        args.push(format!("{},{}", 150 + i * 3, 150 + (i % 8) * 25));
    }
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(&args)
        .current_dir(dir.path())
        .env("GOURAUD_VALIDATION", "1")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 1];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("panicked"),
        "gouraud panicked on a closed pipe: {stderr}"
    );
    assert_ne!(output.status.code(), Some(101), "{stderr}");
    assert!(
        output.status.success() || output.status.signal() == Some(libc::SIGPIPE),
        "{:?}: {stderr}",
        output.status
    );
}
