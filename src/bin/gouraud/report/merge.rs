//! A report split across machines: `--shard I/N` makes runs I, I+N, ... of the sweep's ordered
//! list and writes them, with everything a merge needs, to DIR/shard-I-of-N.json (the scene's
//! identity, gouraud's version, the device, the setup, each run's figures and the SHA-256 of
//! each picture it wrote beside it); `--merge DIR` checks that the shards are one whole sweep
//! and writes the report a single run writes.
//!
//! Refused (bad input, naming the files): shards missing, duplicated, of another split, from
//! another scene (by content), another gouraud version, other report options, or another
//! device. Shards timed on different devices are merged with `--allow-devices`, and then
//! every time in the report is labelled with its device: their times are not comparable.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::json::{FileHash, SceneIdentity, sha256};
use super::{Run, Setup, reference_name, write_report};
use crate::{Failure, bad_input};

const FORMAT: &str = "gouraud report shard 1";

#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct ShardFile {
    format: String,
    gouraud_version: String,
    index: usize,
    count: usize,
    identity: SceneIdentity,
    setup: Setup,
    /// The runs of the whole sweep.
    planned_runs: usize,
    runs: Vec<ShardRun>,
    /// The reference picture (relative path and hash).
    reference: FileHash,
}

#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct ShardRun {
    /// The run's place in the sweep's order.
    position: usize,
    run: Run,
    pictures: Vec<FileHash>,
}

fn shard_name(index: usize, count: usize) -> String {
    format!("shard-{index}-of-{count}.json")
}

/// A picture the shard wrote, relative to `dir`, with its hash.
fn picture(dir: &Path, relative: &str) -> Result<FileHash, Failure> {
    let path = dir.join(relative);
    let bytes = std::fs::read(&path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read back: {e}", path.display()))?;
    Ok(FileHash {
        path: relative.to_string(),
        sha256: sha256(&bytes),
    })
}

/// Writes DIR/shard-I-of-N.json for the runs made here (with their places in the sweep).
pub fn write_shard(
    dir: &Path,
    index: usize,
    count: usize,
    identity: &SceneIdentity,
    setup: &Setup,
    planned_runs: usize,
    runs: &[(usize, Run)],
) -> Result<PathBuf, Failure> {
    let shard_runs = runs.iter().map(|(position, run)| {
        let pictures = [&run.heat_map, &run.flip_map, &run.image].into_iter();
        Ok(ShardRun {
            position: *position,
            run: run.clone(),
            pictures: pictures
                .map(|p| picture(dir, p))
                .collect::<Result<_, _>>()?,
        })
    });
    let shard = ShardFile {
        format: FORMAT.to_string(),
        gouraud_version: env!("CARGO_PKG_VERSION").to_string(),
        index,
        count,
        identity: identity.clone(),
        setup: setup.clone(),
        planned_runs,
        runs: shard_runs.collect::<Result<_, Failure>>()?,
        reference: picture(dir, reference_name(setup.reference))?,
    };
    let path = dir.join(shard_name(index, count));
    let text = serde_json::to_string_pretty(&shard).expect("numbers and strings serialise");
    gouraud::output::write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// The shard files in `dir`, by name, parsed.
fn read_shards(dir: &Path) -> Result<Vec<(String, ShardFile)>, Failure> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| bad_input(format!("{}: cannot read the folder: {e}", dir.display())))?;
    let mut shards = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| bad_input(format!("{}: cannot read: {e}", dir.display())))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((index, count)) = parse_name(&name) else {
            continue;
        };
        let path = entry.path();
        let shown = path.display();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| bad_input(format!("{shown}: cannot read: {e}")))?;
        let shard: ShardFile = serde_json::from_str(&text)
            .map_err(|e| bad_input(format!("{shown}: not a gouraud report shard: {e}")))?;
        if shard.format != FORMAT {
            return Err(bad_input(format!(
                "{shown}: format '{}', this gouraud reads '{FORMAT}'",
                shard.format
            )));
        }
        if (shard.index, shard.count) != (index, count) {
            let owner = shard_name(shard.index, shard.count);
            return Err(bad_input(format!(
                "{shown}: holds shard {}/{} (duplicated from {owner}?), not {index}/{count} as \
                 its name says",
                shard.index, shard.count
            )));
        }
        shards.push((name, shard));
    }
    shards.sort_by_key(|(_, s)| s.index);
    Ok(shards)
}

