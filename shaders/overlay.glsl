// Spliced by build.rs where an overlay shader says #include "overlay.glsl": the push
// constants every overlay stage reads (src/render/overlay_gpu.rs writes them per draw) and
// the depth bias that keeps a mark drawn on a surface in front of it. GLSL 330 features
// besides the push-constant block.

layout(push_constant) uniform OverlayPush {
    vec4 color;     // rgb: the colour of lines and of marks that have one colour; w: 0 draw
                    // everything, 1 only what belongs to triangles facing the eye (the
                    // scene culls back faces)
    vec4 outline;   // rgb: the outline of a dot; w: the fill's radius as a fraction of the dot's
    vec4 sizes;     // x: dot size (pixels); y: depth bias (pixels); z: segment length (eye
                    // units); w: the viewport's height (pixels)
} overlay;

// v / |v| without overflow (scaled by its largest component first); `fallback` for zero.
vec3 overlay_unit(vec3 v, vec3 fallback) {
    float m = max(max(abs(v.x), abs(v.y)), abs(v.z));
    if (!(m > 0.0)) {
        return fallback;
    }
    vec3 s = v / m;
    return s * inversesqrt(dot(s, s));
}

// The eye-space point P moved `pixels` pixels' worth (at its own depth) along the ray
// towards the eye, which projects it to the same place: a mark lying on a surface then
// passes the depth test against it (GREATER, reverse-Z) however the surface is tilted, up
// to a slope of `pixels` over the mark's half-size.
// The unit direction from the eye-space point P towards the eye along its ray: -P / |P|
// for a perspective projection (w = -z: its third column's w is -1), +z for an orthographic
// one (w = 1).
vec3 towards_eye_direction(vec3 P, mat4 projection) {
    return (projection[2][3] != 0.0) ? overlay_unit(-P, vec3(0.0, 0.0, 1.0)) : vec3(0.0, 0.0, 1.0);
}

vec3 towards_eye(vec3 P, mat4 projection, float pixels) {
    // One pixel at P spans 2 w / (|P[1][1]| H) eye units.
    float w = (projection[2][3] != 0.0) ? abs(P.z) : 1.0;
    float pixel = 2.0 * w / (abs(projection[1][1]) * overlay.sizes.w);
    return P + towards_eye_direction(P, projection) * (pixels * pixel);
}

// Outside Vulkan's clip volume (z < 0): the primitive is dropped before it is rasterised.
#define OVERLAY_DROPPED vec4(0.0, 0.0, -2.0, 1.0)
