#version 450
// The lecture's local lighting model evaluated PER VERTEX in eye space (OpenGL 3.3 style):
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
//
// TERM_AMBIENT covers the per-material constant colour: Ia*ka (when the ambient term is on)
// plus the emission ke, premultiplied on the CPU.

#if MANY_LIGHTS && EXTENDED
#define LIGHT_ARRAY MAX_LIGHTS_EXTENDED
#elif MANY_LIGHTS
#define LIGHT_ARRAY MAX_LIGHTS
#else
#define LIGHT_ARRAY LIGHT_COUNT
#endif

layout(location = 0) in vec3 in_position;
#if LIT
layout(location = 1) in vec3 in_normal;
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
    mat4 projection;         // OpenGL's projection mapped to Vulkan clip space (y down, z 0..1)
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
} object;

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

#if LIT
// normalize() that stays finite for any finite input: scaling by the largest component first
// keeps dot(s, s) in [1, 3] however large or small d is; a zero or NaN d gives the fallback.
vec3 safe_normalize(vec3 d, vec3 fallback) {
    float m = max(max(abs(d.x), abs(d.y)), abs(d.z));
    if (!(m > 0.0)) {
        return fallback;
    }
    vec3 s = d / m;
    return s * inversesqrt(dot(s, s));
}

// cos^n with cos^0 = 1: pow(0, y) is undefined for y <= 0 in GLSL and is never reached.
float phong_power(float c, float n) {
    return (n == 0.0) ? 1.0 : ((c > 0.0) ? pow(c, n) : 0.0);
}

vec3 light_contribution(vec3 P, vec3 N, vec3 V, Light light) {
    float strength = 1.0;
#if EXTENDED
    vec3 L;
    if (light.position.w == 1.0) {
        L = light.position.xyz;
    } else {
        vec3 d = light.position.xyz - P;
        L = safe_normalize(d, N);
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
    // A light exactly at the vertex has no direction: treat it as straight above the surface.
    vec3 L = safe_normalize(light.position.xyz - P, N);
#endif
    float ndl = dot(N, L);
    vec3 c = vec3(0.0);
#if TERM_DIFFUSE
    c += light.color.rgb * object.kd.rgb * max(ndl, 0.0);
#endif
#if TERM_SPECULAR
    if (ndl > 0.0) {
        float n = object.ks_shininess.w;
#if EXTENDED
        float cos_alpha;
        if (frame.options.x != 0u) {
            cos_alpha = clamp(dot(N, safe_normalize(L + V, N)), 0.0, 1.0);
        } else {
            cos_alpha = clamp(dot(2.0 * N * ndl - L, V), 0.0, 1.0);
        }
#else
        vec3 R = 2.0 * N * ndl - L;
        // R.V <= 1 exactly; rounding may overshoot, and x^1e6 would magnify it.
        float cos_alpha = clamp(dot(R, V), 0.0, 1.0);
#endif
        c += light.color.rgb * object.ks_shininess.rgb * phong_power(cos_alpha, n);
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

void main() {
    vec4 eye_position = object.model_view * vec4(in_position, 1.0);
    vec3 color = vec3(0.0);
#if TERM_AMBIENT
    color += object.ambient.rgb;
#endif
#if EXTENDED
    vec3 back_color = color;
#endif
#if LIT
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
