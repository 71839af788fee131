//! report.json (one record per run, through serde_json), and what names a scene across
//! machines: its file and its meshes' files by SHA-256.

use std::io::Read as _;
use std::path::Path;

use gouraud::scene::{Geometry, Scene};
use sha2::Digest as _;

use super::{ReferenceKind, Run, Setup};
use crate::Failure;

/// report.json.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Report {
    pub scene: String,
    /// The device of every run (each run names its own too; after a merge of shards from
    /// several devices, all of them).
    pub device: String,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub time_source: String,
    pub reference: ReferenceKind,
    pub highlight_peak: Option<(u32, u32)>,
    pub notes: Vec<String>,
    pub runs: Vec<Run>,
}

pub fn write_report(setup: &Setup, runs: &[Run], path: &Path) -> Result<(), Failure> {
    let report = Report {
        scene: setup.scene.clone(),
        device: setup.device.clone(),
        width: setup.width,
        height: setup.height,
        frames: setup.frames,
        time_source: if setup.timestamps {
            "gpu timestamps"
        } else {
            "wall clock"
        }
        .to_string(),
        reference: setup.reference,
        highlight_peak: setup.peak,
        notes: setup.notes.clone(),
        runs: runs.to_vec(),
    };
    let mut text = serde_json::to_string_pretty(&report).expect("numbers and strings serialise");
    text.push('\n');
    Ok(gouraud::output::write_atomic(path, text.as_bytes())?)
}

/// A file and the SHA-256 of its bytes (hex, as `sha256sum` prints it).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FileHash {
    pub path: String,
    pub sha256: String,
}

/// What a scene is, wherever it is read: its file and every OBJ it names.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SceneIdentity {
    pub scene: FileHash,
    pub meshes: Vec<FileHash>,
}

impl SceneIdentity {
    pub fn of(scene: &Scene) -> Result<SceneIdentity, Failure> {
        let scene_file = match &scene.source {
            Some(path) => hash_file(path)?,
            // The built-in scene is part of the program: its version names it.
            None => FileHash {
                path: scene.display_name(),
                sha256: format!("built-in scene of gouraud {}", env!("CARGO_PKG_VERSION")),
            },
        };
        let meshes = scene
            .objects
            .iter()
            .filter_map(|o| match &o.geometry {
                Geometry::Mesh(path) => Some(hash_file(path)),
                _ => None,
            })
            .collect::<Result<_, _>>()?;
        Ok(SceneIdentity {
            scene: scene_file,
            meshes,
        })
    }

    /// The hashes of its files: two shards with the same read the same files (the paths
    /// may differ between machines).
    pub fn hashes(&self) -> Vec<String> {
        std::iter::once(&self.scene)
            .chain(&self.meshes)
            .map(|f| f.sha256.clone())
            .collect()
    }
}

/// SHA-256 of a file, read in blocks (an OBJ may be large). An unreadable file is bad input.
fn hash_file(path: &Path) -> Result<FileHash, Failure> {
    let fail =
        |e: std::io::Error| crate::bad_input(format!("{}: cannot read: {e}", path.display()));
    let mut file = std::fs::File::open(path).map_err(fail)?;
    let mut hasher = sha2::Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buffer).map_err(fail)?;
        if n == 0 {
            break;
        }
        hasher.update(&buffer[..n]);
    }
    Ok(FileHash {
        path: path.display().to_string(),
        sha256: hex(&hasher.finalize()),
    })
}

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of bytes in memory, hex.
pub fn sha256(bytes: &[u8]) -> String {
    hex(&sha2::Sha256::digest(bytes))
}

#[cfg(test)]
mod tests {
    #[test]
    fn sha256_of_abc_is_the_standard_vector() {
        // FIPS 180-2, appendix B.1.
        assert_eq!(
            super::sha256(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
