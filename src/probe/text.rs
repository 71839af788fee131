//! A probed pixel for a reader: the lecture's quantities, vertex by vertex and light by
//! light, then the three shading modes' colours and the PNG's byte, in the language of the
//! `Texts` given (`lang`), numbers as `lang::number` writes them.

use std::fmt::Write as _;

use glam::DVec3;

use super::{LightAtVertex, PixelProbe, VertexProbe};
use crate::lang::{Texts, number};
use crate::scene::{NormalSource, mode_name};

fn v3(v: DVec3) -> String {
    format!("({}, {}, {})", number(v.x), number(v.y), number(v.z))
}

fn normals_id(normals: NormalSource) -> &'static str {
    match normals {
        NormalSource::Face => "normals-face",
        NormalSource::Vertex => "normals-vertex",
        NormalSource::File => "normals-file",
    }
}

pub(super) fn pixel(p: &PixelProbe, t: &Texts) -> String {
    let mut out = String::new();
    let (x, y) = p.pixel;
    let png = t.get(
        "probe-png",
        &[
            ("mode", mode_name(p.mode).to_string()),
            (
                "shading",
                t.get(&format!("mode-{}", mode_name(p.mode)), &[]),
            ),
            ("rgb", format!("{:?}", p.rgb8)),
        ],
    );
    let Some(s) = &p.surface else {
        let line = t.get(
            "probe-background",
            &[
                ("x", x.to_string()),
                ("y", y.to_string()),
                ("colour", v3(p.background)),
            ],
        );
        writeln!(out, "{line}\n  {png}").unwrap();
        return out;
    };
    let face = if s.front_facing {
        "face-front"
    } else {
        "face-back"
    };
    let hit = t.get(
        "probe-hit",
        &[
            ("x", x.to_string()),
            ("y", y.to_string()),
            ("object", s.object.to_string()),
            ("triangle", s.triangle.to_string()),
            ("face", t.get(face, &[])),
            ("depth", number(s.depth)),
            ("normals", t.get(normals_id(p.normals), &[])),
        ],
    );
    writeln!(out, "{hit}").unwrap();
    let m = &s.material;
    let mut material = t.get(
        "probe-material",
        &[
            ("ka", v3(m.ka)),
            ("kd", v3(m.kd)),
            ("ks", v3(m.ks)),
            ("n", m.shininess.to_string()),
        ],
    );
    if m.ke != DVec3::ZERO {
        material += &t.get("probe-emission", &[("ke", v3(m.ke))]);
    }
    writeln!(out, "  {material}").unwrap();
    let constant = t.get("probe-constant", &[("colour", v3(s.constant))]);
    writeln!(out, "  {constant}").unwrap();
    for (k, v) in s.vertices.iter().enumerate() {
        vertex(&mut out, k, v, t);
    }
    let weights = s.barycentric.map(number).join(" ");
    let line = |id: &str, colour: DVec3| t.get(id, &[("colour", v3(colour))]);
    let barycentric = t.get("probe-barycentric", &[("weights", weights)]);
    writeln!(out, "  {barycentric}").unwrap();
    writeln!(out, "  {}", line("probe-flat", s.flat)).unwrap();
    writeln!(out, "  {}", line("probe-smooth", s.smooth)).unwrap();
    let fragment = t.get(
        "probe-fragment",
        &[
            ("p", v3(s.fragment_position)),
            (
                "n",
                s.fragment_normal
                    .map_or_else(|| t.get("probe-none", &[]), v3),
            ),
            ("colour", v3(s.fragment)),
        ],
    );
    writeln!(out, "  {fragment}").unwrap();
    if !s.fragment_lights.is_empty() {
        let at = t.get("probe-at-fragment", &[("v", v3(s.fragment_view))]);
        writeln!(out, "    {at}").unwrap();
        lights(&mut out, &s.fragment_lights, "    ", t);
    }
    writeln!(out, "  {png}").unwrap();
    out
}

fn vertex(out: &mut String, k: usize, v: &VertexProbe, t: &Texts) {
    let id = if k == 2 {
        "probe-vertex-last"
    } else {
        "probe-vertex"
    };
    let line = t.get(
        id,
        &[
            ("k", k.to_string()),
            ("index", v.index.to_string()),
            ("p", v3(v.position)),
            ("n", v.normal.map_or_else(|| t.get("probe-unlit", &[]), v3)),
            ("v", v3(v.view)),
        ],
    );
    writeln!(out, "  {line}").unwrap();
    if let Some(c) = v.vertex_color {
        let line = t.get(
            "probe-vertex-colour",
            &[
                ("colour", v3(c)),
                ("kd", v3(v.material.kd)),
                ("ka", v3(v.material.ka)),
                ("constant", v3(v.constant)),
            ],
        );
        writeln!(out, "    {line}").unwrap();
    }
    lights(out, &v.lights, "    ", t);
    let colour = t.get("probe-colour", &[("colour", v3(v.color))]);
    writeln!(out, "    {colour}").unwrap();
}

/// Each light's L, R, cosines with their angles, and terms, `indent` deep.
fn lights(out: &mut String, lights: &[LightAtVertex], indent: &str, t: &Texts) {
    for l in lights {
        let terms = &l.terms;
        let mut line = t.get(
            "probe-light",
            &[
                ("light", l.light.to_string()),
                ("l", v3(terms.l)),
                ("r", v3(terms.r)),
                ("ndl", number(terms.n_dot_l)),
                ("phi", format!("{:.3}", l.phi_deg())),
                ("rdv", number(terms.r_dot_v)),
                ("alpha", format!("{:.3}", l.alpha_deg())),
            ],
        );
        if terms.strength != 1.0 {
            line += &t.get("probe-strength", &[("strength", number(terms.strength))]);
        }
        writeln!(out, "{indent}{line}").unwrap();
        let line = t.get(
            "probe-terms",
            &[
                ("diffuse", v3(terms.diffuse)),
                ("specular", v3(terms.specular)),
            ],
        );
        writeln!(out, "{indent}  {line}").unwrap();
    }
}
