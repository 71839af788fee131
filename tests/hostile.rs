//! Hostile runs (issue 25), through the real binary with the validation layer on: outputs that
//! are not plain files, references that leave the model's folder, limits that must hold before
//! the memory is spent, and the messages that must name the right thing. Every input is made
//! here; docs/reliability.md states each rule.

mod common;

use std::io::Read as _;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

use common::write_scene;

/// Runs `gouraud` in `cwd` with the validation layer on and `env` set, killed (and the test
/// failed) if it takes longer than `limit`: a FIFO must never make it wait.
fn gouraud_within(args: &[&str], cwd: &Path, env: &[(&str, &str)], limit: Duration) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_gouraud"));
    command
        .args(args)
        .current_dir(cwd)
        .env("GOURAUD_VALIDATION", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (name, value) in env {
        command.env(name, value);
    }
    let mut child = command.spawn().expect("run gouraud");
    let started = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().expect("output");
            panic!(
                "gouraud {args:?} ran past {limit:?}; stderr:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn gouraud(args: &[&str], cwd: &Path) -> Output {
    gouraud_within(args, cwd, &[], Duration::from_secs(120))
}

/// `sh -c script` in `cwd`, `$GOURAUD` the binary: for limits (`ulimit`) set on the child only.
fn shell(script: &str, cwd: &Path) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .current_dir(cwd)
        .env("GOURAUD", env!("CARGO_BIN_EXE_gouraud"))
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .expect("run sh")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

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

#[track_caller]
fn assert_ok(out: &Output) {
    assert!(out.status.success(), "stderr:\n{}", stderr(out));
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[track_caller]
fn assert_no_temporary(dir: &Path) {
    let names = names_in(dir);
    assert!(
        names.iter().all(|n| !n.ends_with(".tmp")),
        "a temporary left in {}: {names:?}",
        dir.display()
    );
}

const CUBE: &str = "[[object]]\nshape = \"cube\"\n";
const PREVIOUS: &[u8] = b"previous contents";

fn render_8(cwd: &Path, output: &str) -> Output {
    gouraud(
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
        cwd,
    )
}

fn png_of(bytes: &[u8]) -> image::RgbImage {
    image::load_from_memory(bytes).expect("a PNG").to_rgb8()
}

// ---------------------------------------------------------------------------------------------
// 1-3. Outputs.

#[cfg(unix)]
#[test]
fn an_output_fifo_is_written_into_and_stays_a_fifo() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = write_scene(CUBE, &[]);
    let fifo = dir.dir.path().join("fifo.png");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("SKIPPED: no mkfifo here");
        return;
    }
    // The reader waits for a writer; a gouraud that replaced the FIFO never opens it, and the
    // reader is then left waiting (the test has failed by then).
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            std::fs::File::open(fifo)
                .and_then(|mut f| f.read_to_end(&mut bytes))
                .map(|_| bytes)
        })
    };
    let out = render_8(dir.dir.path(), "fifo.png");
    assert_ok(&out);
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "fifo.png was replaced: {kind:?}");
    let bytes = reader.join().unwrap().unwrap();
    assert_eq!(png_of(&bytes).dimensions(), (8, 8));
    assert_no_temporary(dir.dir.path());
}

/// A copy of a character device (`mknod NAME c MAJOR MINOR`) in `dir`, if this machine lets
/// us make one and write into it (root, and a file system without `nodev`).
#[cfg(unix)]
fn device_copy(dir: &Path, name: &str, major: &str, minor: &str) -> Option<std::path::PathBuf> {
    let path = dir.join(name);
    let made = Command::new("mknod")
        .arg(&path)
        .args(["c", major, minor])
        .stderr(Stdio::null())
        .status();
    if !made.is_ok_and(|s| s.success()) {
        return None;
    }
    std::fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .ok()
        .map(|_| path)
}

