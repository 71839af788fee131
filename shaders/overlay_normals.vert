#version 450
// Overlay "normals": a segment from a point of the surface along its unit normal,
// overlay.sizes.z eye units long, as two vertices that carry the same point and normal (the
// even one is the base, the odd one the tip): the vertices' normals, or with face normals
// the faces' centres and normals.

layout(location = 0) in vec3 in_base;
layout(location = 1) in vec3 in_normal;

layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

// Only drawn for lit scenes, whose object blocks hold the normal matrix.
layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
    mat4 normal_matrix;
} object;

#include "overlay.glsl"

void main() {
    vec3 P = (object.model_view * vec4(in_base, 1.0)).xyz;
    vec3 N = overlay_unit(mat3(object.normal_matrix) * in_normal, vec3(0.0, 0.0, 1.0));
    vec3 end = (int(gl_VertexIndex) % 2 == 0) ? P : P + N * overlay.sizes.z;
    gl_Position = frame.projection * vec4(towards_eye(end, frame.projection, overlay.sizes.y), 1.0);
}
