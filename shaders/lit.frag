#version 450
// Per-fragment (Phong) shading, shading.mode = "fragment": the same model as lit.vert, from
// lighting.glsl, evaluated at every fragment with the eye-space position and normal that
// eye.vert sends, interpolated perspective-correctly, the normal renormalised here. The
// colour is written unclamped: the R8G8B8A8_UNORM target clamps.
//
// Baked per variant with the defines of lit.vert (LIT is always 1: an unlit scene in this
// mode is drawn smooth, which is the same picture). GLSL 330 features only.

// The specular power to full float precision (see specular_power in lighting.glsl).
#define PRECISE_LOG 1
#include "lighting.glsl"

layout(location = 0) smooth in vec3 v_position;
layout(location = 1) smooth in vec3 v_normal;
#if COLORS
layout(location = 2) smooth in vec3 v_vertex_color;
#endif
layout(location = 0) out vec4 out_color;

void main() {
    vec3 color = vec3(0.0);
#if TERM_AMBIENT
    color += object.ambient.rgb;
#if COLORS
    color += object.vertex_color.rgb * v_vertex_color;
#endif
#endif
#if COLORS
    material_kd = (object.vertex_color.w != 0.0) ? v_vertex_color : object.kd.rgb;
#endif
    vec3 P = v_position;
    vec3 N = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
    vec3 V = safe_normalize(-P, N);
#if EXTENDED
    // Two-sided: the back of a surface is lit with the opposite normal.
    if (frame.options.y != 0u && !gl_FrontFacing) {
        N = -N;
    }
#endif
    color += lit_color(P, N, V);
    out_color = vec4(color, 1.0);
}