#[cfg(unix)]
#[test]
fn an_output_character_device_is_written_into_never_replaced() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = write_scene(CUBE, &[]);
    // Copies of /dev/null and /dev/full, so that a failing gouraud replaces no real device.
    let (Some(null), Some(full)) = (
        device_copy(dir.dir.path(), "null.png", "1", "3"),
        device_copy(dir.dir.path(), "full.png", "1", "7"),
    ) else {
        eprintln!("SKIPPED: cannot make a character device here (needs root, no nodev)");
        return;
    };
    assert_ok(&render_8(dir.dir.path(), "null.png"));
    assert_fails(
        &render_8(dir.dir.path(), "full.png"),
        1,
        &["full.png: cannot write", "No space left on device"],
    );
    for device in [&null, &full] {
        let kind = std::fs::symlink_metadata(device).unwrap().file_type();
        assert!(
            kind.is_char_device(),
            "{} was replaced: {kind:?}",
            device.display()
        );
    }
    assert_no_temporary(dir.dir.path());
}

#[cfg(unix)]
#[test]
fn a_symlinked_output_keeps_its_link_and_its_target_is_replaced() {
    let dir = write_scene(CUBE, &[]);
    let root = dir.dir.path();
    std::fs::create_dir(root.join("real")).unwrap();
    std::fs::write(root.join("real/picture.png"), PREVIOUS).unwrap();
    std::os::unix::fs::symlink("real/picture.png", root.join("link.png")).unwrap();
    // A link to a file not there yet: the file is made where the link points.
    std::os::unix::fs::symlink("real/new.png", root.join("dangling.png")).unwrap();
    for (link, target) in [
        ("link.png", "real/picture.png"),
        ("dangling.png", "real/new.png"),
    ] {
        assert_ok(&render_8(root, link));
        assert_eq!(
            std::fs::read_link(root.join(link)).unwrap(),
            Path::new(target),
            "{link} keeps its link"
        );
        let written = std::fs::read(root.join(target)).unwrap();
        assert_eq!(png_of(&written).dimensions(), (8, 8), "{target}");
    }
    assert_no_temporary(root);
    assert_no_temporary(&root.join("real"));

    // A hard link is a second name of the same file: the rename gives the output path a new
    // file, and the other name keeps the old contents (docs/reliability.md).
    std::fs::write(root.join("first.png"), PREVIOUS).unwrap();
    std::fs::hard_link(root.join("first.png"), root.join("second.png")).unwrap();
    assert_ok(&render_8(root, "first.png"));
    assert_eq!(std::fs::read(root.join("second.png")).unwrap(), PREVIOUS);
    let first = std::fs::read(root.join("first.png")).unwrap();
    assert_eq!(png_of(&first).dimensions(), (8, 8));
}

#[test]
fn an_output_name_of_255_bytes_is_written() {
    let dir = write_scene(CUBE, &[]);
    let name = format!("{}.png", "n".repeat(251));
    assert_eq!(name.len(), 255);
    assert_ok(&render_8(dir.dir.path(), &name));
    let written = std::fs::read(dir.dir.path().join(&name)).unwrap();
    assert_eq!(png_of(&written).dimensions(), (8, 8));
    assert_no_temporary(dir.dir.path());
}

#[test]
fn a_stale_temporary_of_ours_is_removed_and_a_fresh_one_kept() {
    let dir = write_scene(CUBE, &[]);
    let root = dir.dir.path();
    let an_hour_ago = SystemTime::now() - Duration::from_secs(3600);
    let make = |name: &str, modified: SystemTime| {
        let file = std::fs::File::create(root.join(name)).unwrap();
        file.set_modified(modified).unwrap();
    };
    // Left by a killed render an hour ago; one being written now by another render; files
    // that only look alike.
    make(".gouraud-Ab3dE6gH.tmp", an_hour_ago);
    make(".gouraud-Fresh123.tmp", SystemTime::now());
    make(".gouraud-short.tmp", an_hour_ago);
    make(".other-Ab3dE6gH.tmp", an_hour_ago);
    assert_ok(&render_8(root, "out.png"));
    assert_eq!(
        names_in(root)
            .into_iter()
            .filter(|n| n.ends_with(".tmp"))
            .collect::<Vec<_>>(),
        [
            ".gouraud-Fresh123.tmp",
            ".gouraud-short.tmp",
            ".other-Ab3dE6gH.tmp"
        ]
    );
}

