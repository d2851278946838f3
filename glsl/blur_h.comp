#version 460
// Pass 2a (normal blur, horizontal half). Normalized convolution over covered taps on the
// same surface (SPEC section 3), accumulated relative to the centre normal so that a
// constant field blurs to itself exactly:
//   partial = (sum_a w_a m_a (n_a - n_c), sum_a w_a m_a)
// The vertical half (blur_v_enhance.comp) completes the 2D Gaussian and divides.
#include "frame.glsl"
#include "compute.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;
layout(set = 1, binding = 1, rgba32f) uniform writeonly image2D partial;

float gauss(int offset) {
    float s = frame.blur.x;
    return exp(-0.5 * float(offset * offset) / (s * s));
}

void blur_row(ivec2 p) {
    vec4 c = imageLoad(normal_depth, p);
    if (c.w <= 0.0) {
        imageStore(partial, p, vec4(0.0));
        return;
    }
    bool depth_aware = (frame.mode.y & FLAG_DEPTH_AWARE_BLUR) != 0u;
    int radius = int(frame.blur.y);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int a = -radius; a <= radius; ++a) {
        ivec2 q = p + ivec2(a, 0);
        if (!inside(q)) continue;
        vec4 t = imageLoad(normal_depth, q);
        if (t.w <= 0.0 || (depth_aware && !same_surface(t, c.w))) continue;
        float w = gauss(a);
        sum += w * (t.xyz - c.xyz);
        weight += w;
    }
    imageStore(partial, p, vec4(sum, weight));
}

void main() {
    for (int i = 0; i < PIXELS_PER_INVOCATION; ++i) {
        ivec2 p = invocation_pixel(i);
        if (inside(p)) blur_row(p);
    }
}
