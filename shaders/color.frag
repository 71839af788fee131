#version 450
// Writes the interpolated (smooth) or provoking-vertex (flat) colour, unclamped: the
// R8G8B8A8_UNORM target clamps, as GLSL 330 on OpenGL's default framebuffer does.
#if FLAT
layout(location = 0) flat in vec3 v_color;
#else
layout(location = 0) smooth in vec3 v_color;
#endif
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(v_color, 1.0);
}
