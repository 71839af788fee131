//! A probed pixel for a reader: the lecture's quantities, vertex by vertex and light by
//! light, then the three shading modes' colours and the PNG's byte.

use std::fmt::Write as _;

use glam::DVec3;

use super::{LightAtVertex, PixelProbe, VertexProbe};

fn v3(v: DVec3) -> String {
    format!("({:.6}, {:.6}, {:.6})", v.x, v.y, v.z)
}

pub(super) fn pixel(p: &PixelProbe) -> String {
    let mut out = String::new();
    let (x, y) = p.pixel;
    let Some(s) = &p.surface else {
        writeln!(
            out,
            "pixel {x},{y}: background {} (no surface covers the pixel centre)\n  \
             PNG ({} mode): rgb8 = {:?}",
            v3(p.background),
            p.mode.name(),
            p.rgb8
        )
        .unwrap();
        return out;
    };
    writeln!(
        out,
        "pixel {x},{y}: object {}, triangle {} ({} face), depth {:.6}",
        s.object,
        s.triangle,
        if s.front_facing { "front" } else { "back" },
        s.depth
    )
    .unwrap();
    let m = &s.material;
    writeln!(
        out,
        "  material: ka {} kd {} ks {} n {}{}",
        v3(m.ka),
        v3(m.kd),
        v3(m.ks),
        m.shininess,
        if m.ke != DVec3::ZERO {
            format!(" ke {}", v3(m.ke))
        } else {
            String::new()
        }
    )
    .unwrap();
    writeln!(out, "  Ia*ka + ke = {}", v3(s.constant)).unwrap();
    for (k, v) in s.vertices.iter().enumerate() {
        vertex(&mut out, k, v);
    }
    let w = s.barycentric;
    writeln!(
        out,
        "  barycentric (perspective-correct): {:.6} {:.6} {:.6}",
        w[0], w[1], w[2]
    )
    .unwrap();
    writeln!(out, "  flat     (vertex 2's colour):   {}", v3(s.flat)).unwrap();
    writeln!(out, "  smooth   (weighted colours):   {}", v3(s.smooth)).unwrap();
    writeln!(
        out,
        "  fragment (model at P = {}, N = {}): {}",
        v3(s.fragment_position),
        s.fragment_normal.map_or("none".to_string(), v3),
        v3(s.fragment)
    )
    .unwrap();
    if !s.fragment_lights.is_empty() {
        writeln!(out, "    at the fragment: V = {}", v3(s.fragment_view)).unwrap();
        lights(&mut out, &s.fragment_lights, "    ");
    }
    writeln!(out, "  PNG ({} mode): rgb8 = {:?}", p.mode.name(), p.rgb8).unwrap();
    out
}

fn vertex(out: &mut String, k: usize, v: &VertexProbe) {
    writeln!(
        out,
        "  vertex {k}{} (mesh vertex {}): P = {}, N = {}, V = {}",
        if k == 2 { ", the last" } else { "" },
        v.index,
        v3(v.position),
        v.normal.map_or("none (unlit)".to_string(), v3),
        v3(v.view)
    )
    .unwrap();
    if let Some(c) = v.vertex_color {
        writeln!(
            out,
            "    vertex colour {}: kd = {}, ka = {}, Ia*ka + ke = {}",
            v3(c),
            v3(v.material.kd),
            v3(v.material.ka),
            v3(v.constant)
        )
        .unwrap();
    }
    lights(out, &v.lights, "    ");
    writeln!(out, "    colour = {}", v3(v.color)).unwrap();
}

/// Each light's L, R, cosines with their angles, and terms, `indent` deep.
fn lights(out: &mut String, lights: &[LightAtVertex], indent: &str) {
    for l in lights {
        let t = &l.terms;
        writeln!(
            out,
            "{indent}light {}: L = {}, R = {}, N.L = {:.6} (Φ = {:.3}°), R.V = {:.6} \
             (α = {:.3}°){}",
            l.light,
            v3(t.l),
            v3(t.r),
            t.n_dot_l,
            l.phi_deg(),
            t.r_dot_v,
            l.alpha_deg(),
            if t.strength != 1.0 {
                format!(", strength {:.6}", t.strength)
            } else {
                String::new()
            }
        )
        .unwrap();
        writeln!(
            out,
            "{indent}  diffuse If*kd*max(N.L,0) = {}, specular If*ks*max(R.V,0)^n = {}",
            v3(t.diffuse),
            v3(t.specular)
        )
        .unwrap();
    }
}
