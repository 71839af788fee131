// The lecture's lighting model, shared by the per-vertex shader (lit.vert) and the
// per-fragment one (lit.frag): build.rs splices this file where either says
// #include "lighting.glsl" (naga has no #include), and maps error locations back to it.
//
// It declares the uniform blocks (both stages read the same std140 layout,
// src/lighting/blocks.rs) and, when LIT, the light loop:
//   colour = Ia*ka + sum_i If_i*kd*max(N.L_i, 0) + sum_i [N.L_i > 0] If_i*ks*max(R_i.V, 0)^n
// with R_i = 2N(N.L_i) - L_i, evaluated at eye-space P with unit normal N and V = normalize(-P).
//
// TERM_AMBIENT covers the per-material constant colour: Ia*ka (when the ambient term is on)
// plus the emission ke, premultiplied on the CPU.
//
// COLORS 0/1: the mesh has vertex colours (location 2), which stand for kd and ka per vertex
// where the object block says so (src/lighting/blocks.rs).

#if MANY_LIGHTS && EXTENDED
#define LIGHT_ARRAY MAX_LIGHTS_EXTENDED
#elif MANY_LIGHTS
#define LIGHT_ARRAY MAX_LIGHTS
#else
#define LIGHT_ARRAY LIGHT_COUNT
#endif

#if LIT
struct Light {
    vec4 position;   // eye space, xyz; EXTENDED: w = 0 point, 1 directional (xyz: towards
                     // the light, unit), 2 spot
    vec4 color;      // I_f, rgb
#if EXTENDED
    vec4 spot;       // xyz: the spot's axis (the way it shines, eye space, unit); w: cos(cutoff)
    vec4 attenuation;// xyz: constant, linear, quadratic; w: the spot exponent
#endif
};
#endif

layout(std140, set = 0, binding = 0) uniform FrameBlock {
    mat4 projection;         // OpenGL's projection mapped to Vulkan clip space (y down,
                             // reverse-Z: near at depth 1, far at 0)
#if MANY_LIGHTS
    uvec4 light_count;       // x
#endif
#if EXTENDED
    uvec4 options;           // x: Blinn half vector instead of R.V, y: two-sided lighting
#endif
#if LIT
    Light lights[LIGHT_ARRAY];
#endif
} frame;

layout(std140, set = 0, binding = 1) uniform ObjectBlock {
    mat4 model_view;         // view * model, composed in f64 on the CPU
#if LIT
    mat4 normal_matrix;      // inverse transpose of the upper 3x3 of model_view (columns 0..2)
    vec4 kd;
    vec4 ks_shininess;       // rgb = ks, w = n
#endif
#if TERM_AMBIENT
    vec4 ambient;            // Ia * ka, premultiplied on the CPU
#endif
#if COLORS
    vec4 vertex_color;       // rgb: Ia where ka is the vertex colour (else 0); w: 1 where kd is
                             // the vertex colour (else 0: the material's kd)
#endif
} object;

// The diffuse coefficient: the material's, or with COLORS the vertex's (set per vertex or
// fragment before lit_color, from the vertex colour or the material as the object block says).
#if COLORS
vec3 material_kd;
#define KD material_kd
#else
#define KD object.kd.rgb
#endif

#if LIT
#include "normalize.glsl"

// A light closer to the point than float32 resolves at their magnitude (2^-21 of the larger
// coordinate: a few ulps, the rounding of P and of the light's eye position) has a direction
// that rounding made up: it counts as at the point, straight above the surface (L = N).
#define AT_POINT 4.76837158203125e-7
// N.L at most this (2^-20) is grazing: the specular gate [N.L > 0] stays shut, so that the
// rounding of unit vectors (~1e-7) cannot switch a highlight on and off across a surface
// that holds the light (the lecture's model jumps there, from ks*(R.V)^n to 0).
#define GRAZING 9.5367431640625e-7

float max_abs(vec3 v) {
    return max(max(abs(v.x), abs(v.y)), abs(v.z));
}

// The unit vector from P towards a light at `light_position`.
vec3 light_direction(vec3 P, vec3 light_position, vec3 N) {
    vec3 d = light_position - P;
    float scale = max(max_abs(light_position), max_abs(P));
    return (max_abs(d) <= scale * AT_POINT) ? N : safe_normalize(d, N);
}

// cos^n with cos^0 = 1: pow(0, y) is undefined for y <= 0 in GLSL and is never reached.
float phong_power(float c, float n) {
    return (n == 0.0) ? 1.0 : ((c > 0.0) ? pow(c, n) : 0.0);
}