/// A 1 MiB tmpfs, unmounted when dropped; None where mounting is not allowed.
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    fn mount() -> Option<SmallDisk> {
        let dir = tempfile::tempdir().ok()?;
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status()
            .ok()?;
        status.success().then_some(SmallDisk { dir })
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Fills the disk, then frees `pages` pages of 4 KiB.
    fn fill_but(&self, pages: u64) {
        use std::io::Write as _;
        let path = self.path().join("filler");
        let mut filler = std::fs::File::create(&path).unwrap();
        let chunk = [0xA5u8; 4096];
        while let Ok(n) = filler.write(&chunk) {
            if n == 0 {
                break;
            }
        }
        let len = filler.metadata().unwrap().len();
        filler.set_len(len - len % 4096 - pages * 4096).unwrap();
        filler.sync_all().unwrap();
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

#[test]
fn decompose_on_a_disk_that_fills_writes_none_of_the_set() {
    let scene = "[output]\nwidth = 256\nheight = 256\n[[light]]\nposition = [2.0, 2.0, 3.0]\n\
                 [[object]]\nshape = \"sphere\"\nmaterial = { ks = [0.5, 0.5, 0.5], shininess = 20.0 }\n";
    let names = [
        "out.png",
        "out.ambient.png",
        "out.light0.diffuse.png",
        "out.light0.specular.png",
    ];
    // The set's sizes, written where there is room.
    let dir = write_scene(scene, &[]);
    let args = ["render", "scene.toml", "-o", "out.png", "--decompose"];
    assert_ok(&gouraud(&args, dir.dir.path()));
    let sizes: Vec<u64> = names
        .iter()
        .map(|n| std::fs::metadata(dir.dir.path().join(n)).unwrap().len())
        .collect();
    let Some(disk) = SmallDisk::mount() else {
        eprintln!("SKIPPED: cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)");
        return;
    };
    for name in names {
        std::fs::write(disk.path().join(name), PREVIOUS).unwrap();
    }
    // Room for the first picture of the set, not for the rest (a writer that renames each in
    // turn gets the replaced files' pages back: the ambient term fits in one, the diffuse not).
    disk.fill_but(sizes[0].div_ceil(4096));
    let target = disk.path().join("out.png").display().to_string();
    let args = ["render", "scene.toml", "-o", &target, "--decompose"];
    let out = gouraud(&args, dir.dir.path());
    assert_fails(&out, 1, &["cannot write", "No space left on device"]);
    for name in names {
        assert_eq!(
            std::fs::read(disk.path().join(name)).unwrap(),
            PREVIOUS,
            "{name} must be left as it was (sizes of the set: {sizes:?})"
        );
    }
    assert_no_temporary(disk.path());
}

// ---------------------------------------------------------------------------------------------
// 4-5. References stay where they belong; only regular files are read.

/// A glTF of one triangle (three f32 positions, 36 bytes) in the buffer at `uri`.
fn triangle_gltf(uri: &str) -> String {
    serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "buffers": [{ "uri": uri, "byteLength": 36 }],
        "bufferViews": [{ "buffer": 0, "byteOffset": 0, "byteLength": 36 }],
        "accessors": [{ "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                        "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0] }]
    })
    .to_string()
}

fn triangle_bytes() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect()
}

const GLTF_SCENE: &str = "[output]\nwidth = 8\nheight = 8\n[[object]]\nmesh = \"models/m.gltf\"\n";