/// `shard-I-of-N.json` -> (I, N).
fn parse_name(name: &str) -> Option<(usize, usize)> {
    let rest = name.strip_prefix("shard-")?.strip_suffix(".json")?;
    let (i, n) = rest.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The names of the shards that differ from the first in `key`, or None when all agree.
fn odd_ones<T: PartialEq>(
    shards: &[(String, ShardFile)],
    key: impl Fn(&ShardFile) -> T,
) -> Option<String> {
    let first = key(&shards[0].1);
    let odd = shards.iter().filter(|(_, s)| key(s) != first);
    let odd = crate::joined(odd.map(|(n, _)| n), ", ");
    (!odd.is_empty()).then_some(odd)
}

/// Checks the shards in `dir` and writes the report to `out`.
pub fn merge(dir: &Path, out: &Path, allow_devices: bool) -> Result<(), Failure> {
    let shards = read_shards(dir)?;
    let shown = dir.display();
    if shards.is_empty() {
        return Err(bad_input(format!(
            "{shown}: no shard files (shard-I-of-N.json) to merge"
        )));
    }
    let refuse = |what: String| bad_input(format!("{shown}: cannot merge: {what}"));
    let devices = check_alike(&shards, allow_devices).map_err(refuse)?;
    let runs = gather_runs(&shards).map_err(refuse)?;
    // The pictures are the ones the shards wrote.
    let first = &shards[0].1;
    let mut pictures: Vec<&FileHash> = vec![&first.reference];
    for r in runs.values() {
        pictures.extend(&r.pictures);
    }
    for p in &pictures {
        let path = dir.join(&p.path);
        let same = std::fs::read(&path).is_ok_and(|bytes| sha256(&bytes) == p.sha256);
        if !same {
            return Err(refuse(format!(
                "{}: missing, or not the picture its shard wrote (SHA-256 {})",
                path.display(),
                p.sha256
            )));
        }
    }

    let mut setup = first.setup.clone();
    setup.device = devices.join("; ");
    let runs: Vec<Run> = runs.into_values().map(|r| r.run.clone()).collect();
    if !same_folder(dir, out) {
        for p in &pictures {
            let to = out.join(&p.path);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).map_err(|e| {
                    anyhow::anyhow!("{}: cannot create the folder: {e}", parent.display())
                })?;
            }
            let from = dir.join(&p.path);
            let bytes = std::fs::read(&from)
                .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", from.display()))?;
            gouraud::output::write_atomic(&to, &bytes)?;
        }
    }
    write_report(&setup, &runs, out)?;
    eprintln!(
        "gouraud: merged {} shards ({} runs) of the report of {} into {}",
        shards.len(),
        runs.len(),
        setup.scene,
        out.display()
    );
    Ok(())
}

