#version 450
// The lecture's local lighting model evaluated PER VERTEX in eye space (OpenGL 3.3 style),
// the model itself in lighting.glsl (shared with the per-fragment shader lit.frag):
//   colour = Ia*ka + sum_i If_i*kd*max(N.L_i, 0) + sum_i [N.L_i > 0] If_i*ks*max(R_i.V, 0)^n
// with R_i = 2N(N.L_i) - L_i and V = normalize(-P).
//
// Written with GLSL 330 features only (in/out with flat/smooth, std140 uniform blocks); the
// version line is 450 because naga's GLSL front end takes 440 and up.
//
// build.rs bakes one module per variant with these defines, so a scene runs only what it uses:
//   TERM_AMBIENT, TERM_DIFFUSE, TERM_SPECULAR  0/1: the terms evaluated
//   LIT          0/1: some light-dependent term is on and there is at least one light
//   LIGHT_COUNT  number of lights baked into the loop (1..8) when LIT and not MANY_LIGHTS
//   MANY_LIGHTS  0/1: the light count is read from the frame block (up to MAX_LIGHTS)
//   FLAT         0/1: flat (provoking vertex) or smooth (perspective-correct) interpolation
//   EXTENDED     0/1: the fixed-function extras beyond the lecture, chosen per light and per
//                scene at run time: directional and spot lights, attenuation, the Blinn half
//                vector, two-sided lighting. A scene that uses none of them gets EXTENDED=0,
//                the lecture's model and nothing else.
//   COLORS       0/1: per-vertex colours as kd and ka (lighting.glsl); only baked where they
//                can change a pixel

#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
#if LIT
layout(location = 1) in vec3 in_normal;
#endif
#if COLORS
layout(location = 2) in vec3 in_color;
#endif

#if FLAT
layout(location = 0) flat out vec3 v_color;
#if EXTENDED
layout(location = 1) flat out vec3 v_back_color;
#endif
#else
layout(location = 0) smooth out vec3 v_color;
#if EXTENDED
layout(location = 1) smooth out vec3 v_back_color;
#endif
#endif

void main() {
    vec4 eye_position = object.model_view * vec4(in_position, 1.0);
    vec3 color = vec3(0.0);
#if TERM_AMBIENT
    color += object.ambient.rgb;
#if COLORS
    color += object.vertex_color.rgb * in_color;
#endif
#endif
#if EXTENDED
    vec3 back_color = color;
#endif
#if LIT
#if COLORS
    material_kd = (object.vertex_color.w != 0.0) ? in_color : object.kd.rgb;
#endif
    vec3 P = eye_position.xyz;
    vec3 N = safe_normalize(mat3(object.normal_matrix) * in_normal, vec3(0.0, 0.0, 1.0));
    vec3 V = safe_normalize(-P, N);
    vec3 front = lit_color(P, N, V);
#if EXTENDED
    // Two-sided: the back of a surface is lit with the opposite normal; the fragment shader
    // picks by gl_FrontFacing.
    back_color += (frame.options.y != 0u) ? lit_color(P, -N, V) : front;
#endif
    color += front;
#endif
    v_color = color;   // unclamped: the UNORM target clamps, as OpenGL's default framebuffer does
#if EXTENDED
    v_back_color = back_color;
#endif
    gl_Position = frame.projection * eye_position;
}
