#version 460
// Last pass (shading): a fullscreen triangle that lights each covered pixel from the
// G-buffer and writes linear colour to an sRGB target (the hardware encodes).
#include "frame.glsl"
#include "shading.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 g = imageLoad(normal_depth, pixel);
    if (g.w <= 0.0) {
        out_color = vec4(frame.background.rgb, 1.0);
        return;
    }
    vec3 n = g.xyz;
    vec3 v = view_direction(gl_FragCoord.xy, g.w);
    out_color = vec4(blinn_phong(n, v), 1.0);
}