#[test]
fn a_gltf_buffer_outside_the_models_folder_is_refused_unless_allowed() {
    let dir = write_scene(GLTF_SCENE, &[]);
    let root = dir.dir.path();
    std::fs::create_dir(root.join("models")).unwrap();
    std::fs::write(root.join("secret.bin"), triangle_bytes()).unwrap();
    std::fs::write(root.join("models/inside.bin"), triangle_bytes()).unwrap();
    let gltf = root.join("models/m.gltf");
    let render = |uri: &str, extra: &[&str]| {
        std::fs::write(&gltf, triangle_gltf(uri)).unwrap();
        let mut args = vec!["render", "scene.toml", "-o", "out.png"];
        args.extend_from_slice(extra);
        gouraud(&args, root)
    };
    // Its own folder: read.
    assert_ok(&render("inside.bin", &[]));
    assert_ok(&render("./inside.bin", &[]));
    let secret = root.join("secret.bin").display().to_string();
    for uri in [
        "../secret.bin",
        secret.as_str(),
        "../../../../../../etc/passwd",
    ] {
        let out = render(uri, &[]);
        assert_fails(
            &out,
            2,
            &[
                &format!("models/m.gltf: buffer uri {uri:?} is outside the model's folder"),
                "--allow-outside",
            ],
        );
        // Nothing of the file was read, so nothing of it is quoted.
        assert!(!stderr(&out).contains("out of range"), "{}", stderr(&out));
    }
    // Through a link out of the folder.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("../secret.bin", root.join("models/link.bin")).unwrap();
        assert_fails(
            &render("link.bin", &[]),
            2,
            &[
                "buffer uri \"link.bin\" is outside the model's folder",
                "it leads to",
            ],
        );
    }
    // Allowed by the option, or by the scene.
    assert_ok(&render("../secret.bin", &["--allow-outside"]));
    assert_ok(&render(&secret, &["--allow-outside"]));
    std::fs::write(
        root.join("scene.toml"),
        format!("allow_outside = true\n{GLTF_SCENE}"),
    )
    .unwrap();
    assert_ok(&render("../secret.bin", &[]));
    // And the scene file itself may name a mesh anywhere: only the model's own references are
    // confined.
    std::fs::create_dir(root.join("scenes")).unwrap();
    std::fs::write(
        root.join("scenes/s.toml"),
        "[output]\nwidth = 8\nheight = 8\n[[object]]\nmesh = \"../models/m.gltf\"\n",
    )
    .unwrap();
    std::fs::write(&gltf, triangle_gltf("inside.bin")).unwrap();
    assert_ok(&gouraud(
        &["render", "scenes/s.toml", "-o", "out.png"],
        root,
    ));
}

#[test]
fn an_mtllib_outside_the_objs_folder_is_not_read_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    std::fs::create_dir(root.join("m")).unwrap();
    std::fs::write(root.join("red.mtl"), "newmtl red\nKd 1 0 0\nKa 1 0 0\n").unwrap();
    std::fs::write(
        root.join("m/a.obj"),
        "mtllib ../red.mtl\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    )
    .unwrap();
    let args = |extra: &'static str| {
        let mut a = vec![
            "render", "m/a.obj", "-o", "out.png", "--width", "16", "--height", "16",
        ];
        if !extra.is_empty() {
            a.push(extra);
        }
        a
    };
    let out = gouraud(&args(""), root);
    assert_ok(&out);
    assert!(
        stderr(&out)
            .contains("warning: m/a.obj:1: mtllib ../red.mtl: is outside the model's folder (m)"),
        "{}",
        stderr(&out)
    );
    let default = std::fs::read(root.join("out.png")).unwrap();
    assert_fails(
        &gouraud(&args("--strict"), root),
        2,
        &["m/a.obj:1: mtllib ../red.mtl: is outside the model's folder"],
    );
    let out = gouraud(&args("--allow-outside"), root);
    assert_ok(&out);
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    // Red now: the centre pixel has no green or blue.
    let red = png_of(&std::fs::read(root.join("out.png")).unwrap());
    let centre = red.get_pixel(8, 8).0;
    assert!(
        centre[0] > 0 && centre[1] == 0 && centre[2] == 0,
        "{centre:?}"
    );
    assert_ne!(png_of(&default).get_pixel(8, 8).0, centre);
}

#[test]
fn a_device_as_a_mesh_is_refused_at_once_by_name() {
    let dir = write_scene("[[object]]\nmesh = \"/dev/zero\"\n", &[]);
    let started = Instant::now();
    let out = gouraud_within(
        &["render", "scene.toml", "-o", "out.png"],
        dir.dir.path(),
        &[],
        Duration::from_secs(60),
    );
    assert_fails(
        &out,
        2,
        &[
            "scene.toml: object[0].mesh = \"/dev/zero\": cannot read: is a character device, not \
             a regular file",
        ],
    );
    // Reading /dev/zero to the 1 GiB cap took 19-29 s; the check takes none.
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "{:?}",
        started.elapsed()
    );
    assert!(!dir.dir.path().join("out.png").exists());
}

