#version 450
// Overlay "lights": vertex i is a dot at light i's eye-space position, in its colour, read
// from the scene's own frame block (baked by build.rs per light loop and extended layout,
// with the scene variant's defines). A directional light has no position and is not drawn;
// nor is a light outside the view (the point is clipped).

#include "lighting.glsl"

layout(location = 0) flat out vec3 v_fill;

#include "overlay.glsl"

void main() {
    int i = int(gl_VertexIndex);
#if MANY_LIGHTS
    bool present = uint(i) < min(frame.light_count.x, uint(LIGHT_ARRAY));
#else
    bool present = i < LIGHT_COUNT;
#endif
    Light light = frame.lights[clamp(i, 0, LIGHT_ARRAY - 1)];
#if EXTENDED
    present = present && light.position.w != 1.0;
#endif
    v_fill = light.color.rgb;
    gl_PointSize = overlay.sizes.x;
    // Outside Vulkan's clip volume (z < 0): the point is dropped.
    gl_Position = present ? frame.projection * vec4(light.position.xyz, 1.0)
                          : OVERLAY_DROPPED;
}
