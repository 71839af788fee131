#version 450
// Overlay "provoking": a dot per triangle inside it, next to the vertex whose colour flat
// shading gives the whole triangle (the positions are made on the CPU, one per triangle).

layout(location = 0) in vec3 in_position;

layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
} object;

layout(location = 0) flat out vec3 v_fill;

#include "overlay.glsl"

void main() {
    vec3 P = (object.model_view * vec4(in_position, 1.0)).xyz;
    v_fill = overlay.color.rgb;
    gl_PointSize = overlay.sizes.x;
    gl_Position = frame.projection * vec4(towards_eye(P, frame.projection, overlay.sizes.y), 1.0);
}
