// The curvature measure (SPEC section 4) and curvature-based reflectance scaling
// (section 5): pure functions, no resources, so the probe shader (glsl/probe.comp) tests
// exactly what the curvature and shading passes run.

#ifndef THETA_GLSL
#define THETA_GLSL

// The largest |s_k (k_u + k_v)| handed to tanh. Vulkan's precision for tanh is inherited
// from sinh and cosh, so a conformant driver may evaluate a large argument as inf / inf =
// NaN; tanh(10) is 1 - 4e-9, which rounds to 1 in float32, so the clamp changes nothing
// else.
const float TANH_ARGUMENT_LIMIT = 10.0;

// s_k (k_u + k_v), clamped to what tanh may safely take.
float tanh_argument(float k_sum, float s_k) {
    return clamp(s_k * k_sum, -TANH_ARGUMENT_LIMIT, TANH_ARGUMENT_LIMIT);
}

// k = tanh(s_k (k_u + k_v)) in [-1, 1] (Algorithm 1 step 6), k < 0 convex.
float curvature_measure(float k_sum, float s_k) {
    return tanh(tanh_argument(k_sum, s_k));
}

// P = sign(k) (lambda_k |k|)^alpha: keeps the sign (concave P > 0, convex P < 0).
float curvature_mapping(float k, float lambda_k, float alpha) {
    float m = lambda_k * abs(k);
    return m > 0.0 ? sign(k) * pow(m, alpha) : 0.0;
}

// Theta(delta, P) = delta / (e^P (1 - delta) + delta), eq. 9. Theta(delta, 0) = delta
// exactly (a plane renders as the original); P is clamped so e^P stays finite. delta is
// clamped to [0, 1] first: in float32 |n.h| can exceed 1 by an ulp, pow(n.h, f) then
// gives 1 + 1e-5, and for P above about 11 the denominator e^P (1 - delta) + delta
// crosses zero (a negative or infinite lobe: a black or white speck).
float theta(float delta, float P) {
    delta = clamp(delta, 0.0, 1.0);
    if (P == 0.0 || delta == 0.0) {
        return delta;
    }
    float e = exp(clamp(P, -80.0, 80.0));
    return delta / (e * (1.0 - delta) + delta);
}

// Radiance Scaling's scaling function (Vergne et al. 2010), g = gamma * kappa with the
// RS convention kappa > 0 convex (kappa = -k), a the fixed point:
//   sigma(g, delta) = (a e^-g + delta (1 - a (1 + e^-g))) / (a + delta (e^-g - a (1 + e^-g)))
// sigma = 1 where g = 0 (exactly) or delta = a.
float rs_sigma(float g, float delta, float a) {
    if (g == 0.0) {
        return 1.0;
    }
    float e = exp(clamp(-g, -80.0, 80.0));
    return (a * e + delta * (1.0 - a * (1.0 + e))) / (a + delta * (e - a * (1.0 + e)));
}

// The scaled reflectance delta * sigma, clamped to [0, 1]: on convex pixels with delta
// near 1 the product exceeds 1.
float radiance_scaling(float delta, float kappa, float gamma, float a) {
    return clamp(delta * rs_sigma(gamma * kappa, delta, a), 0.0, 1.0);
}

#endif
