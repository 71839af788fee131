//! A report split into shards (`gouraud report --shard I/N`) and merged (`--merge`): on one
//! machine the merged report equals the unsharded one in everything but the timings, and a
//! merge refuses shards that are missing, duplicated, of another split, another scene,
//! version or device, or whose pictures changed.

mod common;
#[path = "common/knot.rs"]
mod knot;

use std::path::Path;

use common::*;
use serde_json::Value;

const OPTIONS: [&str; 7] = [
    "--quick", "--width", "48", "--height", "40", "--frames", "2",
];

fn report(cwd: &Path, args: &[&str]) -> std::process::Output {
    let mut all = vec!["report"];
    all.extend_from_slice(args);
    gouraud(&all, cwd)
}

/// A scene folder with the knot, its unsharded report in `whole/` and 4 shards in `shards/`.
fn sharded() -> SceneDir {
    let dir = write_scene(
        knot::KNOT_SCENE,
        &[("knot.obj", &knot::torus_knot_obj(48, 12))],
    );
    let cwd = dir.dir.path();
    let mut args = vec!["scene.toml", "--out", "whole"];
    args.extend(OPTIONS);
    let run = report(cwd, &args);
    assert!(run.status.success(), "{}", stderr(&run));
    for i in 0..4 {
        let shard = format!("{i}/4");
        let mut args = vec!["scene.toml", "--out", "shards", "--shard", &shard];
        args.extend(OPTIONS);
        let run = report(cwd, &args);
        assert!(run.status.success(), "{shard}: {}", stderr(&run));
        assert!(cwd.join(format!("shards/shard-{i}-of-4.json")).exists());
    }
    assert!(
        !cwd.join("shards/report.md").exists(),
        "a shard writes no report"
    );
    dir
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// report.json without the timings.
fn untimed_json(path: &Path) -> Value {
    let mut json = read_json(path);
    for run in json["runs"].as_array_mut().unwrap() {
        let run = run.as_object_mut().unwrap();
        for key in ["time_s", "gpu_time_s", "wall_time_s"] {
            assert!(run.remove(key).is_some(), "{key}");
        }
    }
    json
}

/// report.md without the timings: the time column of each table, and the better-buy table
/// (which picks runs by time).
fn untimed_markdown(path: &Path) -> String {
    let md = std::fs::read_to_string(path).unwrap();
    let (before, after) = md
        .split_once("## The better buy")
        .expect("a better-buy table");
    let closing = after.lines().last().unwrap();
    let mut out = String::new();
    let mut time_column = None;
    for line in before.lines() {
        if !line.starts_with('|') {
            time_column = None;
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let cells: Vec<&str> = line.split('|').collect();
        let column = *time_column.get_or_insert_with(|| {
            cells
                .iter()
                .position(|c| c.trim() == "time (ms)")
                .expect("a time column")
        });
        let kept: Vec<&str> = cells
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != column)
            .map(|(_, c)| *c)
            .collect();
        out.push_str(&kept.join("|"));
        out.push('\n');
    }
    out.push_str(closing);
    out
}

/// Every picture of a report folder, relative path -> bytes.
fn pictures(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["heat", "render"] {
        for entry in std::fs::read_dir(dir.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            let name = format!("{sub}/{}", path.file_name().unwrap().to_string_lossy());
            out.push((name, std::fs::read(&path).unwrap()));
        }
    }
    out.push((
        "reference.png".to_string(),
        std::fs::read(dir.join("reference.png")).unwrap(),
    ));
    out.sort();
    out
}

#[test]
fn a_merged_report_equals_the_unsharded_one_but_for_its_timings() {
    let dir = sharded();
    let cwd = dir.dir.path();
    let run = report(cwd, &["--merge", "shards", "--out", "merged"]);
    assert!(run.status.success(), "{}", stderr(&run));

    let whole = untimed_json(&cwd.join("whole/report.json"));
    assert_eq!(whole["runs"].as_array().unwrap().len(), 15);
    assert_eq!(whole, untimed_json(&cwd.join("merged/report.json")));
    let md = untimed_markdown(&cwd.join("whole/report.md"));
    assert!(md.contains("| 1/64 |") && !md.contains("time (ms)"), "{md}");
    assert_eq!(md, untimed_markdown(&cwd.join("merged/report.md")));
    let (a, b) = (pictures(&cwd.join("whole")), pictures(&cwd.join("merged")));
    assert_eq!(a.len(), 15 * 3 + 1);
    assert_eq!(
        a.iter().map(|p| &p.0).collect::<Vec<_>>(),
        b.iter().map(|p| &p.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs");
    }
    assert!(image::open(cwd.join("merged/error_vs_time.png")).is_ok());
    // Merged in place, into the shards' own folder, too.
    let run = report(cwd, &["--merge", "shards"]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert_eq!(whole, untimed_json(&cwd.join("shards/report.json")));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

fn edit_json(path: &Path, edit: impl FnOnce(&mut Value)) {
    let mut json = read_json(path);
    edit(&mut json);
    std::fs::write(path, serde_json::to_string_pretty(&json).unwrap()).unwrap();
}

/// Merges a copy of the shards changed by `change`; returns the exit status and stderr.
fn merge_changed(
    cwd: &Path,
    name: &str,
    change: impl FnOnce(&Path),
    extra: &[&str],
) -> (i32, String) {
    let copy = cwd.join(name);
    copy_dir(&cwd.join("shards"), &copy);
    change(&copy);
    let out = format!("{name}-out");
    let mut args = vec!["--merge", name, "--out", &out];
    args.extend_from_slice(extra);
    let run = report(cwd, &args);
    let code = run.status.code().unwrap();
    if code != 0 {
        assert!(
            !cwd.join(&out).exists(),
            "{name}: nothing written on a refused merge"
        );
    }
    (code, stderr(&run))
}

/// What a case does to its copy of the shards.
type Change = Box<dyn FnOnce(&Path)>;

#[test]
fn a_merge_refuses_shards_that_do_not_make_one_sweep() {
    let dir = sharded();
    let cwd = dir.dir.path();
    let cases: Vec<(&str, Change, &str)> = vec![
        (
            "missing",
            Box::new(|d: &Path| std::fs::remove_file(d.join("shard-2-of-4.json")).unwrap()),
            "missing shard-2-of-4.json",
        ),
        (
            "duplicated",
            Box::new(|d: &Path| {
                std::fs::copy(d.join("shard-0-of-4.json"), d.join("shard-3-of-4.json")).unwrap();
            }),
            "holds shard 0/4 (duplicated from shard-0-of-4.json?)",
        ),
        (
            "split",
            Box::new(|d: &Path| {
                std::fs::copy(d.join("shard-0-of-4.json"), d.join("shard-0-of-2.json")).unwrap();
                edit_json(&d.join("shard-0-of-2.json"), |j| j["count"] = 2.into());
            }),
            "shards of different splits (of 2: shard-0-of-2.json; of 4: shard-0-of-4.json",
        ),
        (
            "scene",
            Box::new(|d: &Path| {
                edit_json(&d.join("shard-1-of-4.json"), |j| {
                    j["identity"]["meshes"][0]["sha256"] = "0".repeat(64).into();
                });
            }),
            "shard-1-of-4.json come from another scene",
        ),
        (
            "version",
            Box::new(|d: &Path| {
                edit_json(&d.join("shard-1-of-4.json"), |j| {
                    j["gouraud_version"] = "0.0.1".into();
                });
            }),
            "shard-1-of-4.json were made by another gouraud version",
        ),
        (
            "options",
            Box::new(|d: &Path| {
                edit_json(&d.join("shard-3-of-4.json"), |j| {
                    j["setup"]["frames"] = 9.into()
                });
            }),
            "shard-3-of-4.json were made with other report options",
        ),
        (
            "reference",
            Box::new(|d: &Path| {
                edit_json(&d.join("shard-2-of-4.json"), |j| {
                    j["reference"]["sha256"] = "f".repeat(64).into();
                });
            }),
            "shard-2-of-4.json made another reference picture",
        ),
        (
            "device",
            Box::new(|d: &Path| {
                edit_json(&d.join("shard-1-of-4.json"), |j| {
                    j["setup"]["device"] = "Other GPU".into();
                });
            }),
            "shard-1-of-4.json: Other GPU",
        ),
        (
            "picture",
            Box::new(|d: &Path| {
                std::fs::copy(d.join("render/flat_0.png"), d.join("render/flat_1.png")).unwrap();
            }),
            "render/flat_1.png: missing, or not the picture its shard wrote",
        ),
    ];
    for (name, change, message) in cases {
        let (code, err) = merge_changed(cwd, name, change, &[]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(message), "{name}: {err}");
    }
    let run = report(cwd, &["--merge", "whole", "--out", "nothing"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("no shard files"), "{}", stderr(&run));
    let mut args = vec!["scene.toml", "--out", "bad-shard", "--shard", "4/4"];
    args.extend(OPTIONS);
    let run = report(cwd, &args);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("--shard '4/4'"), "{}", stderr(&run));
    assert!(!cwd.join("bad-shard").exists());
}

#[test]
fn shards_from_several_devices_merge_with_their_devices_named() {
    let dir = sharded();
    let cwd = dir.dir.path();
    let relabel = |d: &Path| {
        edit_json(&d.join("shard-1-of-4.json"), |j| {
            j["setup"]["device"] = "Other GPU".into();
            for r in j["runs"].as_array_mut().unwrap() {
                r["run"]["device"] = "Other GPU".into();
            }
        });
    };
    let (code, err) = merge_changed(cwd, "devices", relabel, &["--allow-devices"]);
    assert_eq!(code, 0, "{err}");
    let json = read_json(&cwd.join("devices-out/report.json"));
    let runs = json["runs"].as_array().unwrap();
    // Shard 1 of 4 made runs 1, 5, 9 and 13 of the sweep.
    for (k, r) in runs.iter().enumerate() {
        let other = r["device"] == "Other GPU";
        assert_eq!(other, k % 4 == 1, "run {k}: {r}");
    }
    let md = std::fs::read_to_string(cwd.join("devices-out/report.md")).unwrap();
    assert!(
        md.contains("- devices: ") && md.contains("; Other GPU"),
        "{md}"
    );
    assert!(
        md.contains("| time (ms) | device |") && md.contains("| Other GPU |"),
        "{md}"
    );
}

#[test]
fn a_shard_from_a_slurm_array_and_too_many_shards() {
    let dir = write_scene(
        "[[object]]\nshape = \"sphere\"\n[[light]]\nposition = [1.0, 2.0, 3.0]\n",
        &[],
    );
    let cwd = dir.dir.path();
    // Task 5 of `--array=4-7`: shard 1 of 4.
    let mut args = vec!["report", "scene.toml", "--out", "auto", "--shard", "auto"];
    args.extend(OPTIONS);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(&args)
        .current_dir(cwd)
        .env("SLURM_ARRAY_TASK_ID", "5")
        .env("SLURM_ARRAY_TASK_MIN", "4")
        .env("SLURM_ARRAY_TASK_MAX", "7")
        .env("SLURM_ARRAY_TASK_COUNT", "4")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", stderr(&run));
    let shard = read_json(&cwd.join("auto/shard-1-of-4.json"));
    let positions: Vec<u64> = shard["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["position"].as_u64().unwrap())
        .collect();
    // --quick on a sphere: 5 tessellations x 3 modes = 15 runs; shard 1 of 4 has 1, 5, 9, 13.
    assert_eq!(positions, [1, 5, 9, 13]);
    // 16 shards for 15 runs would leave one with nothing: refused before anything is written.
    let mut args = vec!["scene.toml", "--out", "many", "--shard", "0/16"];
    args.extend(OPTIONS);
    let run = report(cwd, &args);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("16 shards for 15 runs"),
        "{}",
        stderr(&run)
    );
    assert!(!cwd.join("many").exists());
}
