#version 460
// Pass 2b + 3, fused (timed as "blur_v+enhance"): the vertical half of the normal blur,
// which yields n_s, and the normal enhancement of SPEC section 3 in the same loop:
//   smooth:  n' = normalize(n_s)                    (eq. 5)
//   sharpen: n' = normalize(n + lambda_n (n - n_s)) (eq. 6)
// Output: (n', linear depth); background stays (0, 0, 0, 0). With FLAG_STORE_FOR_READBACK
// (set only when the buffers are read back, e.g. for --dump) also (n_s, linear depth), the
// blurred normals of the paper's Fig. 5; otherwise that store is skipped, since on lavapipe
// every full-image store costs.
#include "frame.glsl"
#include "compute.glsl"
#include "enhance.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;
layout(set = 1, binding = 1, rgba32f) uniform readonly image2D partial;
layout(set = 1, binding = 2, rgba32f) uniform writeonly image2D enhanced;
layout(set = 1, binding = 3, rgba32f) uniform writeonly image2D blurred;

float gauss(int offset) {
    float s = frame.blur.x;
    return exp(-0.5 * float(offset * offset) / (s * s));
}

void blur_column_and_enhance(ivec2 p) {
    vec4 c = imageLoad(normal_depth, p);
    bool write_blurred = (frame.mode.y & FLAG_STORE_FOR_READBACK) != 0u;
    if (c.w <= 0.0) {
        imageStore(enhanced, p, vec4(0.0));
        if (write_blurred) imageStore(blurred, p, vec4(0.0));
        return;
    }
    bool depth_aware = (frame.mode.y & FLAG_DEPTH_AWARE_BLUR) != 0u;
    int radius = int(frame.blur.y);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int b = -radius; b <= radius; ++b) {
        ivec2 q = p + ivec2(0, b);
        if (!inside(q)) continue;
        vec4 t = imageLoad(normal_depth, q);
        if (t.w <= 0.0 || (depth_aware && !same_surface(t, c.w))) continue;
        // Row q's partial sums are relative to n_q; shift them to be relative to n_c.
        vec4 h = imageLoad(partial, q);
        float w = gauss(b);
        sum += w * (h.xyz + h.w * (t.xyz - c.xyz));
        weight += w * h.w;
    }
    vec3 n = c.xyz;
    vec3 n_s = n + sum / weight;  // weight > 0: the centre tap always counts
    imageStore(enhanced, p, vec4(enhance_normal(n, n_s, frame.mode.x, frame.blur.z), c.w));
    if (write_blurred) imageStore(blurred, p, vec4(n_s, c.w));
}

void main() {
    for (int i = 0; i < PIXELS_PER_INVOCATION; ++i) {
        ivec2 p = invocation_pixel(i);
        if (inside(p)) blur_column_and_enhance(p);
    }
}
