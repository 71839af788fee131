// Spliced by build.rs where an overlay shader says #include "overlay.glsl": the push
// constants every overlay stage reads (src/render/overlay_gpu.rs writes them per draw) and
// the depth bias that keeps a mark drawn on a surface in front of it. GLSL 330 features
// besides the push-constant block.

layout(push_constant) uniform OverlayPush {
    vec4 color;     // rgb: the colour of lines and of marks that have one colour; w: 0 draw
                    // everything, +1 (or -1 for a mirrored object) only what belongs to
                    // triangles facing the eye (the scene culls back faces)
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
vec3 towards_eye(vec3 P, mat4 projection, float pixels) {
    // A perspective projection has w = -z (its third column's w is -1); an orthographic one
    // has w = 1. One pixel at P spans 2 w / (|P[1][1]| H) eye units.
    bool perspective = projection[2][3] != 0.0;
    float w = perspective ? abs(P.z) : 1.0;
    float pixel = 2.0 * w / (abs(projection[1][1]) * overlay.sizes.w);
    vec3 towards = perspective ? overlay_unit(-P, vec3(0.0, 0.0, 1.0)) : vec3(0.0, 0.0, 1.0);
    return P + towards * (pixels * pixel);
}

// Whether the triangle (p, q, r), clip-space corners in the order it is drawn with its
// winding `sign` (+1, or -1 for a mirrored object, whose first two corners the renderer
// swaps), faces the eye by the rasteriser's own test: counter-clockwise in the image (y
// down), a negative signed area. True where it cannot be told (a corner at or behind the
// eye): the depth test decides there.
bool faces_eye(vec4 p, vec4 q, vec4 r, float sign) {
    if (!(p.w > 0.0 && q.w > 0.0 && r.w > 0.0)) {
        return true;
    }
    vec2 a = p.xy / p.w;
    vec2 b = q.xy / q.w;
    vec2 c = r.xy / r.w;
    float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    return sign * area < 0.0;
}

// Outside Vulkan's clip volume (z < 0): the primitive is dropped before it is rasterised.
#define OVERLAY_DROPPED vec4(0.0, 0.0, -2.0, 1.0)
