#version 450
// Overlay "vertices": each vertex of the scene as a dot in its own lit colour, the colour
// Gouraud shading interpolates: the lecture's model evaluated per vertex exactly as lit.vert
// does (the same lighting.glsl, baked by build.rs with the same defines as the scene's own
// variant, and the scene's own vertex buffers and uniform blocks), drawn as a point.

#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
#if LIT
layout(location = 1) in vec3 in_normal;
// sin of the largest angle between the normal and the vertex's triangles' normals (2: any):
// seen from beyond it, every triangle of the vertex faces away (overlay_geometry.rs).
layout(location = 2) in float in_cone;
#endif

layout(location = 0) flat out vec3 v_fill;

#include "overlay.glsl"

void main() {
    vec4 eye_position = object.model_view * vec4(in_position, 1.0);
    vec3 color = vec3(0.0);
#if TERM_AMBIENT
    color += object.ambient.rgb;
#endif
    bool seen = true;
#if LIT
    vec3 P = eye_position.xyz;
    vec3 N = safe_normalize(mat3(object.normal_matrix) * in_normal, vec3(0.0, 0.0, 1.0));
    vec3 V = safe_normalize(-P, N);
    color += lit_color(P, N, V);
    if (overlay.color.w != 0.0) {
        seen = dot(N, towards_eye_direction(P, frame.projection)) >= -in_cone;
    }
#endif
    v_fill = color;   // unclamped: the UNORM target clamps, as it does the surface's colour
    gl_PointSize = overlay.sizes.x;
    gl_Position = seen
        ? frame.projection * vec4(towards_eye(eye_position.xyz, frame.projection, overlay.sizes.y), 1.0)
        : OVERLAY_DROPPED;
}
