//! contrib/slurm on a real Slurm: a single-node cluster (Debian's slurmctld, slurmd and munge)
//! started by this test in a temporary folder, every address 127.0.0.1, and stopped by it by
//! the daemons' process ids (their pid files). Through contrib/slurm/submit.sh:
//! - a 12-frame turntable as a 4-task array, then the gather: every frame byte-identical to a
//!   single-machine run, the animated PNG holding exactly those 12 frames, the GIF 12 frames;
//! - a failed task (a frame it cannot write) and a killed one (SIGKILL once it has written a
//!   frame): the gather is cancelled, no frame on disk is partial, and re-submitting only
//!   those indices completes the set;
//! - a 4-shard `report --quick` and its merge, against a single-machine report (only once
//!   `gouraud report` has `--merge`; until then it says SKIPPED for that part).
//!
//! Needs root and the packages (`apt-get install slurmctld slurmd slurm-client munge`):
//! without them the test says SKIPPED and passes, unless GOURAUD_REQUIRE_SLURM=1 (as in CI),
//! where it fails. Slurm runs on Linux, and so the test is built there only.
#![cfg(target_os = "linux")]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::{stderr, write_scene};

const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 64
height = 64
background = [0.1, 0.1, 0.2]
[camera]
eye = [0.75, 0.8, 2.5]
target = [0.25, 0.0, -0.5]
up = [0.0, 1.0, 0.0]
fovy = 50.0
[shading]
mode = "smooth"
normals = "vertex"
[[light]]
position = [2.0, 3.0, 2.0]
[[object]]
shape = "sphere"
stacks = 16
slices = 24
translate = [0.25, 0.0, -0.5]
material = { kd = [0.7, 0.5, 0.3], ks = [0.8, 0.8, 0.8], shininess = 30.0 }
[[object]]
shape = "cube"
translate = [-1.2, -0.3, -0.4]
scale = [0.3, 0.3, 0.3]
"#;

