// The styles of SPEC section 6 with the reflectance scaling of the technique: each lobe
// of each light is scaled before the lights are summed (the scalings are not linear).
// GBS scales by Theta with the lobe's P; Radiance Scaling by sigma around its fixed point
// (every Blinn-Phong lobe, the diffuse term of the other styles); the original and
// normal-enhancement-only techniques leave the reflectances alone.

#ifndef SHADING_GLSL
#define SHADING_GLSL

#include "frame.glsl"
#include "theta.glsl"

// What scales a pixel's reflectances: the technique, the curvature k and, for GBS, the
// two lobes' mapped curvature P.
struct Scaling {
    uint technique;
    float k;
    float P_d;
    float P_s;
};

Scaling scaling_for(uint technique, float k) {
    if (technique != TECHNIQUE_GBS) {
        return Scaling(technique, k, 0.0, 0.0);
    }
    return Scaling(technique, k, curvature_mapping(k, frame.lobes.x, frame.lobes.y), curvature_mapping(k, frame.lobes.z, frame.lobes.w));
}

// One lobe's reflectance delta, scaled; P is that lobe's mapped curvature.
float scale_lobe(float delta, Scaling s, float P) {
    if (s.technique == TECHNIQUE_GBS) {
        return theta(delta, P);
    }
    if (s.technique == TECHNIQUE_RS) {
        // RS's convention: kappa > 0 convex, so kappa = -k.
        return radiance_scaling(delta, -s.k, frame.radiance_scaling.y, frame.radiance_scaling.x);
    }
    return delta;
}

float scale_diffuse(float delta, Scaling s) { return scale_lobe(delta, s, s.P_d); }
float scale_specular(float delta, Scaling s) { return scale_lobe(delta, s, s.P_s); }

// rho_s = max(n.h, 0)^f, zero where rho_d is.
float specular_reflectance(vec3 n, vec3 l, vec3 v, float rho_d) {
    vec3 h = normalize(l + v);
    return rho_d > 0.0 ? pow(max(dot(n, h), 0.0), frame.specular.a) : 0.0;
}

// Blinn-Phong, eq. 12: k_a L_a + sum [k_d L Theta(rho_d, P_d) + k_s L Theta(rho_s, P_s)].
vec3 shade_phong(vec3 n, vec3 v, Scaling s) {
    vec3 color = frame.ambient.rgb;
    for (uint i = 0u; i < frame.counts.x; ++i) {
        vec3 l = frame.light_direction[i].xyz;
        float rho_d = max(dot(n, l), 0.0);
        float rho_s = specular_reflectance(n, l, v, rho_d);
        color += frame.light_color[i].rgb * (frame.diffuse.rgb * scale_diffuse(rho_d, s) + frame.specular.rgb * scale_specular(rho_s, s));
    }
    return color;
}

float toon_quantize(float x) {
    float levels = frame.toon.x;
    return floor(0.5 + levels * pow(x, frame.toon.y)) / levels;
}

// Cartoon, eq. 13: delta_d = floor(0.5 + Q_L rho_d^r) / Q_L, then Theta; or, with
// FLAG_TOON_SCALE_FIRST, Theta first and the quantization after it.
vec3 shade_toon(vec3 n, Scaling s) {
    vec3 color = frame.ambient.rgb;
    bool scale_first = (frame.mode.y & FLAG_TOON_SCALE_FIRST) != 0u;
    for (uint i = 0u; i < frame.counts.x; ++i) {
        float rho_d = max(dot(n, frame.light_direction[i].xyz), 0.0);
        float delta = scale_first ? toon_quantize(scale_diffuse(rho_d, s)) : scale_diffuse(toon_quantize(rho_d), s);
        color += frame.light_color[i].rgb * frame.diffuse.rgb * delta;
    }
    return color;
}

// Gooch, eq. 14: t = (1 + n.l) / 2, t' = Theta(t, P_d), t' k_cool + (1 - t') k_warm, with
// k_cool = (0, 0, b) + alpha_g k_d and k_warm = (y, y, 0) + beta_g k_d; the tone is
// averaged over the lights (it is a colour, not a radiance) and the specular lobe added.
vec3 shade_gooch(vec3 n, vec3 v, Scaling s) {
    vec3 cool = frame.gooch_cool.rgb + frame.gooch_cool.a * frame.diffuse.rgb;
    vec3 warm = frame.gooch_warm.rgb + frame.gooch_warm.a * frame.diffuse.rgb;
    vec3 tone = vec3(0.0);
    vec3 highlight = vec3(0.0);
    for (uint i = 0u; i < frame.counts.x; ++i) {
        vec3 l = frame.light_direction[i].xyz;
        float t = scale_diffuse(0.5 * (1.0 + dot(n, l)), s);
        tone += t * cool + (1.0 - t) * warm;
        float rho_s = specular_reflectance(n, l, v, max(dot(n, l), 0.0));
        // Radiance Scaling scales only the diffuse term outside Blinn-Phong.
        float scaled_s = s.technique == TECHNIQUE_RS ? rho_s : scale_specular(rho_s, s);
        highlight += frame.light_color[i].rgb * frame.specular.rgb * scaled_s;
    }
    return tone / float(max(frame.counts.x, 1u)) + highlight;
}

// The paper's curvature colour scale (Fig. 3): convex blue, planar yellow, concave red.
vec3 curvature_color(float k) {
    const vec3 convex = vec3(0.10, 0.25, 0.95);
    const vec3 planar = vec3(1.00, 0.92, 0.25);
    const vec3 concave = vec3(0.90, 0.10, 0.08);
    return k < 0.0 ? mix(planar, convex, min(-k, 1.0)) : mix(planar, concave, min(k, 1.0));
}

// For the study views, which show values as colours: the sRGB target encodes linear
// colour, so decode first and the stored byte is the value itself.
vec3 display(vec3 value) {
    vec3 c = clamp(value, 0.0, 1.0);
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

#endif
