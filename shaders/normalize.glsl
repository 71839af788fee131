// Spliced by build.rs where a shader says #include "normalize.glsl" (naga has no #include).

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
