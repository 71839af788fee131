#version 450
// Overlay "provoking": per triangle a dot inside it, overlay.sizes.z of the way from its last
// corner (the vertex whose colour flat shading gives the whole triangle) to its centre. The
// corners come in the mesh's order. LIT and overlay.color.w != 0 (the scene culls back
// faces): only the marks of triangles facing the eye are drawn (as overlay_lines.vert).

layout(location = 0) in vec3 in_a;
layout(location = 1) in vec3 in_b;
layout(location = 2) in vec3 in_c;

layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
#if LIT
    mat4 normal_matrix;
#endif
} object;

layout(location = 0) flat out vec3 v_fill;

#include "overlay.glsl"

void main() {
    vec3 centre = (in_a + in_b + in_c) / 3.0;
    vec3 mark = mix(in_c, centre, overlay.sizes.z);
    vec3 P = (object.model_view * vec4(mark, 1.0)).xyz;
    bool seen = true;
#if LIT
    if (overlay.color.w != 0.0) {
        vec3 face = cross(in_b - in_a, in_c - in_a);
        seen = dot(mat3(object.normal_matrix) * face, towards_eye_direction(P, frame.projection)) > 0.0;
    }
#endif
    v_fill = overlay.color.rgb;
    gl_PointSize = overlay.sizes.x;
    gl_Position = seen
        ? frame.projection * vec4(towards_eye(P, frame.projection, overlay.sizes.y), 1.0)
        : OVERLAY_DROPPED;
}