#[cfg(unix)]
#[test]
fn a_fifo_as_a_mesh_or_a_buffer_is_refused_without_waiting() {
    let dir = write_scene(
        "[[object]]\nmesh = \"pipe.ply\"\n[[object]]\nmesh = \"m.gltf\"\n",
        &[],
    );
    let root = dir.dir.path();
    for name in ["pipe.ply", "pipe.bin"] {
        let made = Command::new("mkfifo").arg(root.join(name)).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("SKIPPED: no mkfifo here");
            return;
        }
    }
    // Opening a FIFO with no writer waits for one: the check must come first.
    let limit = Duration::from_secs(30);
    let args = ["render", "scene.toml", "-o", "out.png"];
    assert_fails(
        &gouraud_within(&args, root, &[], limit),
        2,
        &["object[0].mesh = \"pipe.ply\": cannot read: is a FIFO (named pipe), not a regular file"],
    );
    std::fs::write(root.join("scene.toml"), "[[object]]\nmesh = \"m.gltf\"\n").unwrap();
    std::fs::write(root.join("m.gltf"), triangle_gltf("pipe.bin")).unwrap();
    assert_fails(
        &gouraud_within(&args, root, &[], limit),
        2,
        &["pipe.bin: cannot read: is a FIFO (named pipe), not a regular file"],
    );
}

#[test]
fn an_obj_with_a_nul_byte_is_refused_at_its_line() {
    let obj = "v 0 0 0\nv 1 0 0\n# a comment\0 with a NUL\nv 0 1 0\nf 1 2 3\n";
    let dir = write_scene("[[object]]\nmesh = \"m.obj\"\n", &[("m.obj", obj)]);
    assert_fails(
        &gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path()),
        2,
        &["m.obj:3: a NUL byte (byte 27 of the file): an OBJ file is text"],
    );
    // An error on an earlier line is still the first one reported.
    let obj = "v 0 0 x\nv 1 0 0\nv 0 1 0\0\nf 1 2 3\n";
    std::fs::write(dir.dir.path().join("m.obj"), obj).unwrap();
    assert_fails(
        &gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path()),
        2,
        &["m.obj:1: v needs"],
    );
}

// ---------------------------------------------------------------------------------------------
// 6-8. Limits hold before the memory is spent.

// `ulimit -v` in the child: Linux.
#[cfg(target_os = "linux")]
#[test]
fn gltf_instances_over_the_cap_are_refused_before_anything_is_expanded() {
    // One mesh of 50,000 (degenerate) triangles named by 2,001 nodes: 100,050,000 triangles,
    // over the 10^8 cap, from a 600 KB buffer.
    let triangles = 50_000usize;
    let nodes = 2001usize;
    let indices: Vec<u8> = (0..3 * triangles)
        .flat_map(|i| ((i % 3) as u32).to_le_bytes())
        .collect();
    let mut bin = triangle_bytes();
    bin.extend(&indices);
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": (0..nodes).collect::<Vec<_>>() }],
        "nodes": (0..nodes).map(|i| serde_json::json!({ "mesh": 0, "translation": [i as f64, 0.0, 0.0] })).collect::<Vec<_>>(),
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] }],
        "buffers": [{ "uri": "m.bin", "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 36, "byteLength": indices.len() }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0] },
            { "bufferView": 1, "componentType": 5125, "count": 3 * triangles, "type": "SCALAR" }
        ]
    });
    let dir = write_scene("[[object]]\nmesh = \"m.gltf\"\n", &[]);
    std::fs::write(dir.dir.path().join("m.gltf"), doc.to_string()).unwrap();
    std::fs::write(dir.dir.path().join("m.bin"), bin).unwrap();
    // Expanded first, 10^8 triangles took gigabytes; counted first, a 1 GB address space is
    // plenty (the child's own limit).
    let started = Instant::now();
    let out = shell(
        "ulimit -v 1000000; exec \"$GOURAUD\" render scene.toml -o out.png",
        dir.dir.path(),
    );
    assert_fails(
        &out,
        2,
        &[
            "m.gltf: the scene's instances hold 100050000 triangles and 6003 vertices, over \
           gouraud's limit of 100000000 triangles",
        ],
    );
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "{:?}",
        started.elapsed()
    );
}

// `ulimit -v` in the child: Linux.
#[cfg(target_os = "linux")]
#[test]
fn a_sphere_the_machine_cannot_hold_is_a_machine_failure_not_an_abort() {
    // 2^26 quads, within the scene format's caps; about 6 GiB to draw, over a 2 GB address
    // space (the child's own limit).
    let dir = write_scene(
        "[[object]]\nshape = \"sphere\"\nstacks = 8192\nslices = 8192\n",
        &[],
    );
    let out = shell(
        "ulimit -v 2000000; exec \"$GOURAUD\" render scene.toml -o out.png",
        dir.dir.path(),
    );
    assert_fails(
        &out,
        1,
        &[
            "sphere of 8192 stacks x 8192 slices (134201344 triangles, about 48 bytes each to \
             draw): cannot allocate 6441664512 bytes of memory",
        ],
    );
    assert!(!dir.dir.path().join("out.png").exists());
}

