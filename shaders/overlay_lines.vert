#version 450
// Overlay "wireframe": every edge of the scene's triangles once, as a line, from the scene's
// own position buffer and object blocks (model-view), moved towards the eye by the depth
// bias so that it shows on the surface it bounds (src/render/overlay_gpu.rs).

layout(location = 0) in vec3 in_position;

// The leading members of the scene's blocks (every variant's layout starts with them).
layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
} object;

#include "overlay.glsl"

void main() {
    vec3 P = (object.model_view * vec4(in_position, 1.0)).xyz;
    gl_Position = frame.projection * vec4(towards_eye(P, frame.projection, overlay.sizes.y), 1.0);
}
