#version 450
// Overlay lines (wireframe, normals): one colour, from the push constants.

layout(location = 0) out vec4 out_color;

#include "overlay.glsl"

void main() {
    out_color = vec4(overlay.color.rgb, 1.0);
}