fn save_png(path: &Path, image: image::DynamicImage) {
    image.save(path).unwrap();
}

#[test]
fn compare_names_its_size_limit_and_refuses_transparency() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    // One pixel wider than render can write.
    let wide = image::RgbImage::from_pixel(16385, 1, image::Rgb([10, 20, 30]));
    save_png(&root.join("wide.png"), wide.into());
    assert_fails(
        &gouraud(&["compare", "wide.png", "wide.png"], root),
        2,
        &[
            "wide.png: cannot read the picture: is 16385x1: gouraud compare reads pictures of at \
           most 16384x16384 pixels",
        ],
    );
    // The widest render writes is read.
    let widest = image::RgbImage::from_pixel(16384, 1, image::Rgb([10, 20, 30]));
    save_png(&root.join("widest.png"), widest.into());
    assert_ok(&gouraud(&["compare", "widest.png", "widest.png"], root));

    // The same colours, one picture half transparent: refused by name, not passed.
    let rgb = image::RgbImage::from_pixel(4, 4, image::Rgb([200, 100, 50]));
    let mut half = image::RgbaImage::from_pixel(4, 4, image::Rgba([200, 100, 50, 255]));
    half.put_pixel(2, 1, image::Rgba([200, 100, 50, 128]));
    let opaque = image::RgbaImage::from_pixel(4, 4, image::Rgba([200, 100, 50, 255]));
    save_png(&root.join("rgb.png"), rgb.into());
    save_png(&root.join("half.png"), half.into());
    save_png(&root.join("opaque.png"), opaque.into());
    assert_fails(
        &gouraud(&["compare", "rgb.png", "half.png"], root),
        2,
        &["half.png: cannot read the picture: has transparent pixels (alpha 128 of 255 at 2,1)"],
    );
    // An alpha channel that is opaque everywhere says nothing: compared as RGB.
    assert_ok(&gouraud(&["compare", "rgb.png", "opaque.png"], root));
}

// ---------------------------------------------------------------------------------------------
// 9-13. The right thing said.

#[test]
fn a_missing_mesh_names_the_scene_file_and_its_key() {
    let dir = write_scene(
        "[[object]]\nshape = \"cube\"\n[[object]]\nmesh = \"nothere.obj\"\n",
        &[],
    );
    assert_fails(
        &gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path()),
        2,
        &["scene.toml: object[1].mesh = \"nothere.obj\": cannot read: No such file or directory"],
    );
}

#[test]
fn mtl_numbers_that_are_not_numbers_are_refused_at_their_line() {
    for (line, needle) in [
        ("d nan", "m.mtl:2: d needs a number in 0..=1, not [NaN]"),
        (
            "Ni -5",
            "m.mtl:2: Ni needs a finite number >= 0, not [-5.0]",
        ),
        ("Tr x", "m.mtl:2: Tr needs 1 numbers; 'x' is not a number"),
    ] {
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
        let mtl = format!("newmtl a\n{line}\nKd 1 0 0\n");
        let dir = write_scene(
            "[[object]]\nmesh = \"m.obj\"\n",
            &[("m.obj", obj), ("m.mtl", &mtl)],
        );
        for strict in [false, true] {
            let mut args = vec!["render", "scene.toml", "-o", "out.png"];
            if strict {
                args.push("--strict");
            }
            assert_fails(&gouraud(&args, dir.dir.path()), 2, &[needle]);
        }
    }
}

#[test]
fn a_byte_order_mark_starts_an_obj_or_mtl_as_nothing() {
    // Both files start with U+FEFF; read as written, the library is found and defines `red`, so
    // there is no warning, which --strict would make an error.
    let dir = write_scene(
        "[output]\nwidth = 8\nheight = 8\n[[object]]\nmesh = \"m.obj\"\n",
        &[
            (
                "m.obj",
                "\u{feff}mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
            ),
            ("m.mtl", "\u{feff}newmtl red\nKd 1 0 0\n"),
        ],
    );
    let out = gouraud(
        &["render", "scene.toml", "-o", "out.png", "--strict"],
        dir.dir.path(),
    );
    assert_ok(&out);
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}

