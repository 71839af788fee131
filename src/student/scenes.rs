//! The scenes a check draws: the built-in set that covers the lecture (its exercises, the
//! light behind the object, a close light, a non-uniform scale, flat and smooth shading),
//! or the user's scene files; and each scene's term passes, the terms taken apart.

use std::path::Path;

use crate::scene::{Scene, Terms, parse_scene_str};

/// A scene of a check and the name its verdict gives it.
#[derive(Clone, Debug)]
pub struct CheckScene {
    /// The name the verdict gives it (the file's stem, or the built-in scene's).
    pub name: String,
    /// The scene.
    pub scene: Scene,
}

/// A built-in scene: its name, its text (compiled in) and the file it is, relative to the
/// repository.
macro_rules! builtin {
    ($name:literal, $file:literal) => {
        ($name, include_str!(concat!("../../", $file)), $file)
    };
}

/// The built-in scenes: name, text, and the file it is (for messages).
pub const BUILTIN_SCENES: [(&str, &str, &str); 9] = [
    builtin!("exercise-1", "examples/exercise-1-yellow-metal.toml"),
    builtin!(
        "exercise-48-plastic",
        "examples/exercise-48-red-plastic.toml"
    ),
    builtin!("exercise-48-metal", "examples/exercise-48-red-metal.toml"),
    builtin!("exercise-6", "examples/exercise-6-two-cubes.toml"),
    builtin!("light-behind", "examples/check/light-behind.toml"),
    builtin!("close-light", "examples/check/close-light.toml"),
    builtin!("non-uniform-scale", "examples/check/non-uniform-scale.toml"),
    builtin!("flat", "examples/flat.toml"),
    builtin!("smooth", "examples/smooth.toml"),
];

/// The built-in scenes, parsed (they use shapes only: no file is read).
pub fn builtin() -> Vec<CheckScene> {
    BUILTIN_SCENES
        .iter()
        .map(|(name, text, path)| CheckScene {
            name: name.to_string(),
            scene: parse_scene_str(text, Path::new(path))
                .expect("the built-in check scenes are valid (a unit test parses them)"),
        })
        .collect()
}

/// The built-in scene called `name`.
pub fn builtin_named(name: &str) -> Option<CheckScene> {
    builtin().into_iter().find(|s| s.name == name)
}

/// A scene file, named by its file name without `.toml`.
pub fn from_file(path: &Path) -> Result<CheckScene, crate::scene::SceneError> {
    let scene = Scene::from_file(path)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    Ok(CheckScene { name, scene })
}

/// One picture of a scene: the terms it draws, named by the term it adds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TermPass {
    /// "ambient", "diffuse" or "specular": the term this pass adds to the one before.
    pub term: &'static str,
    /// The terms drawn: this one and those before it.
    pub terms: Terms,
}

/// The lecture's three terms, in the order they are added.
pub const TERMS: [&str; 3] = ["ambient", "diffuse", "specular"];

/// The passes of a scene: ambient alone, ambient + diffuse, all three (each only with the
/// terms the scene itself draws; a term the scene leaves out has no pass). The last is the
/// scene as it is.
pub fn passes(scene: &Scene) -> Vec<TermPass> {
    let asked = scene.shading.terms;
    let mut terms = Terms::NONE;
    let mut out = Vec::new();
    for term in TERMS {
        let (on, slot) = match term {
            "ambient" => (asked.ambient, &mut terms.ambient),
            "diffuse" => (asked.diffuse, &mut terms.diffuse),
            _ => (asked.specular, &mut terms.specular),
        };
        if on {
            *slot = true;
            out.push(TermPass { term, terms });
        }
    }
    out
}

/// `scene` drawing only `terms`.
pub fn with_terms(scene: &Scene, terms: Terms) -> Scene {
    let mut s = scene.clone();
    s.shading.terms = terms;
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_scenes_parse_and_take_the_terms_apart() {
        let scenes = builtin();
        assert_eq!(scenes.len(), 9);
        for s in &scenes {
            let p = passes(&s.scene);
            assert_eq!(
                p.iter().map(|p| p.term).collect::<Vec<_>>(),
                TERMS,
                "{}",
                s.name
            );
            assert_eq!(p.last().unwrap().terms, s.scene.shading.terms);
        }
        assert!(builtin_named("flat").is_some());
    }

    #[test]
    fn a_term_the_scene_leaves_out_has_no_pass() {
        let mut scene = builtin_named("smooth").unwrap().scene;
        scene.shading.terms.diffuse = false;
        let p = passes(&scene);
        assert_eq!(
            p.iter().map(|p| p.term).collect::<Vec<_>>(),
            ["ambient", "specular"]
        );
        assert!(p[1].terms.specular && p[1].terms.ambient && !p[1].terms.diffuse);
    }
}
