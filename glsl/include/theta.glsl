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

#endif