/// The report's scene: a sphere and a plane, whose tessellation the report sweeps.
const REPORT_SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[camera]
eye = [0.0, 1.0, 3.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 50.0
[[light]]
position = [2.0, 3.0, 2.0]
[[object]]
shape = "sphere"
material = { kd = [0.7, 0.5, 0.3], ks = [0.8, 0.8, 0.8], shininess = 30.0 }
[[object]]
shape = "plane"
translate = [0.0, -1.0, 0.0]
scale = [3.0, 1.0, 3.0]
"#;

const FRAMES: usize = 12;
const TASKS: usize = 4;

/// How long a whole array and its gather may take (they take seconds).
const JOB_TIMEOUT: Duration = Duration::from_secs(240);

fn run(command: &mut Command) -> Result<Output, String> {
    command
        .output()
        .map_err(|e| format!("{:?}: {e}", command.get_program()))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Where `program` is on PATH (or the path itself, if it has a slash and exists).
fn find_program(program: &str) -> Option<PathBuf> {
    if program.contains('/') {
        return Path::new(program).is_file().then(|| PathBuf::from(program));
    }
    std::env::var_os("PATH").and_then(|path| {
        std::env::split_paths(&path)
            .map(|dir| dir.join(program))
            .find(|p| p.is_file())
    })
}

/// A running single-node Slurm: munged, slurmctld and slurmd, all with their state, sockets,
/// logs and pid files in `dir`.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
    /// Pid files of the daemons started, in the order started.
    pid_files: Vec<PathBuf>,
}

impl Cluster {
    fn start() -> Result<Cluster, String> {
        let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
        let uid = status.lines().find_map(|l| l.strip_prefix("Uid:"));
        if uid.and_then(|u| u.split_whitespace().next()) != Some("0") {
            return Err("not root (the Slurm and munge daemons must start as root)".into());
        }
        for program in [
            "/usr/sbin/munged",
            "/usr/sbin/slurmctld",
            "/usr/sbin/slurmd",
            "sbatch",
            "scontrol",
            "sinfo",
            "scancel",
        ] {
            if find_program(program).is_none() {
                return Err(format!(
                    "{program} not found (apt-get install slurmctld slurmd slurm-client munge)"
                ));
            }
        }
        let dir = tempfile::Builder::new()
            .prefix("gouraud-slurm.")
            .tempdir()
            .map_err(|e| e.to_string())?;
        let d = dir.path().to_path_buf();
        // munged wants every folder above its socket searchable by all.
        set_mode(&d, 0o755)?;
        let mut cluster = Cluster {
            conf: d.join("slurm.conf"),
            dir,
            pid_files: Vec::new(),
        };

        // munge: its own key, socket, seed and pid file here, not the system's.
        let mut key = vec![0u8; 1024];
        std::io::Read::read_exact(
            &mut std::fs::File::open("/dev/urandom").map_err(|e| format!("/dev/urandom: {e}"))?,
            &mut key,
        )
        .map_err(|e| format!("/dev/urandom: {e}"))?;
        std::fs::write(d.join("munge.key"), &key).map_err(|e| e.to_string())?;
        set_mode(&d.join("munge.key"), 0o600)?;
        let socket = d.join("munge.socket");
        cluster.pid_files.push(d.join("munged.pid"));
        let out = run(Command::new("/usr/sbin/munged")
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", d.join("munge.key").display()))
            .arg(format!("--pid-file={}", d.join("munged.pid").display()))
            .arg(format!("--log-file={}", d.join("munged.log").display()))
            .arg(format!("--seed-file={}", d.join("munged.seed").display())))?;
        if !out.status.success() {
            return Err(format!("munged did not start: {}", text(&out.stderr)));
        }
        wait_until(Duration::from_secs(10), || socket.exists())
            .map_err(|_| format!("munged made no socket: {}", cluster.logs()))?;

        // Slurm: the node as `slurmd -C` sees this machine (a node declared larger than it
        // is gets drained), every address the loopback one, ports free now.
        let node = run(Command::new("/usr/sbin/slurmd").arg("-C"))?;
        let node = text(&node.stdout)
            .lines()
            .find(|l| l.starts_with("NodeName="))
            .map(str::to_string)
            .ok_or("slurmd -C printed no NodeName line")?;
        let host = node
            .split_whitespace()
            .next()
            .and_then(|f| f.strip_prefix("NodeName="))
            .ok_or("slurmd -C: no node name")?
            .to_string();
        let port = || {
            std::net::TcpListener::bind("127.0.0.1:0")
                .and_then(|l| l.local_addr())
                .map(|a| a.port())
                .map_err(|e| e.to_string())
        };
        let (ctld_port, slurmd_port) = (port()?, port()?);
        for sub in ["state", "spool"] {
            std::fs::create_dir(d.join(sub)).map_err(|e| e.to_string())?;
        }
        let p = |name: &str| d.join(name).display().to_string();
        let conf = format!(
            "ClusterName=gouraudtest\n\
             SlurmctldHost={host}(127.0.0.1)\n\
             SlurmctldPort={ctld_port}\n\
             SlurmdPort={slurmd_port}\n\
             AuthType=auth/munge\n\
             CredType=cred/munge\n\
             AuthInfo=socket={socket}\n\
             MpiDefault=none\n\
             ProctrackType=proctrack/linuxproc\n\
             TaskPlugin=task/none\n\
             SlurmUser=root\n\
             SlurmdUser=root\n\
             StateSaveLocation={state}\n\
             SlurmdSpoolDir={spool}\n\
             SlurmctldPidFile={ctld_pid}\n\
             SlurmdPidFile={slurmd_pid}\n\
             SlurmctldLogFile={ctld_log}\n\
             SlurmdLogFile={slurmd_log}\n\
             SchedulerType=sched/backfill\n\
             SelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\n\
             JobAcctGatherType=jobacct_gather/none\n\
             ReturnToService=2\n\
             {node} NodeAddr=127.0.0.1 State=UNKNOWN\n\
             PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            socket = socket.display(),
            state = p("state"),
            spool = p("spool"),
            ctld_pid = p("slurmctld.pid"),
            slurmd_pid = p("slurmd.pid"),
            ctld_log = p("slurmctld.log"),
            slurmd_log = p("slurmd.log"),
        );
        std::fs::write(&cluster.conf, conf).map_err(|e| e.to_string())?;
        for daemon in ["slurmctld", "slurmd"] {
            let pid_file = d.join(format!("{daemon}.pid"));
            cluster.pid_files.push(pid_file.clone());
            let out = run(Command::new(format!("/usr/sbin/{daemon}"))
                .arg("-f")
                .arg(&cluster.conf))?;
            if !out.status.success() {
                return Err(format!(
                    "{daemon} did not start: {}\n{}",
                    text(&out.stderr),
                    cluster.logs()
                ));
            }
            wait_until(Duration::from_secs(15), || pid_file.exists())
                .map_err(|_| format!("{daemon} wrote no pid file\n{}", cluster.logs()))?;
        }
        wait_until(Duration::from_secs(60), || {
            cluster
                .command("sinfo")
                .args(["-h", "-o", "%t"])
                .output()
                .is_ok_and(|o| text(&o.stdout).trim() == "idle")
        })
        .map_err(|_| format!("the node did not come up idle\n{}", cluster.logs()))?;
        Ok(cluster)
    }

    /// A Slurm client command that talks to this cluster.
    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// The ends of the daemons' logs, for failure messages.
    fn logs(&self) -> String {
        let mut out = String::new();
        for log in ["munged.log", "slurmctld.log", "slurmd.log"] {
            let content = std::fs::read_to_string(self.dir.path().join(log)).unwrap_or_default();
            let lines: Vec<&str> = content.lines().collect();
            out += &format!("--- {log}\n");
            for l in &lines[lines.len().saturating_sub(15)..] {
                out += l;
                out.push('\n');
            }
        }
        out
    }

    /// Each task's state (`12_3` or `13` -> COMPLETED, FAILED, ...), once none is pending
    /// or running.
    fn wait_for(&self, job: &str) -> Vec<(String, String)> {
        let started = Instant::now();
        loop {
            let out = self
                .command("scontrol")
                .args(["show", "job", "-o", job])
                .output()
                .expect("scontrol");
            let states: Vec<(String, String)> = text(&out.stdout)
                .lines()
                .map(|line| {
                    let field = |key: &str| {
                        line.split_whitespace()
                            .find_map(|f| f.strip_prefix(key))
                            .unwrap_or("")
                            .to_string()
                    };
                    let task = field("ArrayTaskId=");
                    let id = if task.is_empty() {
                        field("JobId=")
                    } else {
                        format!("{}_{task}", field("ArrayJobId="))
                    };
                    (id, field("JobState="))
                })
                .collect();
            let busy = |s: &str| {
                matches!(
                    s,
                    "PENDING"
                        | "RUNNING"
                        | "CONFIGURING"
                        | "COMPLETING"
                        | "REQUEUED"
                        | "RESIZING"
                        | "SUSPENDED"
                )
            };
            if !states.is_empty() && !states.iter().any(|(_, s)| busy(s)) {
                let mut states = states;
                states.sort();
                return states;
            }
            assert!(
                started.elapsed() < JOB_TIMEOUT,
                "job {job} still not done after {JOB_TIMEOUT:?}: {states:?}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(250));
        }
    }
}

impl Drop for Cluster {
    /// Stops the daemons started, by the ids in their pid files: the Slurm daemons together,
    /// then munged (which they use until they exit).
    fn drop(&mut self) {
        let pid = |file: &PathBuf| {
            std::fs::read_to_string(file)
                .ok()
                .and_then(|t| t.trim().parse::<u32>().ok())
        };
        let (munge, slurm) = self.pid_files.split_at(self.pid_files.len().min(1));
        for stage in [slurm, munge] {
            let pids: Vec<u32> = stage.iter().filter_map(pid).collect();
            for p in &pids {
                let _ = Command::new("kill").arg(p.to_string()).status();
            }
            let alive = |p: &u32| Path::new(&format!("/proc/{p}")).exists();
            if wait_until(Duration::from_secs(15), || !pids.iter().any(alive)).is_err() {
                for p in pids.iter().filter(|p| alive(p)) {
                    let _ = Command::new("kill")
                        .args(["-KILL", &p.to_string()])
                        .status();
                }
            }
        }
    }
}

fn set_mode(path: &Path, mode: u32) -> Result<(), String> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn wait_until(limit: Duration, mut done: impl FnMut() -> bool) -> Result<(), ()> {
    let started = Instant::now();
    while !done() {
        if started.elapsed() > limit {
            return Err(());
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    Ok(())
}

fn submit_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("contrib/slurm/submit.sh")
}

/// Runs submit.sh; returns (array job id, gather job id) from its two lines.
fn submit(cluster: &Cluster, gouraud: &Path, cwd: &Path, args: &[&str]) -> (String, String) {
    let out = cluster
        .command("bash")
        .arg(submit_script())
        .args(args)
        .current_dir(cwd)
        .env("GOURAUD", gouraud)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .expect("submit.sh");
    assert!(out.status.success(), "submit.sh {args:?}: {}", stderr(&out));
    let stdout = text(&out.stdout);
    let id = |key: &str| {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .filter(|id| !id.is_empty() && id.bytes().all(|b| b.is_ascii_digit()))
            .unwrap_or_else(|| panic!("submit.sh printed no {key}JOBID: {stdout}"))
            .to_string()
    };
    (id("array="), id("gather="))
}

fn frame_name(i: usize) -> String {
    format!("{i:04}.png")
}

/// Names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Every task of `states` is `want`, the job ids of `array` tasks 0..TASKS.
fn expect_states(states: &[(String, String)], array: &str, want: &[(usize, &str)]) {
    let expected: Vec<(String, String)> = want
        .iter()
        .map(|(task, s)| (format!("{array}_{task}"), s.to_string()))
        .collect();
    let mut expected = expected;
    expected.sort();
    assert_eq!(states, expected);
}

/// The frames of `dir` that are there: each byte-identical to the single-machine frame.
/// Hidden files may only be the temporary files of an interrupted atomic write.
fn check_frames_present(dir: &Path, reference: &Path) -> Vec<usize> {
    let mut present = Vec::new();
    for name in names(dir) {
        if name.starts_with('.') {
            assert!(
                name.ends_with(".tmp"),
                "{name}: not a frame nor a temporary file"
            );
            continue;
        }
        let frame: usize = name
            .strip_suffix(".png")
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{name}: not a frame"));
        assert_eq!(name, frame_name(frame));
        assert!(
            std::fs::read(dir.join(&name)).unwrap()
                == std::fs::read(reference.join(&name)).unwrap(),
            "{name} differs from the single-machine frame (partial or wrong)"
        );
        present.push(frame);
    }
    present
}

/// A complete turntable: 12 frames identical to the reference, the APNG holding exactly
/// their pixels, the GIF 12 frames of 64x64.
fn check_turntable(out: &Path, reference: &Path) {
    assert_eq!(
        check_frames_present(&out.join("frames"), reference),
        (0..FRAMES).collect::<Vec<_>>()
    );
    let file = std::io::BufReader::new(std::fs::File::open(out.join("turntable.png")).unwrap());
    let mut apng = png::Decoder::new(file).read_info().unwrap();
    let actl = apng.info().animation_control.expect("an animated PNG");
    assert_eq!(actl.num_frames as usize, FRAMES);
    for i in 0..FRAMES {
        let mut pixels = vec![0; apng.output_buffer_size().unwrap()];
        let info = apng.next_frame(&mut pixels).unwrap();
        pixels.truncate(info.buffer_size());
        let source = image::open(reference.join(frame_name(i)))
            .unwrap()
            .to_rgb8();
        assert_eq!((info.width, info.height), source.dimensions(), "frame {i}");
        assert_eq!(info.color_type, png::ColorType::Rgb, "frame {i}");
        assert!(pixels == source.into_raw(), "animation frame {i} differs");
    }
    let file = std::io::BufReader::new(std::fs::File::open(out.join("turntable.gif")).unwrap());
    let mut gif = gif::DecodeOptions::new().read_info(file).unwrap();
    assert_eq!((gif.width(), gif.height()), (64, 64));
    let mut count = 0;
    while let Some(frame) = gif.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (64, 64));
        count += 1;
    }
    assert_eq!(count, FRAMES, "GIF frames");
}

fn skip_or_fail(reason: &str) {
    if std::env::var("GOURAUD_REQUIRE_SLURM").is_ok_and(|v| v == "1") {
        panic!("Slurm is required (GOURAUD_REQUIRE_SLURM=1): {reason}");
    }
    eprintln!("SKIPPED: Slurm not available: {reason}");
}

#[test]
fn turntables_and_reports_as_slurm_job_arrays() {
    let started = Instant::now();
    let cluster = match Cluster::start() {
        Ok(c) => c,
        Err(reason) => return skip_or_fail(&reason),
    };
    let phase = |what: &str| {
        eprintln!(
            "slurm test: {what} at {:.1} s",
            started.elapsed().as_secs_f64()
        )
    };
    phase("cluster up");
    let gouraud = PathBuf::from(env!("CARGO_BIN_EXE_gouraud"));
    let work = write_scene(SCENE, &[]);
    let root = work.dir.path();
    // Job output goes to folders under the test's own temporary folder: the "shared" file
    // system of a one-node cluster.
    let reference = root.join("reference");
    let single = Command::new(&gouraud)
        .args(["render", "scene.toml", "--turntable", "12", "-o"])
        .arg(reference.join("%04d.png"))
        .current_dir(root)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(single.status.success(), "{}", stderr(&single));

    turntable_in_four_tasks(&cluster, &gouraud, root, &reference);
    phase("turntable gathered");
    failed_and_killed_tasks_are_rerun(&cluster, &gouraud, root, &reference);
    phase("failed tasks re-run");
    report_in_four_shards(&cluster, &gouraud, root);
    phase("report done");
}

fn turntable_in_four_tasks(cluster: &Cluster, gouraud: &Path, root: &Path, reference: &Path) {
    let (array, gather) = submit(
        cluster,
        gouraud,
        root,
        &[
            "scene.toml",
            "--out",
            "run",
            "--turntable",
            "12",
            "--tasks",
            "4",
        ],
    );
    let gathered = cluster.wait_for(&gather);
    let states = cluster.wait_for(&array);
    let run = root.join("run");
    let log = |name: &str| std::fs::read_to_string(run.join("logs").join(name)).unwrap_or_default();
    expect_states(
        &states,
        &array,
        &(0..TASKS).map(|t| (t, "COMPLETED")).collect::<Vec<_>>(),
    );
    assert_eq!(
        gathered,
        [(gather.clone(), "COMPLETED".to_string())],
        "{}",
        log(&format!("gather_{gather}.out"))
    );
    // Each task rendered its own shard, chosen by --shard auto from the array index.
    for t in 0..TASKS {
        let task_log = log(&format!("{array}_{t}.out"));
        assert!(
            task_log.contains(&format!("3 of 12 turntable frames, shard {t}/4")),
            "task {t}: {task_log}"
        );
    }
    check_turntable(&run, reference);
}

/// Task 2 cannot write frame 6 (a folder is in its way) and fails; task 1 is killed with
/// SIGKILL once its first frame (1) is on disk. The gather is cancelled; what is on disk is
/// whole frames only; re-submitting indices 1 and 2 completes the turntable.
fn failed_and_killed_tasks_are_rerun(
    cluster: &Cluster,
    gouraud: &Path,
    root: &Path,
    reference: &Path,
) {
    let out = root.join("retry");
    let frames = out.join("frames");
    std::fs::create_dir_all(frames.join(frame_name(6))).unwrap();
    let wrapper = root.join("gouraud-killing-task-1");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/sh\n\
             # Task 1's render is killed once its first frame is on disk; all else runs.\n\
             real='{real}'\n\
             if [ \"${{SLURM_ARRAY_TASK_ID:-}}\" != 1 ] || [ \"$1\" != render ]; then\n\
             exec \"$real\" \"$@\"\n\
             fi\n\
             \"$real\" \"$@\" &\n\
             pid=$!\n\
             n=0\n\
             while [ ! -e '{first}' ] && [ $n -lt 3000 ]; do sleep 0.01; n=$((n + 1)); done\n\
             kill -KILL $pid\n\
             wait $pid\n\
             exit 137\n",
            real = gouraud.display(),
            first = frames.join(frame_name(1)).display(),
        ),
    )
    .unwrap();
    set_mode(&wrapper, 0o755).unwrap();
    let args = [
        "scene.toml",
        "--out",
        "retry",
        "--turntable",
        "12",
        "--tasks",
        "4",
    ];
    let (array, gather) = submit(cluster, &wrapper, root, &args);
    let states = cluster.wait_for(&array);
    expect_states(
        &states,
        &array,
        &[
            (0, "COMPLETED"),
            (1, "FAILED"),
            (2, "FAILED"),
            (3, "COMPLETED"),
        ],
    );
    assert_eq!(
        cluster.wait_for(&gather),
        [(gather.clone(), "CANCELLED".to_string())],
        "the gather must not run after a failed task"
    );
    assert!(!out.join("turntable.png").exists());
    let task2 = std::fs::read_to_string(out.join("logs").join(format!("{array}_2.out"))).unwrap();
    assert!(
        task2.contains("0006.png") && task2.contains("is a directory"),
        "{task2}"
    );
    std::fs::remove_dir(frames.join(frame_name(6))).unwrap();
    let present = check_frames_present(&frames, reference);
    for f in [0, 4, 8, 3, 7, 11, 1] {
        assert!(present.contains(&f), "frame {f} missing: {present:?}");
    }
    assert!(!present.contains(&6), "{present:?}");

    let mut only = args.to_vec();
    only.extend(["--only", "1,2"]);
    let (array, gather) = submit(cluster, gouraud, root, &only);
    expect_states(
        &cluster.wait_for(&array),
        &array,
        &[(1, "COMPLETED"), (2, "COMPLETED")],
    );
    // Array indices 1 and 2 are shards 1 and 2 of 4 still, not shards of a 2-task array.
    for t in [1, 2] {
        let log = std::fs::read_to_string(out.join("logs").join(format!("{array}_{t}.out")))
            .unwrap_or_default();
        assert!(
            log.contains(&format!("3 of 12 turntable frames, shard {t}/4")),
            "task {t}: {log}"
        );
    }
    assert_eq!(
        cluster.wait_for(&gather),
        [(gather.clone(), "COMPLETED".to_string())]
    );
    check_turntable(&out, reference);
}