/// Checks that the shards are one split of one sweep, made alike (version, scene, options,
/// reference, device unless `allow_devices`); the devices that timed them, in order.
fn check_alike(shards: &[(String, ShardFile)], allow_devices: bool) -> Result<Vec<String>, String> {
    let (first_name, first) = (&shards[0].0, &shards[0].1);
    if odd_ones(shards, |s| s.count).is_some() {
        let mut splits: BTreeMap<usize, Vec<&str>> = BTreeMap::new();
        for (name, s) in shards {
            splits.entry(s.count).or_default().push(name);
        }
        let list = splits
            .iter()
            .map(|(n, names)| format!("of {n}: {}", names.join(", ")));
        let list = crate::joined(list, "; ");
        return Err(format!(
            "the folder holds shards of different splits ({list})"
        ));
    }
    let present: Vec<usize> = shards.iter().map(|(_, s)| s.index).collect();
    let missing = (0..first.count).filter(|i| !present.contains(i));
    let missing = crate::joined(missing.map(|i| shard_name(i, first.count)), ", ");
    if !missing.is_empty() {
        return Err(format!("missing {missing}"));
    }
    let ours = env!("CARGO_PKG_VERSION");
    if let Some(odd) = odd_ones(shards, |s| s.gouraud_version.clone()) {
        return Err(format!(
            "{odd} were made by another gouraud version than {first_name} ({})",
            first.gouraud_version
        ));
    }
    if first.gouraud_version != ours {
        return Err(format!(
            "the shards were made by gouraud {}, this is gouraud {ours}",
            first.gouraud_version
        ));
    }
    if let Some(odd) = odd_ones(shards, |s| s.identity.hashes()) {
        return Err(format!(
            "{odd} come from another scene than {first_name} ({}, SHA-256 {})",
            first.identity.scene.path, first.identity.scene.sha256
        ));
    }
    if let Some(odd) = odd_ones(shards, |s| Setup {
        device: String::new(),
        scene: String::new(),
        ..s.setup.clone()
    }) {
        return Err(format!(
            "{odd} were made with other report options (size, frames, --quick), another time \
             source or another sub-pixel precision than {first_name}"
        ));
    }
    if let Some(odd) = odd_ones(shards, |s| s.reference.clone()) {
        return Err(format!(
            "{odd} made another reference picture than {first_name}"
        ));
    }
    let mut devices: Vec<String> = Vec::new();
    for (_, s) in shards {
        if !devices.contains(&s.setup.device) {
            devices.push(s.setup.device.clone());
        }
    }
    if devices.len() > 1 && !allow_devices {
        let list = shards
            .iter()
            .map(|(n, s)| format!("{n}: {}", s.setup.device));
        return Err(format!(
            "the shards were timed on different devices ({}); their times are not comparable \
             (--allow-devices merges them, each time labelled with its device)",
            crate::joined(list, "; ")
        ));
    }
    Ok(devices)
}

/// Every run of the sweep, once, from the shard it belongs to, by its place in the sweep.
fn gather_runs(shards: &[(String, ShardFile)]) -> Result<BTreeMap<usize, &ShardRun>, String> {
    let mut runs: BTreeMap<usize, (&str, &ShardRun)> = BTreeMap::new();
    for (name, s) in shards {
        for r in &s.runs {
            if r.position >= s.planned_runs || r.position % s.count != s.index {
                return Err(format!(
                    "{name} holds run {} of {}, which is not its share",
                    r.position, s.planned_runs
                ));
            }
            if let Some((other, _)) = runs.insert(r.position, (name, r)) {
                return Err(format!("run {} is in both {other} and {name}", r.position));
            }
        }
    }
    let (first_name, planned) = (&shards[0].0, shards[0].1.planned_runs);
    if let Some(odd) = odd_ones(shards, |s| s.planned_runs) {
        return Err(format!("{odd} plan another sweep than {first_name}"));
    }
    if runs.len() != planned {
        let absent = crate::joined((0..planned).filter(|p| !runs.contains_key(p)), ", ");
        return Err(format!("runs {absent} are in no shard"));
    }
    Ok(runs.into_iter().map(|(k, (_, r))| (k, r)).collect())
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn shard_names() {
        assert_eq!(super::parse_name("shard-2-of-4.json"), Some((2, 4)));
        assert_eq!(super::shard_name(2, 4), "shard-2-of-4.json");
        for bad in [
            "shard-2-of-4.png",
            "shard-x-of-4.json",
            "report.json",
            "shard-2.json",
        ] {
            assert_eq!(super::parse_name(bad), None, "{bad}");
        }
    }
}
