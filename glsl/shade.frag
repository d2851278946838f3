#version 460
// Last pass (shading): a fullscreen triangle that shades each covered pixel in the style
// STYLE from the normals n' and the signed curvature k, and writes linear colour to an
// sRGB target (the hardware encodes).
//
// STYLE and TECHNIQUE are specialization constants, one pipeline per pair: lavapipe runs
// both sides of a branch under a mask, so an uber-shader switching on a uniform paid for
// every style on every pixel (100 ms instead of 30 ms at 800x600).
#include "frame.glsl"
#include "shading.glsl"

layout(constant_id = 0) const uint STYLE = STYLE_PHONG;
layout(constant_id = 1) const uint TECHNIQUE = TECHNIQUE_GBS;

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;     // G-buffer n
layout(set = 1, binding = 1, rgba32f) uniform readonly image2D shading_normals;  // n' (or n)
layout(set = 1, binding = 2, rgba32f) uniform readonly image2D curvature;        // k, k_u, k_v, w

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 g = imageLoad(normal_depth, pixel);
    if (g.w <= 0.0) {
        out_color = frame.background;
        return;
    }
    const uint style = STYLE;
    const bool scaled = TECHNIQUE == TECHNIQUE_GBS || TECHNIQUE == TECHNIQUE_RS;
    vec3 n = imageLoad(shading_normals, pixel).xyz;
    float k = (scaled || style == STYLE_CURVATURE) ? imageLoad(curvature, pixel).x : 0.0;
    Scaling s = scaling_for(TECHNIQUE, k);
    vec3 v = view_direction(gl_FragCoord.xy, g.w);

    vec3 color;
    if (style == STYLE_PHONG) {
        color = shade_phong(n, v, s);
    } else if (style == STYLE_TOON) {
        color = shade_toon(n, v, s);
    } else if (style == STYLE_GOOCH) {
        color = shade_gooch(n, v, s);
    } else if (style == STYLE_NORMALS) {
        color = display(g.xyz * 0.5 + 0.5);
    } else if (style == STYLE_ENHANCED_NORMALS) {
        color = display(n * 0.5 + 0.5);
    } else if (style == STYLE_CURVATURE) {
        color = curvature_color(k);
    } else {
        float t = (g.w - frame.depth_range.x) / max(frame.depth_range.y - frame.depth_range.x, 1e-6);
        color = display(vec3(1.0 - clamp(t, 0.0, 1.0)));
    }
    out_color = vec4(color, 1.0);
}
