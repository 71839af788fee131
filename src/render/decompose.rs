//! The final image taken apart: the ambient term (with any emission), and the diffuse and the
//! specular term of each light, each as a scene of its own drawn with the same shading mode.
//! Per-vertex colours add linearly and interpolation is linear, so the parts sum to the
//! final image wherever nothing clamps (to within the 8-bit rounding of each part).

use glam::DVec3;

use crate::scene::{Scene, Terms};

/// One term of the model as a scene, and the name its image is saved under.
pub struct Part {
    /// `ambient`, `emission`, `light0.diffuse`, `light0.specular`, ...
    pub name: String,
    /// The scene with only that term (and that light) left.
    pub scene: Scene,
}

/// The parts of `scene`: only terms it asks for, only lights it has.
pub fn parts(scene: &Scene) -> Vec<Part> {
    let requested = scene.shading.terms;
    let mut out = Vec::new();
    let mut constant = scene.clone();
    constant.shading.terms = Terms {
        ambient: requested.ambient,
        ..Terms::NONE
    };
    constant.lights.clear();
    out.push(Part {
        name: if requested.ambient {
            "ambient"
        } else {
            "emission"
        }
        .to_string(),
        scene: constant,
    });
    let only = |diffuse, specular| Terms {
        diffuse,
        specular,
        ..Terms::NONE
    };
    for (i, light) in scene.lights.iter().enumerate() {
        for (on, name, terms) in [
            (requested.diffuse, "diffuse", only(true, false)),
            (requested.specular, "specular", only(false, true)),
        ] {
            if !on {
                continue;
            }
            let mut part = scene.clone();
            part.shading.terms = terms;
            part.lights = vec![light.clone()];
            // The emission belongs to the constant part alone.
            for object in &mut part.objects {
                object.material.ke = Some(DVec3::ZERO);
            }
            out.push(Part {
                name: format!("light{i}.{name}"),
                scene: part,
            });
        }
    }
    out
}

/// `out/render.png` and `light0.diffuse` give `out/render.light0.diffuse.png`.
pub fn part_path(output: &std::path::Path, part: &str) -> std::path::PathBuf {
    let stem = output
        .file_stem()
        .map_or("gouraud".into(), |s| s.to_string_lossy());
    let ext = output
        .extension()
        .map_or("png".into(), |e| e.to_string_lossy());
    output.with_file_name(format!("{stem}.{part}.{ext}"))
}