/// A 4-shard quick report, merged by the gather, against the same report on one machine:
/// the same files, the heat maps and renders byte-identical, report.json equal but for
/// timings and the device.
fn report_in_four_shards(cluster: &Cluster, gouraud: &Path, root: &Path) {
    let help = Command::new(gouraud)
        .args(["report", "--help"])
        .output()
        .unwrap();
    if !text(&help.stdout).contains("--merge") {
        eprintln!(
            "SKIPPED: report sharding not available (gouraud report --help has no --merge): \
             the 4-shard report was not run"
        );
        return;
    }
    // submit.sh hands the tasks the scene's absolute path, which the report names.
    let scene = root.join("report.toml");
    std::fs::write(&scene, REPORT_SCENE).unwrap();
    let quick = ["--quick", "--width", "64", "--height", "64"];
    let single = Command::new(gouraud)
        .arg("report")
        .arg(&scene)
        .args(["--out", "report-single"])
        .args(quick)
        .current_dir(root)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(single.status.success(), "{}", stderr(&single));
    let mut args = vec![
        "report.toml",
        "--out",
        "report-run",
        "--report",
        "--tasks",
        "4",
        "--",
    ];
    args.extend(quick);
    let (array, gather) = submit(cluster, gouraud, root, &args);
    let gathered = cluster.wait_for(&gather);
    expect_states(
        &cluster.wait_for(&array),
        &array,
        &(0..TASKS).map(|t| (t, "COMPLETED")).collect::<Vec<_>>(),
    );
    let merged = root.join("report-run");
    assert_eq!(
        gathered,
        [(gather.clone(), "COMPLETED".to_string())],
        "{}",
        std::fs::read_to_string(merged.join("logs").join(format!("gather_{gather}.out")))
            .unwrap_or_default()
    );
    let mut shards = names(&merged.join("shards"));
    shards.retain(|n| n.ends_with(".json"));
    assert_eq!(
        shards,
        (0..TASKS)
            .map(|i| format!("shard-{i}-of-4.json"))
            .collect::<Vec<_>>()
    );
    compare_reports(&root.join("report-single"), &merged);
}

