//! The scene a command names (`gouraud::source`): a scene file, a model file, or none for the
//! built-in Exercise 1 scene; for `render`, `-` is a model read from standard input, its
//! format named by `--format`.

use std::path::Path;

use gouraud::mesh::ModelFormat;
use gouraud::render::PreparedScene;
use gouraud::source::{Loaded, Source};

use crate::{Failure, bad_input};

/// The scene `path` names, loaded (`allow_outside`: `--allow-outside`).
pub fn load(path: Option<&Path>, allow_outside: bool) -> Result<Loaded, gouraud::Error> {
    Source::from_path(path.map(Path::to_path_buf)).load(allow_outside)
}

/// As `load`, where `-` is a model read from standard input in `format` (`--format`, which
/// only `-` takes: a file's extension says its format).
pub fn open(
    path: Option<&Path>,
    format: Option<&str>,
    allow_outside: bool,
) -> Result<(Source, Loaded), Failure> {
    let stdin = path.is_some_and(|p| p.as_os_str() == "-");
    let source = match (stdin, format) {
        (true, None) => {
            return Err(bad_input(
                "-: a model read from standard input needs --format obj|ply|stl|glb (it has \
                 no file name to tell it by)",
            ));
        }
        (true, Some(name)) => Source::Stdin(ModelFormat::from_name(name).ok_or_else(|| {
            bad_input(format!(
                "--format {name:?}: expected obj, ply, stl, gltf or glb"
            ))
        })?),
        (false, Some(_)) => {
            return Err(bad_input(
                "--format: only for a model read from standard input ('-'); a file's \
                 extension says its format",
            ));
        }
        (false, None) => Source::from_path(path.map(Path::to_path_buf)),
    };
    let loaded = source.load(allow_outside)?;
    Ok((source, loaded))
}

/// `Loaded::prepare`, the load notes printed.
pub fn prepare(loaded: &mut Loaded) -> Result<PreparedScene, gouraud::Error> {
    let prepared = loaded.prepare()?;
    print_notes(&prepared);
    Ok(prepared)
}

/// The loaders' warnings and notes, on stderr.
pub fn print_notes(prepared: &PreparedScene) {
    for n in &prepared.notes {
        let kind = if n.warning { "warning" } else { "note" };
        eprintln!("gouraud: {kind}: {}", n.message);
    }
}
