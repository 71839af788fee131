//! `gouraud render --explain`: what the scene uses, and what was left out.

use gouraud::mesh::VertexLayout;
use gouraud::render::{FlatMethod, PreparedScene, Renderer};
use gouraud::scene::{NormalSource, Scene};

pub fn print(scene: &Scene, prepared: &PreparedScene, renderer: &Renderer) {
    let mut out = Vec::new();
    shading(&mut out, scene, prepared, renderer);
    resources(&mut out, prepared, renderer);
    println!("{}", out.join("\n"));
}

/// What the scene is lit and shaded with: the terms, the lights, the pipeline, the normals.
fn shading(out: &mut Vec<String>, scene: &Scene, prepared: &PreparedScene, renderer: &Renderer) {
    let plan = &prepared.plan;
    let info = renderer.gpu().info();
    let gpu_scene = renderer.scene();
    out.push(format!("scene: {}", scene.display_name()));
    out.push(format!("device: {} ({})", info.name, info.kind_name()));
    out.push(format!(
        "terms requested: [{}]; evaluated: [{}]",
        plan.requested.names().join(", "),
        plan.used.names().join(", ")
    ));
    out.push(format!(
        "lights: {} of {} in the light loop",
        plan.lights.len(),
        scene.lights.len()
    ));
    out.push(if plan.variant.per_fragment {
        format!(
            "pipeline: 1 (eye.vert vertex shader, {} fragment shader: per-fragment lighting)",
            plan.variant_name()
        )
    } else {
        format!(
            "pipeline: 1 ({} vertex shader, {} fragment shader)",
            plan.variant_name(),
            if plan.variant.flat { "flat" } else { "smooth" }
        )
    });
    out.push(format!(
        "beyond the lecture: {}",
        if plan.extended.is_empty() {
            "nothing (the lecture's model only)".to_string()
        } else {
            plan.extended.join(", ")
        }
    ));
    if plan.emission {
        out.push("emission: added with the per-material constant".to_string());
    }
    if let Some(method) = gpu_scene.flat_method() {
        out.push(format!(
            "flat shading: {}",
            match method {
                FlatMethod::ProvokingVertexExt =>
                    "last vertex through VK_EXT_provoking_vertex (LAST_VERTEX)",
                FlatMethod::RotatedIndices =>
                    "last vertex by rotating each triangle's indices (no VK_EXT_provoking_vertex)",
            }
        ));
    }
    match plan.normals {
        Some(n) => out.push(format!(
            "normals: {:?}, crease angle {} degrees{}",
            n.source,
            n.crease_angle_deg,
            if n.source == NormalSource::File {
                ""
            } else {
                " (the models' own normals are left out: a shape makes none, a file's are \
                 dropped before anything else is done with its mesh)"
            }
        )),
        None => out.push("normals: none".to_string()),
    }
    if plan.vertex_colors {
        for o in prepared.objects.iter().filter(|o| o.mesh.colors.is_some()) {
            let stand_for = match (o.colors.kd, o.colors.ka) {
                (true, true) => "kd and ka",
                (true, false) => "kd",
                (false, true) => "ka",
                (false, false) => "nothing",
            };
            out.push(format!(
                "vertex colours: object[{}]'s stand for {stand_for}",
                o.index
            ));
        }
    }
}

/// What the scene takes on the device: geometry, buffers, target, overlays; what was left out.
fn resources(out: &mut Vec<String>, prepared: &PreparedScene, renderer: &Renderer) {
    let plan = &prepared.plan;
    let gpu = renderer.gpu();
    let gpu_scene = renderer.scene();
    let sizes = gpu_scene.sizes();
    out.push(format!(
        "geometry: {} objects, {} draws, {} triangles",
        prepared.objects.len(),
        gpu_scene.draws().len(),
        prepared.triangle_count()
    ));
    out.push(vertices_line(prepared));
    out.push(format!(
        "buffers: positions {} B, normals {}, indices {} B, frame block {} B, object blocks {} B",
        sizes.positions,
        sizes
            .normals
            .map_or("not allocated".to_string(), |b| format!("{b} B")),
        sizes.indices,
        sizes.frame_block,
        sizes.object_blocks
    ));
    if let Some(b) = sizes.colors {
        out.push(format!("buffers: vertex colours {b} B"));
    }
    out.push(format!(
        "target: {}x{} R8G8B8A8_UNORM + {:?} depth",
        prepared.width,
        prepared.height,
        gpu.info().depth_format
    ));
    match renderer.overlays() {
        None => out.push("overlays: none (no overlay pipeline or buffer made)".to_string()),
        Some(overlays) => {
            out.push(format!(
                "overlays: {} ({} pipelines, drawn after the scene, no depth written)",
                overlays.requested(),
                overlays.drawn().iter().count()
            ));
            out.extend(overlays.notes().iter().map(|note| format!("  - {note}")));
        }
    }
    if plan.left_out.is_empty() {
        out.push("left out: nothing".to_string());
    } else {
        out.push("left out:".to_string());
        out.extend(plan.left_out.iter().map(|s| format!("  - {s}")));
    }
}

/// How many vertices the scene uploads, and why that many: with normals, one per distinct
/// (position, normal) over the corners, or in flat shading about one per triangle.
fn vertices_line(prepared: &PreparedScene) -> String {
    let vertices = prepared.vertex_count();
    let triangles = prepared.triangle_count();
    let provoking = prepared
        .objects
        .iter()
        .filter(|o| o.layout == VertexLayout::Provoking)
        .count();
    let why = if prepared.plan.normals.is_none() {
        "positions only, as the files give them".to_string()
    } else if provoking == prepared.objects.len() {
        "flat shading reads each triangle's last vertex only: it carries the face's normal, \
         the other corners share any vertex at their position"
            .to_string()
    } else if provoking > 0 {
        format!(
            "{provoking} of {} objects laid out for flat shading (each triangle's last vertex \
             carries its normal); the others' corners differ in normal (not faceted), one \
             vertex per distinct position and normal",
            prepared.objects.len()
        )
    } else if prepared.plan.variant.flat {
        "one per distinct position and normal over the corners: a triangle's corners differ \
         in normal (not faceted)"
            .to_string()
    } else {
        "one per distinct position and normal over the corners".to_string()
    };
    let per_triangle = if triangles == 0 {
        0.0
    } else {
        vertices as f64 / triangles as f64
    };
    format!("vertices: {vertices} uploaded ({per_triangle:.2} per triangle): {why}")
}