// The specular cos^n given x = 1 - cos rather than cos: a high exponent lives where cos is
// within 1e-5 of 1, which float32 resolves only in steps of 6e-8 (so cos^1e6 would be off by
// ~6%); x itself keeps full precision. cos^0 = 1; cos <= 0 (x >= 1) gives 0, as R.V clamped
// to [0, 1] does; log(1 - x) by its series where x is small, so that 1 - x is never formed.
#ifndef PRECISE_LOG
#define PRECISE_LOG 0
#endif
float specular_power(float x, float n) {
    if (n == 0.0) {
        return 1.0;
    }
    if (!(x < 1.0)) {
        return 0.0;
    }
    x = max(x, 0.0);
#if PRECISE_LOG
    // log2(1 - x) by its series where x is small, so that 1 - x is never formed.
    float log2_c = (x < 0.015625)
        ? -x * (1.0 + x * (0.5 + x * (0.33333334 + x * 0.25))) * 1.44269504
        : log2(1.0 - x);
#else
    // Per vertex, plainly log2(1 - x): the precise form above, in a vertex shader, makes
    // llvmpipe (Mesa 22.3) grow host memory by ~0.5 MB on every draw (found by
    // tests/endurance.rs). The cost is cos^n up to a few percent off at n = 1e6 where 1 - x
    // rounds (docs/accuracy.md); per-fragment shading keeps the precise form.
    float log2_c = log2(1.0 - x);
#endif
    return exp2(n * log2_c);
}

// 1 - a.b for unit a and b, as |a - b|^2 / 2: no cancellation where they nearly agree, and
// to first order the angle's own 1 - cos even where rounding left a or b off unit length.
float one_minus_cos(vec3 a, vec3 b) {
    vec3 d = a - b;
    return 0.5 * dot(d, d);
}

vec3 light_contribution(vec3 P, vec3 N, vec3 V, Light light) {
    float strength = 1.0;
#if EXTENDED
    vec3 L;
    if (light.position.w == 1.0) {
        L = light.position.xyz;
    } else {
        vec3 d = light.position.xyz - P;
        L = light_direction(P, light.position.xyz, N);
        // |d| without overflow: the largest component times the length of d scaled by it.
        float m = max(max(abs(d.x), abs(d.y)), abs(d.z));
        float dist = (m > 0.0) ? m * length(d / m) : 0.0;
        vec3 k = light.attenuation.xyz;
        strength = 1.0 / max(k.x + k.y * dist + k.z * dist * dist, 1e-30);
        if (light.position.w == 2.0) {
            float c = dot(-L, light.spot.xyz);
            strength *= (c >= light.spot.w) ? phong_power(max(c, 0.0), light.attenuation.w) : 0.0;
        }
    }
#else
    // A light at the point has no direction: treat it as straight above the surface.
    vec3 L = light_direction(P, light.position.xyz, N);
#endif
    float ndl = dot(N, L);
    vec3 c = vec3(0.0);
#if TERM_DIFFUSE
    c += light.color.rgb * KD * max(ndl, 0.0);
#endif
#if TERM_SPECULAR
    if (ndl > GRAZING) {
        float n = object.ks_shininess.w;
        // 1 - cos(alpha), alpha the angle of R to V (Phong: R = 2N(N.L) - L, the lecture's)
        // or of N to H (Blinn: H = normalize(L + V)); clamped as R.V to [0, 1] is.
#if EXTENDED
        float x;
        if (frame.options.x != 0u) {
            x = one_minus_cos(N, safe_normalize(L + V, N));
        } else {
            x = one_minus_cos(2.0 * N * ndl - L, V);
        }
#else
        vec3 R = 2.0 * N * ndl - L;
        float x = one_minus_cos(R, V);
#endif
        c += light.color.rgb * object.ks_shininess.rgb * specular_power(x, n);
    }
#endif
    return c * strength;
}

vec3 lit_color(vec3 P, vec3 N, vec3 V) {
    vec3 color = vec3(0.0);
#if MANY_LIGHTS
    uint count = min(frame.light_count.x, uint(LIGHT_ARRAY));
    for (uint i = 0u; i < count; ++i) {
        color += light_contribution(P, N, V, frame.lights[i]);
    }
#else
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        color += light_contribution(P, N, V, frame.lights[i]);
    }
#endif
    return color;
}
#endif
