#version 460
// Pass 4a (curvature, horizontal half): each row's derivative and smoothing taps of the
// depth slope D around the pixel m, relative to D_m (see glsl/include/curvature.glsl):
//   curvature_a = (sum diff_a v (D_t - D_m), sum smooth_a v (D_t - D_m))
//   curvature_b = (sum diff_a v, sum smooth_a v, D_m)
// v = 1 on taps on m's surface that are not grazing; a pixel that is not differentiable
// itself writes zeros (and so counts for nothing in the vertical half).
// Register tiling: an invocation handles a row strip of STRIP pixels from one window of
// STRIP + 2 HALF_SIZE taps, each loaded once and its D computed once.
#include "frame.glsl"
#include "compute.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normals;
layout(set = 1, binding = 1, rgba32f) uniform writeonly image2D curvature_a;
layout(set = 1, binding = 2, rgba32f) uniform writeonly image2D curvature_b;

#define CURVATURE_ROWS_ONLY
#include "curvature.glsl"

const int WINDOW = STRIP + 2 * HALF_SIZE;

void main() {
    ivec2 origin = strip_origin();
    vec4 taps[WINDOW];  // (0, 0, 0, 0) outside the image, like background
    vec2 slope[WINDOW];
    [[unroll]] for (int t = 0; t < WINDOW; ++t) {
        ivec2 q = origin + strip_step() * (t - HALF_SIZE);
        taps[t] = inside(q) ? imageLoad(normals, q) : vec4(0.0);
        slope[t] = depth_slope(taps[t].xyz);  // used only where differentiable
    }
    [[unroll]] for (int i = 0; i < STRIP; ++i) {
        ivec2 m = origin + strip_step() * i;
        vec4 c = taps[i + HALF_SIZE];
        if (!inside(m)) continue;
        if (!differentiable(c)) {
            imageStore(curvature_a, m, vec4(0.0));
            imageStore(curvature_b, m, vec4(0.0));
            continue;
        }
        vec2 d_m = slope[i + HALF_SIZE];
        vec4 a = vec4(0.0);
        vec2 mass = vec2(0.0);
        [[unroll]] for (int j = -HALF_SIZE; j <= HALF_SIZE; ++j) {
            vec4 n = taps[i + HALF_SIZE + j];
            if (!differentiable(n) || !same_surface(n, c.w)) continue;
            vec2 d = slope[i + HALF_SIZE + j] - d_m;
            float diff = diff_tap(j + HALF_SIZE);
            float smooth_ = smooth_tap(j + HALF_SIZE);
            a += vec4(diff * d, smooth_ * d);
            mass += vec2(diff, smooth_);
        }
        imageStore(curvature_a, m, a);
        imageStore(curvature_b, m, vec4(mass, d_m));
    }
}
