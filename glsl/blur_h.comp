#version 460
// Pass 2a (normal blur, horizontal half). Normalized convolution over covered taps on the
// same surface (SPEC section 3), accumulated relative to the centre normal so that a
// constant field blurs to itself exactly:
//   partial = (sum_a w_a m_a (n_a - n_c), sum_a w_a m_a)
// The vertical half (blur_v_enhance.comp) completes the 2D Gaussian and divides.
// Register tiling: an invocation blurs a row strip of STRIP pixels from one window of
// STRIP + 2 BLUR_RADIUS taps, each loaded once (at sigma 1: 14 loads for 8 pixels
// instead of 56); every pixel still adds its own taps in the order of a.
#include "frame.glsl"
#include "compute.glsl"
#include "blur.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;
layout(set = 1, binding = 1, rgba32f) uniform writeonly image2D partial;

void main() {
    ivec2 origin = strip_origin();
    bool depth_aware = (frame.mode.y & FLAG_DEPTH_AWARE_BLUR) != 0u;
    vec4 window[BLUR_WINDOW];  // (0, 0, 0, 0) outside the image, like background
    [[unroll]] for (int t = 0; t < BLUR_WINDOW; ++t) {
        ivec2 q = origin + strip_step() * (t - BLUR_RADIUS);
        window[t] = inside(q) ? imageLoad(normal_depth, q) : vec4(0.0);
    }
    [[unroll]] for (int i = 0; i < STRIP; ++i) {
        ivec2 p = origin + strip_step() * i;
        vec4 c = window[i + BLUR_RADIUS];
        vec3 sum = vec3(0.0);
        float weight = 0.0;
        [[unroll]] for (int a = -BLUR_RADIUS; a <= BLUR_RADIUS; ++a) {
            vec4 t = window[i + BLUR_RADIUS + a];
            if (t.w <= 0.0 || (depth_aware && !same_surface(t, c.w))) continue;
            float w = gauss(a);
            sum += w * (t.xyz - c.xyz);
            weight += w;
        }
        if (inside(p)) imageStore(partial, p, c.w > 0.0 ? vec4(sum, weight) : vec4(0.0));
    }
}
