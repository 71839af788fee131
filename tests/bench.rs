//! `gouraud bench` and batch rendering (`render --turntable`, `--shard`), as a user runs them,
//! with the validation layer on; and the batch renderer's culled frames against plain ones.

mod common;

use std::path::Path;

use common::{gouraud, stderr, validating, write_scene};
use glam::DVec3;
use gouraud::render::{self, BatchOptions, BatchRenderer, PassSplit, Renderer};
use gouraud::scene::{Camera, Scene};
use gouraud::vk::{ColorFormat, Gpu};

/// A sphere of 8 stacks x 12 slices and a cube, lit, smooth, 96 x 64.
const BENCH_SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 96
height = 64
[camera]
eye = [0.0, 1.0, 5.0]
[[light]]
position = [2.0, 3.0, 4.0]
[[object]]
shape = "sphere"
stacks = 8
slices = 12
translate = [-1.0, 0.0, 0.0]
material = { kd = [0.8, 0.2, 0.2], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
[[object]]
shape = "cube"
translate = [1.2, 0.0, 0.0]
scale = [0.5, 0.5, 0.5]
"#;

#[test]
fn bench_json_has_every_field_with_sane_values() {
    let dir = write_scene(BENCH_SCENE, &[]);
    let out = gouraud(
        &["bench", "scene.toml", "--frames", "5", "--json"],
        dir.dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    assert_eq!(stdout.lines().count(), 1, "one line: {stdout}");
    let json: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    let number = |k: &str| {
        json.get(k)
            .and_then(serde_json::Value::as_f64)
            .unwrap_or_else(|| panic!("{k}: {:?} in {stdout}", json.get(k)))
    };
    for k in [
        "setup_s",
        "first_frame_s",
        "frame_median_s",
        "frame_min_s",
        "gpu_median_s",
        "encode_s",
        "load_s",
        "floor_median_s",
    ] {
        let v = number(k);
        assert!(v.is_finite() && v > 0.0 && v < 60.0, "{k} = {v}");
    }
    assert!(number("frame_min_s") <= number("frame_median_s"));
    // The device time of a frame is part of its wall time (with a little slack for clocks).
    assert!(number("gpu_median_s") <= number("frame_median_s") * 1.5 + 1e-3);
    // 2 * slices * (stacks - 1) for the sphere, 6 faces x 2 for the cube.
    assert_eq!(number("triangles"), (2 * 12 * 7 + 12) as f64);
    assert_eq!(number("width"), 96.0);
    assert_eq!(number("height"), 64.0);
    assert_eq!(number("frames"), 5.0);
    let rss = number("peak_rss_bytes");
    assert!(
        rss > 1e6 && rss < 8e9 && rss.fract() == 0.0,
        "peak_rss_bytes = {rss}"
    );
    if cfg!(target_os = "linux") {
        let faults = number("page_faults_per_frame");
        assert!(
            faults >= 0.0 && faults.is_finite(),
            "page_faults_per_frame = {faults}"
        );
    }
    assert_eq!(
        json.get("floor_variant")
            .and_then(serde_json::Value::as_str),
        Some("lit_---_0_smooth")
    );
    assert!(!stderr(&out).contains("validation"), "{}", stderr(&out));
}

/// A scene that exercises what the batch path changes: several objects (one mirrored, one
/// scaled non-uniformly), meshes large enough to be cut into several clusters, a target off
/// the origin.
fn turntable_scene(mode: &str, eye: DVec3) -> String {
    format!(
        r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 80
height = 60
background = [0.1, 0.1, 0.2]
[camera]
eye = [{}, {}, {}]
target = [0.25, 0.0, -0.5]
up = [0.0, 1.0, 0.0]
fovy = 50.0
[shading]
mode = "{mode}"
normals = "vertex"
[[light]]
position = [2.0, 3.0, 2.0]
[[light]]
position = [-1.0, 0.5, 0.0]
space = "camera"
color = [0.5, 0.4, 0.9]
[[object]]
shape = "sphere"
stacks = 30
slices = 40
translate = [0.25, 0.0, -0.5]
scale = [1.0, 0.7, 0.9]
material = {{ kd = [0.7, 0.5, 0.3], ks = [0.8, 0.8, 0.8], shininess = 30.0 }}
[[object]]
shape = "sphere"
stacks = 12
slices = 16
translate = [1.5, 0.3, -0.2]
scale = [-0.4, 0.4, 0.4]
rotate = [10.0, 20.0, 0.0]
[[object]]
shape = "cube"
translate = [-1.2, -0.3, -0.4]
scale = [0.3, 0.3, 0.3]
"#,
        eye.x, eye.y, eye.z
    )
}

/// The eye, rotated about the vertical line through the target by k quarter turns
/// (counter-clockwise seen from above: x goes to -z), worked out here exactly: a quarter turn
/// about +y maps (x, y, z) to (z, y, -x).
fn eye_after_quarter_turns(eye: DVec3, target: DVec3, k: usize) -> DVec3 {
    let mut v = eye - target;
    for _ in 0..k {
        v = DVec3::new(v.z, v.y, -v.x);
    }
    target + v
}

const EYE: DVec3 = DVec3::new(0.75, 0.8, 2.5);
const TARGET: DVec3 = DVec3::new(0.25, 0.0, -0.5);

fn read_png(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

fn sorted_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn check_turntable_matches_plain_renders(mode: &str) {
    let dir = write_scene(&turntable_scene(mode, EYE), &[]);
    let root = dir.dir.path();
    let out = gouraud(
        &[
            "render",
            "scene.toml",
            "--turntable",
            "4",
            "-o",
            "frames/%04d.png",
        ],
        root,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        sorted_names(&root.join("frames")),
        ["0000.png", "0001.png", "0002.png", "0003.png"]
    );
    for k in 0..4 {
        let eye = eye_after_quarter_turns(EYE, TARGET, k);
        let scene = root.join(format!("turned{k}.toml"));
        std::fs::write(&scene, turntable_scene(mode, eye)).unwrap();
        let plain = format!("plain{k}.png");
        let out = gouraud(&["render", scene.to_str().unwrap(), "-o", &plain], root);
        assert!(out.status.success(), "{}", stderr(&out));
        let frame = read_png(&root.join(format!("frames/{k:04}.png")));
        let expected = read_png(&root.join(&plain));
        let differing = frame
            .pixels()
            .zip(expected.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differing, 0, "{mode} frame {k}: {differing} pixels differ");
        // Not vacuous: the views differ from one another.
        if k > 0 {
            assert_ne!(frame, read_png(&root.join("frames/0000.png")), "frame {k}");
        }
    }
    // The unrotated scene rendered plainly is frame 0 (the scene file as written).
    let out = gouraud(&["render", "scene.toml", "-o", "as_written.png"], root);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        read_png(&root.join("as_written.png")),
        read_png(&root.join("frames/0000.png"))
    );
}

#[test]
fn turntable_frames_equal_plain_renders_of_the_rotated_eye_smooth() {
    check_turntable_matches_plain_renders("smooth");
}

#[test]
fn turntable_frames_equal_plain_renders_of_the_rotated_eye_flat() {
    // Flat shading shows each triangle's last vertex: the reordering must keep it last.
    check_turntable_matches_plain_renders("flat");
}

#[test]
fn a_shard_renders_every_nth_frame_from_its_index() {
    let dir = write_scene(&turntable_scene("smooth", EYE), &[]);
    let root = dir.dir.path();
    let all = gouraud(
        &[
            "render",
            "scene.toml",
            "--turntable",
            "4",
            "-o",
            "all/%d.png",
        ],
        root,
    );
    assert!(all.status.success(), "{}", stderr(&all));
    let shard = gouraud(
        &[
            "render",
            "scene.toml",
            "--turntable",
            "4",
            "--shard",
            "1/2",
            "-o",
            "shard/%d.png",
        ],
        root,
    );
    assert!(shard.status.success(), "{}", stderr(&shard));
    assert_eq!(sorted_names(&root.join("shard")), ["1.png", "3.png"]);
    for k in [1, 3] {
        assert_eq!(
            read_png(&root.join(format!("shard/{k}.png"))),
            read_png(&root.join(format!("all/{k}.png"))),
            "frame {k}"
        );
    }
}

#[test]
fn a_bad_pattern_or_shard_is_bad_input_and_writes_nothing() {
    let dir = write_scene(&turntable_scene("smooth", EYE), &[]);
    let root = dir.dir.path();
    let cases: [&[&str]; 6] = [
        &["--turntable", "4", "-o", "out.png"],
        &["--turntable", "4", "-o", "out/frame.png"],
        &["--turntable", "4", "-o", "out/%s.png"],
        &["--turntable", "4", "-o", "out/%d_%d.png"],
        &["--turntable", "4", "--shard", "2/2", "-o", "out/%d.png"],
        &["--turntable", "0", "-o", "out/%d.png"],
    ];
    for args in cases {
        let mut full = vec!["render", "scene.toml"];
        full.extend_from_slice(args);
        let out = gouraud(&full, root);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(!stderr(&out).is_empty());
    }
    let out = gouraud(
        &["render", "scene.toml", "--turntable", "4", "-o", "out.png"],
        root,
    );
    assert!(stderr(&out).contains("%d"), "{}", stderr(&out));
    assert_eq!(sorted_names(root), ["scene.toml"], "nothing written");
}

/// The batch renderer (cluster order, culling, frames in flight, frames read straight from
/// linear images or through a copy, frames cut into render passes of one cluster each or
/// drawn in one) gives exactly the pixels of the plain renderer, from many directions, in
/// perspective and orthographic projection.
#[test]
fn culled_batch_frames_equal_plain_frames_from_many_directions() {
    let configurations = ["perspective", "orthographic"]
        .into_iter()
        .flat_map(|projection| {
            [true, false].into_iter().flat_map(move |host_read| {
                [PassSplit::Never, PassSplit::Triangles(341)]
                    .into_iter()
                    .map(move |split| (projection, host_read, split))
            })
        });
    for (projection, host_read, pass_split) in configurations {
        let text = turntable_scene("smooth", EYE).replace(
            "fovy = 50.0",
            &format!("projection = \"{projection}\"\nfovy = 50.0\northo_height = 3.0"),
        );
        let dir = write_scene(&text, &[]);
        let scene = Scene::from_file(&dir.scene).unwrap();
        let gpu = Gpu::new(&validating()).unwrap();
        let log = gpu.validation_log().clone();
        let mut culled = render::prepare(&scene).unwrap();
        let mut batch = BatchRenderer::new(
            &gpu,
            &mut culled,
            BatchOptions {
                frames_in_flight: 3,
                cull_clusters: true,
                timestamps: true,
                host_read,
                pass_split,
            },
        )
        .unwrap();
        let mut plain_prepared = render::prepare(&scene).unwrap();
        let mut plain = Renderer::new(&gpu, &plain_prepared, ColorFormat::Unorm8).unwrap();
        let total: usize = plain_prepared.triangle_count();
        let steps = 12;
        let mut fewer = 0;
        let cameras: Vec<Camera> = (0..steps)
            .map(|i| {
                // Around the vertical, and tilted up and down, off the quarter turns.
                let a = (i as f64 * 31.0 + 7.0).to_radians();
                let height = [-2.0, 0.5, 2.5][i % 3];
                Camera {
                    eye: TARGET + DVec3::new(3.2 * a.cos(), height, 3.2 * a.sin()),
                    ..scene.camera.clone()
                }
            })
            .collect();
        // All frames submitted before any is read, three in flight at a time.
        let mut images = Vec::new();
        for (i, camera) in cameras.iter().enumerate() {
            let slot = i % batch.slot_count();
            if i >= batch.slot_count() {
                images.push(batch.finish(slot).unwrap());
            }
            culled
                .set_camera(camera, culled.width, culled.height)
                .unwrap();
            batch.submit(slot, &culled).unwrap();
            if batch.drawn_triangles(slot) < total {
                fewer += 1;
            }
            let passes = batch.render_passes(slot);
            match pass_split {
                // At most n triangles per pass; a draw's last, partial cluster may leave a
                // pass short.
                PassSplit::Triangles(n) => assert!(
                    passes >= batch.drawn_triangles(slot).div_ceil(n).max(2),
                    "{passes} passes for {} triangles, {n} per pass",
                    batch.drawn_triangles(slot)
                ),
                _ => assert_eq!(passes, 1),
            }
        }
        for i in steps..steps + batch.slot_count() {
            images.push(batch.finish(i % batch.slot_count()).unwrap());
        }
        for (camera, image) in cameras.iter().zip(&images) {
            plain_prepared
                .set_camera(camera, plain_prepared.width, plain_prepared.height)
                .unwrap();
            plain.render_frame(&plain_prepared).unwrap();
            let expected = plain.read_rgb8().unwrap();
            let differing = image
                .as_raw()
                .chunks(3)
                .zip(expected.chunks(3))
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing, 0,
                "{projection}, host read {host_read}, {pass_split:?}, eye {:?}",
                camera.eye
            );
        }
        assert!(batch.gpu_time_s(0).unwrap().is_some_and(|t| t > 0.0));
        // lavapipe has unified memory: the direct path is the one taken when asked for.
        assert_eq!(batch.reads_directly(), host_read);
        assert!(fewer > steps / 2, "{projection}: culling left out nothing");
        drop(plain);
        drop(batch);
        drop(gpu);
        render::check_log(&log).unwrap();
    }
}

/// A frame of more triangles than a CPU device's render pass takes (`CPU_PASS_TRIANGLES`) is
/// cut into passes by both renderers, and gives exactly the pixels of the same frame in one
/// pass: depth and colour carry over from part to part, an object in front drawn in a later
/// part than the one behind it included.
#[test]
fn a_frame_cut_into_render_passes_equals_the_frame_in_one() {
    let text = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 96
height = 72
background = [0.1, 0.1, 0.2]
[camera]
eye = [0.4, 0.9, 3.2]
target = [0.0, 0.0, 0.0]
fovy = 45.0
[shading]
mode = "smooth"
normals = "vertex"
[[light]]
position = [2.0, 3.0, 2.0]
[[light]]
position = [-2.0, 0.5, 1.0]
color = [0.4, 0.5, 0.9]
[[object]]
shape = "sphere"
stacks = 320
slices = 330
material = { kd = [0.7, 0.5, 0.3], ks = [0.8, 0.8, 0.8], shininess = 30.0 }
[[object]]
shape = "cube"
translate = [0.3, 0.1, 0.9]
scale = [0.35, 0.35, 0.35]
rotate = [20.0, 30.0, 0.0]
"#;
    let dir = write_scene(text, &[]);
    let scene = Scene::from_file(&dir.scene).unwrap();
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    let prepared = render::prepare(&scene).unwrap();
    assert!(prepared.triangle_count() > 2 * gouraud::render::CPU_PASS_TRIANGLES);
    let mut cut = Renderer::new(&gpu, &prepared, ColorFormat::Unorm8).unwrap();
    cut.render_frame(&prepared).unwrap();
    // lavapipe is a CPU device: the plain renderer cuts the frame by itself.
    assert_eq!(cut.render_passes(), 3);
    let cut_pixels = cut.read_rgb8().unwrap();
    let mut whole_prepared = render::prepare(&scene).unwrap();
    let mut whole = BatchRenderer::new(
        &gpu,
        &mut whole_prepared,
        BatchOptions {
            frames_in_flight: 1,
            cull_clusters: false,
            timestamps: false,
            host_read: false,
            pass_split: PassSplit::Never,
        },
    )
    .unwrap();
    whole.submit(0, &whole_prepared).unwrap();
    let whole_pixels = whole.finish(0).unwrap().into_raw();
    assert_eq!(whole.render_passes(0), 1);
    let differing = cut_pixels
        .chunks(3)
        .zip(whole_pixels.chunks(3))
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differing, 0);
    // Not a blank frame: the sphere and the cube are both there.
    let distinct: std::collections::BTreeSet<&[u8]> = cut_pixels.chunks(3).collect();
    assert!(distinct.len() > 200, "{}", distinct.len());
    drop(whole);
    drop(cut);
    drop(gpu);
    render::check_log(&log).unwrap();
}

