#version 450
// Overlay "wireframe": per instance one edge of the scene's triangles (each edge once), as a
// line of two vertices, with the scene's object blocks (model-view), moved towards the eye
// by the depth bias so that it shows on the surface it bounds (src/render/overlay_gpu.rs).
// Where the scene culls back faces, an edge is drawn only when a face beside it faces the
// eye: the edges of the triangles drawn (the others would be hidden, or float over nothing).

layout(location = 0) in vec3 in_a;
layout(location = 1) in vec3 in_b;
// xyz: the third corner of a face beside the edge; w: +1 where the face's order runs a to
// b, -1 where it runs b to a, 0 (second face only) where there is none.
layout(location = 2) in vec4 in_c1;
layout(location = 3) in vec4 in_c2;

// The leading members of the scene's blocks (every variant's layout starts with them).
layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;
} object;

#include "overlay.glsl"

void main() {
    float cull = overlay.color.w;
    bool seen = cull == 0.0;
    if (!seen) {
        mat4 pmv = frame.projection * object.model_view;
        vec4 a = pmv * vec4(in_a, 1.0);
        vec4 b = pmv * vec4(in_b, 1.0);
        seen = faces_eye(a, b, pmv * vec4(in_c1.xyz, 1.0), in_c1.w * cull)
            || (in_c2.w != 0.0 && faces_eye(a, b, pmv * vec4(in_c2.xyz, 1.0), in_c2.w * cull));
    }
    vec3 end = (int(gl_VertexIndex) % 2 == 0) ? in_a : in_b;
    vec3 P = (object.model_view * vec4(end, 1.0)).xyz;
    gl_Position = seen
        ? frame.projection * vec4(towards_eye(P, frame.projection, overlay.sizes.y), 1.0)
        : OVERLAY_DROPPED;
}
