// Curvature-based reflectance scaling (SPEC section 5): pure functions, no resources, so
// the probe shader (glsl/probe.comp) can test exactly what the shading pass runs.

#ifndef THETA_GLSL
#define THETA_GLSL

// P = sign(k) (lambda_k |k|)^alpha: keeps the sign (concave P > 0, convex P < 0).
float curvature_mapping(float k, float lambda_k, float alpha) {
    float m = lambda_k * abs(k);
    return m > 0.0 ? sign(k) * pow(m, alpha) : 0.0;
}

// Theta(delta, P) = delta / (e^P (1 - delta) + delta), eq. 9. Theta(delta, 0) = delta
// exactly (a plane renders as the original); P is clamped so e^P stays finite.
float theta(float delta, float P) {
    if (P == 0.0 || delta <= 0.0) {
        return max(delta, 0.0);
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