#[test]
fn an_unwritable_turntable_output_is_a_runtime_failure() {
    let dir = write_scene(&turntable_scene("smooth", EYE), &[]);
    let root = dir.dir.path();
    // A file where the frames' folder would have to be.
    std::fs::write(root.join("blocker"), b"not a folder").unwrap();
    let out = gouraud(
        &[
            "render",
            "scene.toml",
            "--turntable",
            "2",
            "-o",
            "blocker/%d.png",
        ],
        root,
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("blocker"), "{}", stderr(&out));
    assert_eq!(sorted_names(root), ["blocker", "scene.toml"]);
}

/// `bench --sweep` at tiny sizes: every size x normals x mode benchmarked, the table with its
/// slopes printed, scaling.md/json/png written; a malformed size is bad input.
#[test]
fn bench_sweep_writes_the_scaling_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = gouraud(
        &[
            "bench",
            "--sweep",
            "--sizes",
            "3x8,5x16,9x32",
            "--size",
            "32x24",
            "--frames",
            "2",
            "--out",
            "sweep",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let table = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(table.contains("Slopes on a log-log scale"), "{table}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("sweep/scaling.json")).unwrap())
            .unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3 * 3 * 2);
    // 2 * slices * (stacks - 1) triangles, worked by hand: 32, 128, 512.
    let mut triangles: Vec<u64> = rows
        .iter()
        .map(|r| r["triangles"].as_u64().unwrap())
        .collect();
    triangles.dedup();
    assert_eq!(triangles, [32, 128, 512]);
    for r in rows {
        assert!(r["frame_median_s"].as_f64().unwrap() > 0.0);
        assert!(r["uploaded_bytes"].as_u64().unwrap() > 0);
    }
    assert!(dir.path().join("sweep/scaling.png").exists());
    assert!(dir.path().join("sweep/scaling.md").exists());

    let bad = gouraud(&["bench", "--sweep", "--sizes", "8"], dir.path());
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("--sizes"), "{}", stderr(&bad));
}
