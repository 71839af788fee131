//! A probed pixel as one JSON object: the keys `docs/teaching.md` lists (`pixel`, `object`,
//! `triangle`, `barycentric`, `vertices` with `position`, `normal`, `colour` and `lights`,
//! `flat`, `smooth`, `fragment`, `rgb8`, ...). Colours are RGB floats, unclamped; vectors
//! are eye space.

use glam::DVec3;
use serde_json::{Value, json};

use super::{LightAtVertex, PixelProbe, SurfaceProbe, VertexProbe};

fn v3(v: DVec3) -> Value {
    json!([v.x, v.y, v.z])
}

pub(super) fn pixel(p: &PixelProbe) -> Value {
    let (x, y) = p.pixel;
    let mut out = json!({
        "pixel": [x, y],
        "mode": p.mode.name(),
        "background": p.surface.is_none(),
        "object": null,
        "triangle": null,
        "front_facing": null,
        "depth": null,
        "barycentric": null,
        "material": null,
        "constant": null,
        "vertices": [],
        "flat": v3(p.background),
        "smooth": v3(p.background),
        "fragment": v3(p.background),
        "fragment_position": null,
        "fragment_normal": null,
        "fragment_view": null,
        "fragment_lights": [],
        "drawn": v3(p.drawn()),
        "background_colour": v3(p.background),
        "rgb8": p.rgb8,
    });
    if let Some(s) = &p.surface {
        surface(&mut out, s);
    }
    out
}

fn surface(out: &mut Value, s: &SurfaceProbe) {
    let m = &s.material;
    let fields = [
        ("object", json!(s.object)),
        ("triangle", json!(s.triangle)),
        ("front_facing", json!(s.front_facing)),
        ("depth", json!(s.depth)),
        ("barycentric", json!(s.barycentric)),
        (
            "material",
            json!({
                "ka": v3(m.ka),
                "kd": v3(m.kd),
                "ks": v3(m.ks),
                "shininess": m.shininess,
                "ke": v3(m.ke),
            }),
        ),
        ("constant", v3(s.constant)),
        ("vertices", s.vertices.iter().map(vertex).collect()),
        ("flat", v3(s.flat)),
        ("smooth", v3(s.smooth)),
        ("fragment", v3(s.fragment)),
        ("fragment_position", v3(s.fragment_position)),
        ("fragment_normal", s.fragment_normal.map_or(Value::Null, v3)),
        ("fragment_view", v3(s.fragment_view)),
        (
            "fragment_lights",
            s.fragment_lights.iter().map(light).collect(),
        ),
    ];
    for (key, value) in fields {
        out[key] = value;
    }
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
