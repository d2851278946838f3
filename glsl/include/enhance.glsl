// Normal enhancement (SPEC section 3, eq. 5 and 6): a pure function, so the probe shader
// tests exactly what the blur_v+enhance pass runs.

#ifndef ENHANCE_GLSL
#define ENHANCE_GLSL

#include "constants.glsl"

// Below this length a blurred normal has no usable direction: its neighbours cancel (the
// two sides of a thin part, blurred together with --depth-aware-blur false), and
// normalize() of it is 0/0 or noise.
const float MIN_BLURRED_LENGTH = 1e-3;

// n' from the unit normal n and the blurred normal n_s (a weighted mean of unit normals,
// so |n_s| <= 1): smooth n' = normalize(n_s) (eq. 5), sharpen n' = normalize(n +
// lambda_n (n - n_s)) (eq. 6). Where n_s has no direction, n' = n. Where the field is
// locally constant (n_s == n) n' = n bit for bit: renormalizing a unit vector may change
// its last bit, and planes must render as the original.
vec3 enhance_normal(vec3 n, vec3 n_s, uint mode, float lambda_n) {
    if (mode == NORMAL_NONE || n_s == n || length(n_s) < MIN_BLURRED_LENGTH) {
        return n;
    }
    if (mode == NORMAL_SMOOTH) {
        return normalize(n_s);
    }
    // |n + lambda_n (n - n_s)| >= (1 + lambda_n) - lambda_n |n_s| >= 1: never 0.
    return normalize(n + lambda_n * (n - n_s));
}

#endif
