#version 450
// Writes the interpolated (smooth) or provoking-vertex (flat) colour, unclamped: the
// R8G8B8A8_UNORM target clamps, as GLSL 330 on OpenGL's default framebuffer does.
// EXTENDED: the vertex shader also sends the colour lit for the back of the surface
// (two-sided lighting; equal to the front colour otherwise).
#if FLAT
layout(location = 0) flat in vec3 v_color;
#if EXTENDED
layout(location = 1) flat in vec3 v_back_color;
#endif
#else
layout(location = 0) smooth in vec3 v_color;
#if EXTENDED
layout(location = 1) smooth in vec3 v_back_color;
#endif
#endif
layout(location = 0) out vec4 out_color;

void main() {
#if EXTENDED
    out_color = vec4(gl_FrontFacing ? v_color : v_back_color, 1.0);
#else
    out_color = vec4(v_color, 1.0);
#endif
}
