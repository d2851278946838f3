#version 460
// Pass 4a (curvature, horizontal half): each row's derivative and smoothing taps of the
// depth slope D around the pixel m, relative to D_m (see glsl/include/curvature.glsl):
//   curvature_a = (sum diff_a v (D_t - D_m), sum smooth_a v (D_t - D_m))
//   curvature_b = (sum diff_a v, sum smooth_a v, D_m)
// v = 1 on taps on m's surface that are not grazing; a pixel that is not differentiable
// itself writes zeros (and so counts for nothing in the vertical half).
#include "frame.glsl"
#include "compute.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normals;
layout(set = 1, binding = 1, rgba32f) uniform writeonly image2D curvature_a;
layout(set = 1, binding = 2, rgba32f) uniform writeonly image2D curvature_b;

#define CURVATURE_ROWS_ONLY
#include "curvature.glsl"

void row_sums(ivec2 m) {
    vec4 c = imageLoad(normals, m);
    if (!differentiable(c)) {
        imageStore(curvature_a, m, vec4(0.0));
        imageStore(curvature_b, m, vec4(0.0));
        return;
    }
    vec2 d_m = depth_slope(c.xyz);
    int half_size = int(frame.curvature.x);
    vec4 a = vec4(0.0);
    vec2 mass = vec2(0.0);
    for (int i = -half_size; i <= half_size; ++i) {
        ivec2 t = m + ivec2(i, 0);
        if (!inside(t)) continue;
        vec4 n = imageLoad(normals, t);
        if (!differentiable(n) || !same_surface(n, c.w)) continue;
        vec2 d = depth_slope(n.xyz) - d_m;
        float diff = diff_tap(i + half_size);
        float smooth_ = smooth_tap(i + half_size);
        a += vec4(diff * d, smooth_ * d);
        mass += vec2(diff, smooth_);
    }
    imageStore(curvature_a, m, a);
    imageStore(curvature_b, m, vec4(mass, d_m));
}

void main() {
    for (int i = 0; i < PIXELS_PER_INVOCATION; ++i) {
        ivec2 p = invocation_pixel(i);
        if (inside(p)) row_sums(p);
    }
}
