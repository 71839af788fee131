//! A probed pixel as one JSON object: the keys `docs/teaching.md` lists (`pixel`, `object`,
//! `triangle`, `barycentric`, `vertices` with `position`, `normal`, `colour` and `lights`,
//! `flat`, `smooth`, `fragment`, `rgb8`, ...). Colours are RGB floats, unclamped; vectors
//! are eye space.

use glam::DVec3;
use serde_json::{Value, json};

use super::{LightAtVertex, PixelProbe, SurfaceProbe, VertexProbe};
use crate::scene::mode_name;

fn v3(v: DVec3) -> Value {
    json!([v.x, v.y, v.z])
}

pub(super) fn pixel(p: &PixelProbe) -> Value {
    let (x, y) = p.pixel;
    let s = p.surface.as_ref();
    // Where nothing is drawn, the three shadings' colour is the background's.
    let shaded = |colour: fn(&SurfaceProbe) -> DVec3| v3(s.map_or(p.background, colour));
    json!({
        "pixel": [x, y],
        "mode": mode_name(p.mode),
        "background": s.is_none(),
        "object": s.map(|s| s.object),
        "triangle": s.map(|s| s.triangle),
        "front_facing": s.map(|s| s.front_facing),
        "depth": s.map(|s| s.depth),
        "barycentric": s.map(|s| s.barycentric),
        "material": s.map(|s| {
            let m = &s.material;
            json!({
                "ka": v3(m.ka),
                "kd": v3(m.kd),
                "ks": v3(m.ks),
                "shininess": m.shininess,
                "ke": v3(m.ke),
            })
        }),
        "constant": s.map(|s| v3(s.constant)),
        "vertices": s.map_or(Vec::new(), |s| s.vertices.iter().map(vertex).collect()),
        "flat": shaded(|s| s.flat),
        "smooth": shaded(|s| s.smooth),
        "fragment": shaded(|s| s.fragment),
        "fragment_position": s.map(|s| v3(s.fragment_position)),
        "fragment_normal": s.and_then(|s| s.fragment_normal).map(v3),
        "fragment_view": s.map(|s| v3(s.fragment_view)),
        "fragment_lights": s.map_or(Vec::new(), |s| s.fragment_lights.iter().map(light).collect()),
        "drawn": v3(p.drawn()),
        "background_colour": v3(p.background),
        "rgb8": p.rgb8,
    })
}

fn vertex(v: &VertexProbe) -> Value {
    let mut out = json!({
        "index": v.index,
        "position": v3(v.position),
        "normal": v.normal.map_or(Value::Null, v3),
        "view": v3(v.view),
        "colour": v3(v.color),
        "lights": v.lights.iter().map(light).collect::<Vec<_>>(),
    });
    // Only where vertex colours stand for kd or ka: the vertex's own material.
    if let Some(c) = v.vertex_color {
        out["vertex_colour"] = v3(c);
        out["kd"] = v3(v.material.kd);
        out["ka"] = v3(v.material.ka);
        out["constant"] = v3(v.constant);
    }
    out
}

fn light(l: &LightAtVertex) -> Value {
    let t = &l.terms;
    json!({
        "light": l.light,
        "l": v3(t.l),
        "r": v3(t.r),
        "n_dot_l": t.n_dot_l,
        "r_dot_v": t.r_dot_v,
        "phi_deg": l.phi_deg(),
        "alpha_deg": l.alpha_deg(),
        "strength": t.strength,
        "diffuse": v3(t.diffuse),
        "specular": v3(t.specular),
    })
}
