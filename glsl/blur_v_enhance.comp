#version 460
// Pass 2b + 3, fused (timed as "blur_v+enhance"): the vertical half of the normal blur,
// which yields n_s, and the normal enhancement of SPEC section 3 in the same loop:
//   smooth:  n' = normalize(n_s)                    (eq. 5)
//   sharpen: n' = normalize(n + lambda_n (n - n_s)) (eq. 6)
// Output: (n', linear depth); background stays (0, 0, 0, 0). With FLAG_STORE_FOR_READBACK
// (set only when the buffers are read back, e.g. for --dump) also (n_s, linear depth), the
// blurred normals of the paper's Fig. 5; otherwise that store is skipped, since on lavapipe
// every full-image store costs.
// Register tiling: an invocation handles a column strip of STRIP pixels from one window of
// STRIP + 2 BLUR_RADIUS rows of normals and partial sums, each loaded once.
#define STRIP_ALONG_COLUMN
#include "frame.glsl"
#include "compute.glsl"
#include "blur.glsl"
#include "enhance.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;
layout(set = 1, binding = 1, rgba32f) uniform readonly image2D partial;
layout(set = 1, binding = 2, rgba32f) uniform writeonly image2D enhanced;
layout(set = 1, binding = 3, rgba32f) uniform writeonly image2D blurred;

void main() {
    ivec2 origin = strip_origin();
    bool write_blurred = (frame.mode.y & FLAG_STORE_FOR_READBACK) != 0u;
    bool depth_aware = (frame.mode.y & FLAG_DEPTH_AWARE_BLUR) != 0u;
    vec4 taps[BLUR_WINDOW];  // (0, 0, 0, 0) outside the image, like background
    vec4 rows[BLUR_WINDOW];
    [[unroll]] for (int t = 0; t < BLUR_WINDOW; ++t) {
        ivec2 q = origin + strip_step() * (t - BLUR_RADIUS);
        bool in_image = inside(q);
        taps[t] = in_image ? imageLoad(normal_depth, q) : vec4(0.0);
        rows[t] = in_image ? imageLoad(partial, q) : vec4(0.0);
    }
    [[unroll]] for (int i = 0; i < STRIP; ++i) {
        ivec2 p = origin + strip_step() * i;
        vec4 c = taps[i + BLUR_RADIUS];
        vec3 sum = vec3(0.0);
        float weight = 0.0;
        [[unroll]] for (int b = -BLUR_RADIUS; b <= BLUR_RADIUS; ++b) {
            vec4 t = taps[i + BLUR_RADIUS + b];
            if (t.w <= 0.0 || (depth_aware && !same_surface(t, c.w))) continue;
            // Row q's partial sums are relative to n_q; shift them to be relative to n_c.
            vec4 h = rows[i + BLUR_RADIUS + b];
            float w = gauss(b);
            sum += w * (h.xyz + h.w * (t.xyz - c.xyz));
            weight += w * h.w;
        }
        // One store per image and pixel, background included (a store in each branch
        // would be two masked stores per pixel on lavapipe).
        bool covered = c.w > 0.0;
        vec3 n = c.xyz;
        vec3 n_s = n + sum / weight;  // where covered, weight > 0: the centre tap counts
        vec4 n_enhanced = covered ? vec4(enhance_normal(n, n_s, frame.mode.x, frame.blur.z), c.w) : vec4(0.0);
        if (!inside(p)) continue;
        imageStore(enhanced, p, n_enhanced);
        if (write_blurred) imageStore(blurred, p, covered ? vec4(n_s, c.w) : vec4(0.0));
    }
}
