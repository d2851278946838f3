// The separable curvature estimator (SPEC section 4 / Algorithm 1), shared by the
// curvature_v compute pass (staged layout) and the fused shading pass.
//   D = (-n'_x / n'_z, -n'_y / n'_z) (or another field: depth_slope below). Grazing normals (n'_z below n_z_min =
//       frame.curvature.z) are treated like a discontinuity: a tap there is left out and
//       a centre there gets k = 0. Clamping n'_z instead makes |D| fall again past the
//       clamp as n_xy shrinks, which paints a false concave ring just inside every
//       silhouette; the clamp stays only as a guard against division by 0.
//   H = dD / d(x, y) per pixel by the r x r derivative filter: a central difference times
//       a binomial smoothing, separable. curvature_h.comp sums each row's taps relative to
//       the row's centre m, A = (sum diff_a v (D_t - D_m), sum smooth_a v (D_t - D_m)) and
//       B = (sum diff_a v, sum smooth_a v, D_m), v = 1 on taps of m's surface;
//       `estimate` below sums the rows b relative to the pixel p:
//         dD/dx   = sum_b smooth_b v_pm (A_diff(m) + (D_m - D_p) B_diff(m))
//         dD/drow = sum_b diff_b v_pm (A_smooth(m) + (D_m - D_p) B_smooth(m))
//       which on a surface without discontinuities is the r x r filter exactly (the
//       derivative taps sum to 0) at 2r taps instead of r^2; across a discontinuity the
//       tap t counts when it is on m's surface and m on p's. Rows grow downward, so
//       d/dy = -d/drow.
//   k_u <= k_v: eigenvalues of the symmetrized H; u: unit eigenvector of k_u (view x, y)
//   w: share of the filter's weight on taps of the same surface
//   k = tanh(s_k (k_u + k_v)) * w (theta.glsl: the tanh argument is clamped)
// Entries of H below a float noise floor are zero (see below), so planes give k = 0.
//
// --estimator blend: k1 + k2 = b H + (1 - b) M with H the above, M the mesh's own k1 + k2
// (the G-buffer's mesh_curvature, per view unit, times pixel_size), and
// b = smoothstep(0.3, 0.5, n'_z) smoothstep(0.6, 1, w): the paper's estimator where the
// surface faces the camera and the filter stays on it, the mesh's curvature where
// screen-space differentiation fails (grazing normals, silhouettes), k not attenuated there.
//
// The including shader declares the images `normals` (n' or n, with depth),
// `curvature_a` and `curvature_b` (curvature_h's sums) and, for the column sums,
// `mesh_curvature` before including this file.

#ifndef CURVATURE_GLSL
#define CURVATURE_GLSL

#include "frame.glsl"
#include "theta.glsl"

// The estimator (--estimator; ESTIMATOR_* in constants.glsl): a specialization constant,
// so each pipeline is compiled for one and nothing branches on it per tap
// (passes/compute.rs Specialization; ids 0 and 1 are the shading's STYLE, TECHNIQUE).
layout(constant_id = 2) const uint ESTIMATOR = ESTIMATOR_HESSIAN;

// The derivative filter's taps on each side, r / 2 (= frame.curvature.x): a specialization
// constant too (passes/compute.rs Specialization), so the loops over the taps unroll and
// the register-tiled passes keep a strip's window of taps in registers.
layout(constant_id = 4) const int HALF_SIZE = 1;

// The taps of one pixel's row or column: r.
const int FILTER_TAPS = 2 * HALF_SIZE + 1;

// The field the separable estimators differentiate (ESTIMATOR):
//   hessian:    D = -n_xy / n_z, the depth slope (the paper's);
//   rs:         D = -n_xy / n_z^0.4, MeshLab's softened slope (exponent in curvature.w);
//   divergence: D = -n_xy, whose Jacobian's trace is -div(n_xy) = k1 + k2 exactly under an
//               orthographic camera; it needs no division, so grazing taps count.
vec2 depth_slope(vec3 n) {
    if (ESTIMATOR == ESTIMATOR_DIVERGENCE) {
        return -n.xy;
    }
    float nz = max(n.z, frame.curvature.z);
    return -n.xy / (ESTIMATOR == ESTIMATOR_RS ? pow(nz, frame.curvature.w) : nz);
}

// A texel the estimator differentiates: covered, and not grazing where D divides by n_z.
bool differentiable(vec4 t) {
    return t.w > 0.0 && (ESTIMATOR == ESTIMATOR_DIVERGENCE || t.z >= frame.curvature.z);
}

// curvature_h, which writes the row sums, defines CURVATURE_ROWS_ONLY: the column sums
// below read them.
#ifndef CURVATURE_ROWS_ONLY

struct Curvature {
    vec4 k;    // k, k_u, k_v, w
    vec2 u;    // direction of k_u
};

Curvature no_curvature() {
    return Curvature(vec4(0.0), vec2(0.0));
}

// The column sums of the rows' sums at a pixel whose slope is d_p.
struct Sums {
    vec2 d_dx;    // dD/dx, x to the right
    vec2 d_drow;  // dD/drow, rows downward
    float valid;  // the share of the filter's weight on valid taps
};

Sums no_sums() {
    return Sums(vec2(0.0), vec2(0.0), 0.0);
}

