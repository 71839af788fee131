#version 450
// Overlay "wireframe": every edge of the scene's triangles once, as a line list (two
// vertices per edge), with the scene's object blocks (model-view), moved towards the eye by
// the depth bias so that it shows on the surface it bounds (src/render/overlay_gpu.rs).
// LIT (the object blocks hold the normal matrix) and overlay.color.w != 0 (the scene culls
// back faces): an edge is drawn only where a face beside it faces the eye, the edges of the
// triangles drawn (the others would be hidden, or float over nothing). A face faces the eye
// where its normal (normal matrix * cross(b - a, c - a)) points to the eye's side of its
// plane: the rasteriser's winding test, mirrored objects included.

layout(location = 0) in vec3 in_end;
layout(location = 1) in vec3 in_face1;
layout(location = 2) in vec3 in_face2;   // zero: no second face

// The leading members of the scene's blocks (every variant's layout starts with them).
layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
#if LIT
    mat4 normal_matrix;
#endif
} object;

#include "overlay.glsl"

void main() {
    vec3 P = (object.model_view * vec4(in_end, 1.0)).xyz;
    bool seen = true;
#if LIT
    if (overlay.color.w != 0.0) {
        vec3 d = towards_eye_direction(P, frame.projection);
        mat3 n = mat3(object.normal_matrix);
        seen = dot(n * in_face1, d) > 0.0 || dot(n * in_face2, d) > 0.0;
    }
#endif
    gl_Position = seen
        ? frame.projection * vec4(towards_eye(P, frame.projection, overlay.sizes.y), 1.0)
        : OVERLAY_DROPPED;
}
