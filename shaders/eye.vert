#version 450
// The vertex shader of per-fragment shading (shading.mode = "fragment"): no lighting here,
// only the eye-space position and unit normal, interpolated perspective-correctly for
// lit.frag, which evaluates the model at every fragment. One module serves every fragment
// variant: it reads only the leading members of the blocks, which every lit layout shares
// (lighting.glsl, src/lighting/blocks.rs). GLSL 330 features only.

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
#if COLORS
// Vertex colours (kd and ka per vertex), passed on for lit.frag to interpolate.
layout(location = 2) in vec3 in_color;
layout(location = 2) smooth out vec3 v_vertex_color;
#endif

layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
    mat4 normal_matrix;
} object;

layout(location = 0) smooth out vec3 v_position;
layout(location = 1) smooth out vec3 v_normal;

#include "normalize.glsl"

void main() {
    vec4 eye_position = object.model_view * vec4(in_position, 1.0);
    v_position = eye_position.xyz;
    // Unit per vertex (Phong shading interpolates unit normals; lit.frag renormalises), so a
    // non-uniform scale does not weight the corners by the lengths the normal matrix gives.
    v_normal = safe_normalize(mat3(object.normal_matrix) * in_normal, vec3(0.0, 0.0, 1.0));
#if COLORS
    v_vertex_color = in_color;
#endif
    gl_Position = frame.projection * eye_position;
}
