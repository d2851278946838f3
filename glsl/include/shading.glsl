// Lighting models (SPEC section 6), written once for every style and technique.

#ifndef SHADING_GLSL
#define SHADING_GLSL

#include "frame.glsl"

// Blinn-Phong (eq. 12 with P = 0): k_a L_a + sum over lights of
// k_d L rho_d + k_s L rho_s, rho_d = max(n.l, 0), rho_s = max(n.h, 0)^f, zero where rho_d is.
vec3 blinn_phong(vec3 n, vec3 v) {
    vec3 color = frame.ambient.rgb;
    for (uint i = 0u; i < frame.counts.x; ++i) {
        vec3 l = frame.light_direction[i].xyz;
        vec3 h = normalize(l + v);
        float rho_d = max(dot(n, l), 0.0);
        float rho_s = rho_d > 0.0 ? pow(max(dot(n, h), 0.0), frame.specular.a) : 0.0;
        color += frame.light_color[i].rgb * (frame.diffuse.rgb * rho_d + frame.specular.rgb * rho_s);
    }
    return color;
}

#endif
