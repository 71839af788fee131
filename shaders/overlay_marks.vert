#version 450
// Overlay "provoking": per triangle a dot inside it, overlay.sizes.z of the way from its last
// corner (the vertex whose colour flat shading gives the whole triangle) to its centre. The
// corners come in the mesh's order; where the scene culls back faces, only the marks of
// triangles facing the eye are drawn.

layout(location = 0) in vec3 in_a;
layout(location = 1) in vec3 in_b;
layout(location = 2) in vec3 in_c;

layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
} object;

layout(location = 0) flat out vec3 v_fill;

#include "overlay.glsl"

void main() {
    float cull = overlay.color.w;
    bool seen = cull == 0.0;
    if (!seen) {
        mat4 pmv = frame.projection * object.model_view;
        seen = faces_eye(pmv * vec4(in_a, 1.0), pmv * vec4(in_b, 1.0), pmv * vec4(in_c, 1.0), cull);
    }
    vec3 centre = (in_a + in_b + in_c) / 3.0;
    vec3 mark = mix(in_c, centre, overlay.sizes.z);
    vec3 P = (object.model_view * vec4(mark, 1.0)).xyz;
    v_fill = overlay.color.rgb;
    gl_PointSize = overlay.sizes.x;
    gl_Position = seen
        ? frame.projection * vec4(towards_eye(P, frame.projection, overlay.sizes.y), 1.0)
        : OVERLAY_DROPPED;
}
