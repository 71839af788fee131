#version 450
// Overlay dots (vertices, provoking, lights): a round point, its fill from the vertex
// shader, inside an outline ring from the push constants (so that a dot in the surface's
// own colour still shows on it).

layout(location = 0) flat in vec3 v_fill;
layout(location = 0) out vec4 out_color;

#include "overlay.glsl"

void main() {
    vec2 d = gl_PointCoord * 2.0 - 1.0;
    float r2 = dot(d, d);
    if (r2 > 1.0) {
        discard;
    }
    float inner = overlay.outline.w;
    out_color = vec4((r2 > inner * inner) ? overlay.outline.rgb : v_fill, 1.0);
}