#[test]
fn a_malformed_driver_manifest_is_a_driver_that_could_not_load() {
    let dir = write_scene(CUBE, &[]);
    let manifest = dir.dir.path().join("broken_icd.json");
    std::fs::write(&manifest, "{\"file_format_version\": \"1.0.0\", \"ICD\": {").unwrap();
    let manifest = manifest.display().to_string();
    for variable in ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"] {
        let out = gouraud_within(
            &["render", "scene.toml", "-o", "out.png"],
            dir.dir.path(),
            &[(variable, &manifest)],
            Duration::from_secs(60),
        );
        assert_fails(
            &out,
            1,
            &[
                "no usable Vulkan device: the Vulkan loader could not load a driver (ICD)",
                "a driver manifest it cannot read",
            ],
        );
        assert!(
            !stderr(&out).contains("ran out of host memory"),
            "{}",
            stderr(&out)
        );
    }
}

const PLY_HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

fn render_mesh(name: &str, bytes: &[u8]) -> Output {
    let dir = write_scene(
        &format!("[output]\nwidth = 8\nheight = 8\n[[object]]\nmesh = \"{name}\"\n"),
        &[],
    );
    std::fs::write(dir.dir.path().join(name), bytes).unwrap();
    gouraud(&["render", "scene.toml", "-o", "out.png"], dir.dir.path())
}

#[test]
fn a_ply_header_over_its_limit_says_so() {
    let mut ply = "ply\nformat ascii 1.0\n".to_string();
    ply += &"comment a very long header\n".repeat(50_000);
    ply += "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    assert_fails(
        &render_mesh("m.ply", ply.as_bytes()),
        2,
        &["m.ply: the header runs past 1048576 bytes (1 MiB), gouraud's limit for a PLY header"],
    );
}

#[test]
fn an_ascii_ply_line_with_a_value_too_many_or_too_few_is_an_error_at_that_line() {
    for (body, needle) in [
        (
            "0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n",
            "m.ply:11: vertex 1 of 3: the line has more values than the element's 3 properties take: '7'",
        ),
        (
            "0 0 0\n1 0\n0 1 0 0\n3 0 1 2\n",
            "m.ply:11: vertex 1 of 3: the line ends before the element does (too few values)",
        ),
    ] {
        assert_fails(
            &render_mesh("m.ply", format!("{PLY_HEAD}{body}").as_bytes()),
            2,
            &[needle],
        );
    }
    assert_ok(&render_mesh(
        "m.ply",
        format!("{PLY_HEAD}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").as_bytes(),
    ));
}

/// The one-triangle glTF with its buffer embedded, changed by `edit`.
fn embedded_gltf(edit: &dyn Fn(&mut serde_json::Value)) -> Vec<u8> {
    use base64::Engine as _;
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(triangle_bytes())
    );
    let mut doc: serde_json::Value = serde_json::from_str(&triangle_gltf(&uri)).unwrap();
    edit(&mut doc);
    doc.to_string().into_bytes()
}

#[test]
fn gltf_byte_length_extras_and_version_are_read_as_the_spec_says() {
    use serde_json::json;
    assert_ok(&render_mesh("m.gltf", &embedded_gltf(&|_| {})));
    // 36 bytes of data, a byteLength of 32 (or 40): refused.
    for length in [32, 40] {
        assert_fails(
            &render_mesh(
                "m.gltf",
                &embedded_gltf(&|d| d["buffers"][0]["byteLength"] = json!(length)),
            ),
            2,
            &[&format!(
                "m.gltf: buffer 0 holds 36 bytes, its byteLength says {length}"
            )],
        );
    }
    // extras: any JSON value.
    assert_ok(&render_mesh(
        "m.gltf",
        &embedded_gltf(&|d| {
            d["extras"] = json!(5);
            d["nodes"][0]["extras"] = json!("a note");
            d["asset"]["extras"] = json!([1, 2]);
        }),
    ));
    assert_fails(
        &render_mesh(
            "m.gltf",
            &embedded_gltf(&|d| d["asset"]["version"] = json!("1.0")),
        ),
        2,
        &["m.gltf: asset.version \"1.0\": gouraud reads glTF 2.x only"],
    );
}