/// Every file of the single-machine report is in the merged one; PNGs other than the
/// timing plot byte-identical; report.json equal once the keys about time and the device
/// are left out.
fn compare_reports(single: &Path, merged: &Path) {
    fn files(dir: &Path, base: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                files(&path, base, out);
            } else {
                out.push(path.strip_prefix(base).unwrap().to_path_buf());
            }
        }
    }
    let mut expected = Vec::new();
    files(single, single, &mut expected);
    for file in expected {
        let name = file.to_string_lossy();
        let merged_file = merged.join(&file);
        assert!(
            merged_file.exists(),
            "{name} missing from the merged report"
        );
        if name.ends_with(".png") && !name.contains("time") {
            assert!(
                std::fs::read(single.join(&file)).unwrap() == std::fs::read(&merged_file).unwrap(),
                "{name} differs"
            );
        }
    }
    fn untimed(v: serde_json::Value) -> serde_json::Value {
        match v {
            serde_json::Value::Object(map) => serde_json::Value::Object(
                map.into_iter()
                    .filter(|(k, _)| !k.contains("time") && !k.contains("device"))
                    .map(|(k, v)| (k, untimed(v)))
                    .collect(),
            ),
            serde_json::Value::Array(a) => {
                serde_json::Value::Array(a.into_iter().map(untimed).collect())
            }
            other => other,
        }
    }
    let json = |dir: &Path| -> serde_json::Value {
        untimed(serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap())
    };
    assert_eq!(json(single), json(merged), "report.json, timings aside");
}
