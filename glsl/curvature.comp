#version 460
// Pass 4 (curvature, SPEC section 4 / Algorithm 1). From the normals n' and depth:
//   D = (-n'_x / n'_z, -n'_y / n'_z). Grazing normals (n'_z below n_z_min =
//       frame.curvature.z) are treated like a discontinuity: a tap there takes the
//       centre's D, and a centre there gets k = 0. Clamping n'_z instead makes |D| fall
//       again past the clamp as n_xy shrinks, which paints a false concave ring just
//       inside every silhouette; the clamp stays only as a guard against division by 0.
//   H = dD / d(x, y) per pixel, by the r x r derivative filter (binomial smoothing times a
//       central difference), symmetrized; rows grow downward, so d/dy = -d/drow
//   k_u <= k_v: eigenvalues of H; u: unit eigenvector of k_u (view x, y)
//   w: share of the filter's weight on taps of the same surface; other taps take the
//      centre's D, so nothing is differentiated across background or depth jumps
//   k = tanh(s_k (k_u + k_v)) * w, the tanh argument clamped to +-10 (theta.glsl)
// Entries of H below a float noise floor are zero (see below), so planes give k = 0.
// Outputs: curvature = (k, k_u, k_v, w); direction = (u.x, u.y, 0, 0).
#include "frame.glsl"
#include "compute.glsl"
#include "theta.glsl"

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normals;
layout(set = 1, binding = 1, rgba32f) uniform writeonly image2D curvature;
layout(set = 1, binding = 2, rgba32f) uniform writeonly image2D direction;

// D = -n_xy / n_z, or / n_z^0.4 for MeshLab's softened Radiance Scaling (curvature.w).
vec2 depth_slope(vec3 n) {
    float nz = max(n.z, frame.curvature.z);
    return -n.xy / (frame.curvature.w == 1.0 ? nz : pow(nz, frame.curvature.w));
}

void estimate(ivec2 p) {
    vec4 c = imageLoad(normals, p);
    if (c.w <= 0.0 || c.z < frame.curvature.z) {
        imageStore(curvature, p, vec4(0.0));
        imageStore(direction, p, vec4(0.0));
        return;
    }
    vec2 d_centre = depth_slope(c.xyz);
    int half_size = int(frame.curvature.x);
    vec2 d_dx = vec2(0.0);    // dD/dx, x to the right
    vec2 d_drow = vec2(0.0);  // dD/drow, rows downward
    float valid = 0.0;
    for (int b = -half_size; b <= half_size; ++b) {
        for (int a = -half_size; a <= half_size; ++a) {
            ivec2 q = p + ivec2(a, b);
            vec2 d = d_centre;
            float mass = smooth_tap(a + half_size) * smooth_tap(b + half_size);
            if (inside(q)) {
                vec4 t = imageLoad(normals, q);
                if (same_surface(t, c.w) && t.z >= frame.curvature.z) {
                    d = depth_slope(t.xyz);
                    valid += mass;
                }
            }
            d_dx += diff_tap(a + half_size) * smooth_tap(b + half_size) * d;
            d_drow += smooth_tap(a + half_size) * diff_tap(b + half_size) * d;
        }
    }
    vec2 d_dy = -d_drow;
    // H = [[dDx/dx, dDx/dy], [dDy/dx, dDy/dy]], symmetrized.
    float hxx = d_dx.x;
    float hyy = d_dy.y;
    float hxy = 0.5 * (d_dy.x + d_dx.y);
    // Float noise floor: interpolating equal vertex normals is not bit-exact, so a plane's
    // G-buffer normals vary in their last bits, and D = n_xy / n_z magnifies that by
    // 1 + |D|^2. Entries below 1e-6 (1 + |D|^2) per pixel (a radius of curvature of a
    // million pixels) are that noise, not shape: they are zero.
    float noise_floor = 1e-6 * (1.0 + dot(d_centre, d_centre));
    hxx = abs(hxx) < noise_floor ? 0.0 : hxx;
    hyy = abs(hyy) < noise_floor ? 0.0 : hyy;
    hxy = abs(hxy) < noise_floor ? 0.0 : hxy;
    float mean = 0.5 * (hxx + hyy);
    float radius = sqrt(0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy);
    float k_u = mean - radius;
    float k_v = mean + radius;
    // The larger eigenvalue's eigenvector is at angle 0.5 atan2(2 hxy, hxx - hyy);
    // k_u's is perpendicular to it.
    float angle = radius > 0.0 ? 0.5 * atan(2.0 * hxy, hxx - hyy) : 0.0;
    vec2 u = vec2(-sin(angle), cos(angle));
    float w = clamp(valid, 0.0, 1.0);
    float k = curvature_measure(k_u + k_v, frame.curvature.y) * w;
    imageStore(curvature, p, vec4(k, k_u, k_v, w));
    imageStore(direction, p, vec4(u, 0.0, 0.0));
}

void main() {
    for (int i = 0; i < PIXELS_PER_INVOCATION; ++i) {
        ivec2 p = invocation_pixel(i);
        if (inside(p)) estimate(p);
    }
}
