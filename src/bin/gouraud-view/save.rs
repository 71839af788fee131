//! Saving the edited scene as a scene file: `gouraud::scene::scene_to_toml` (shared with
//! `gouraud render --save-scene`), written atomically.

use std::path::Path;

use gouraud::scene::{Scene, ShadingMode};

pub fn mode_name(mode: ShadingMode) -> &'static str {
    gouraud::scene::mode_name(mode)
}

/// Writes `scene` to `path` atomically (a temporary file beside it, synced, renamed over it).
pub fn save_scene(scene: &Scene, path: &Path) -> anyhow::Result<()> {
    let text = gouraud::scene::scene_to_toml(scene, "gouraud-view")
        .map_err(|e| anyhow::anyhow!("cannot write the scene as a scene file: {e}"))?;
    gouraud::output::write_atomic(path, text.as_bytes())?;
    Ok(())
}
