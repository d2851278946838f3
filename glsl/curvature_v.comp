#version 460
// Pass 4b (curvature, vertical half): the column sums of curvature_h's rows, the
// symmetrized Hessian of D, its eigenvalues and k (glsl/include/curvature.glsl).
// Outputs: curvature = (k, k_u, k_v, w); direction = (u.x, u.y, 0, 0).
#include "frame.glsl"
#include "compute.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normals;
layout(set = 1, binding = 1, rgba32f) uniform readonly image2D curvature_a;
layout(set = 1, binding = 2, rgba32f) uniform readonly image2D curvature_b;
layout(set = 1, binding = 3, r32f) uniform readonly image2D mesh_curvature;  // --estimator blend
layout(set = 1, binding = 4, rgba32f) uniform writeonly image2D curvature;
layout(set = 1, binding = 5, rgba32f) uniform writeonly image2D direction;

#include "curvature.glsl"

void main() {
    for (int i = 0; i < PIXELS_PER_INVOCATION; ++i) {
        ivec2 p = invocation_pixel(i);
        if (inside(p)) {
            Curvature c = estimate(p, image_size());
            imageStore(curvature, p, c.k);
            imageStore(direction, p, vec4(c.u, 0.0, 0.0));
        }
    }
}