// Adds row b (offset from the pixel) with its sums a (curvature_a) and s (curvature_b).
Sums add_row(Sums sums, int b, vec4 a, vec4 s, vec2 d_p) {
    vec2 shift = s.zw - d_p;
    sums.d_dx += smooth_tap(b + HALF_SIZE) * (a.xy + shift * s.x);
    sums.d_drow += diff_tap(b + HALF_SIZE) * (a.zw + shift * s.y);
    sums.valid += smooth_tap(b + HALF_SIZE) * s.y;
    return sums;
}

// The symmetrized Hessian of D from the sums, its eigenvalues, k and, when `direction`
// (only the read-back uses it: the shading does not), k_u's direction; otherwise u = 0
// (its atan, sin and cos cost lavapipe about 3 ms a frame at 1024x768).
Curvature from_sums(Sums sums, vec2 d_p, bool direction) {
    vec2 d_dx = sums.d_dx;
    vec2 d_dy = -sums.d_drow;
    // H = [[dDx/dx, dDx/dy], [dDy/dx, dDy/dy]], symmetrized.
    float hxx = d_dx.x;
    float hyy = d_dy.y;
    float hxy = 0.5 * (d_dy.x + d_dx.y);
    // Float noise floor: interpolating equal vertex normals is not bit-exact, so a plane's
    // G-buffer normals vary in their last bits, and D = n_xy / n_z magnifies that by
    // 1 + |D|^2. Entries below 1e-6 (1 + |D|^2) per pixel (a radius of curvature of a
    // million pixels) are that noise, not shape: they are zero.
    float noise_floor = 1e-6 * (1.0 + dot(d_p, d_p));
    hxx = abs(hxx) < noise_floor ? 0.0 : hxx;
    hyy = abs(hyy) < noise_floor ? 0.0 : hyy;
    hxy = abs(hxy) < noise_floor ? 0.0 : hxy;
    float mean = 0.5 * (hxx + hyy);
    float radius = sqrt(0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy);
    float k_u = mean - radius;
    float k_v = mean + radius;
    // The larger eigenvalue's eigenvector is at angle 0.5 atan2(2 hxy, hxx - hyy);
    // k_u's is perpendicular to it.
    vec2 u = vec2(0.0);
    if (direction) {
        float angle = radius > 0.0 ? 0.5 * atan(2.0 * hxy, hxx - hyy) : 0.0;
        u = vec2(-sin(angle), cos(angle));
    }
    float w = clamp(sums.valid, 0.0, 1.0);
    float k = curvature_measure(k_u + k_v, frame.curvature.y) * w;
    return Curvature(vec4(k, k_u, k_v, w), u);
}

// --estimator blend: `h` (the Hessian's, w in h.k.w) mixed with the mesh's curvature at
// the covered pixel p whose n' and depth are `centre`.
Curvature with_mesh(Curvature h, vec4 centre, ivec2 p) {
    float mesh_sum = imageLoad(mesh_curvature, p).x * pixel_size(centre.w);
    float b = smoothstep(0.3, 0.5, centre.z) * smoothstep(0.6, 1.0, h.k.w);
    float k_u = mix(0.5 * mesh_sum, h.k.y, b);
    float k_v = mix(0.5 * mesh_sum, h.k.z, b);
    float k = curvature_measure(k_u + k_v, frame.curvature.y) * mix(1.0, h.k.w, b);
    return Curvature(vec4(k, k_u, k_v, h.k.w), h.u);
}

// The curvature at the pixel p from its column: `column[j]` the normals (n' or n, with
// depth) at row offset j - HALF_SIZE, `a[j]` and `s[j]` curvature_h's sums there, all
// (0, 0, 0, 0) outside the image. Rows are added in order of their offset. With
// `direction`, also k_u's direction (from_sums).
Curvature estimate_column(ivec2 p, vec4 column[FILTER_TAPS], vec4 a[FILTER_TAPS], vec4 s[FILTER_TAPS], bool direction) {
    vec4 c = column[HALF_SIZE];
    const bool blend = ESTIMATOR == ESTIMATOR_BLEND;
    if (!differentiable(c)) {
        return blend && c.w > 0.0 ? with_mesh(no_curvature(), c, p) : no_curvature();
    }
    vec2 d_p = depth_slope(c.xyz);
    Sums sums = no_sums();
    [[unroll]] for (int j = 0; j < FILTER_TAPS; ++j) {
        if (!differentiable(column[j]) || !same_surface(column[j], c.w)) continue;
        sums = add_row(sums, j - HALF_SIZE, a[j], s[j], d_p);
    }
    Curvature h = from_sums(sums, d_p, direction);
    return blend ? with_mesh(h, c, p) : h;
}

// The curvature at p, its column loaded here (the fused shading pass: one pixel per
// invocation); k_u's direction only with `direction`.
Curvature estimate(ivec2 p, ivec2 size, bool direction) {
    vec4 column[FILTER_TAPS];
    vec4 a[FILTER_TAPS];
    vec4 s[FILTER_TAPS];
    [[unroll]] for (int j = 0; j < FILTER_TAPS; ++j) {
        ivec2 m = p + ivec2(0, j - HALF_SIZE);
        bool in_image = m.y >= 0 && m.y < size.y;
        column[j] = in_image ? imageLoad(normals, m) : vec4(0.0);
        a[j] = in_image ? imageLoad(curvature_a, m) : vec4(0.0);
        s[j] = in_image ? imageLoad(curvature_b, m) : vec4(0.0);
    }
    return estimate_column(p, column, a, s, direction);
}

#endif  // CURVATURE_ROWS_ONLY

#endif
