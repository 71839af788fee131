//! The built-in default scene: the lecture's Exercise 1, kept as an example file so that the
//! scene a user gets with no argument is one they can read, copy and edit.

use std::path::Path;

use super::{Scene, parse_scene_str};

const EXERCISE_1: &str = include_str!("../../examples/exercise-1-yellow-metal.toml");

pub fn exercise_1() -> Scene {
    let mut scene = parse_scene_str(
        EXERCISE_1,
        Path::new("examples/exercise-1-yellow-metal.toml"),
    )
    .expect("the built-in scene is valid (checked by a unit test)");
    scene.source = None;
    scene
}

#[cfg(test)]
mod tests {
    #[test]
    fn builtin_scene_parses() {
        let s = super::exercise_1();
        assert_eq!(s.lights.len(), 1);
        assert_eq!(s.objects.len(), 1);
    }
}
