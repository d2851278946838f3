#version 460
// Exaggerated shading's light (Rusinkiewicz, Burns, DeCarlo 2006; --technique exaggerated),
// timed as "exaggerated": per pixel, the normals at the N scales (n_0 the G-buffer's, n_1 ..
// n_{N-1} the blurred scales, each written by its own blur_h, blur_v pair) and, per light,
// exaggerated_light (shading.glsl), summed over the lights with their colours:
//   exaggerated = (sum_j L_j E_j, 1); background (0, 0, 0, 0).
// The shading pass puts it in Blinn-Phong's place (shade_exaggerated). Scales past N are
// 1 x 1 stand-ins and never read. N is compiled in (EXAGGERATED_SCALES), so the loops over
// the scales unroll to N iterations, not MAX_EXAGGERATED_SCALES with a branch on a uniform.
#include "frame.glsl"
#include "compute.glsl"
#include "shading.glsl"

// N, the number of scales (1 .. MAX_EXAGGERATED_SCALES; Specialization::exaggerated_scales).
layout(constant_id = 7) const int EXAGGERATED_SCALES = 1;

layout(set = 1, binding = 0, rgba32f) uniform readonly image2D normal_depth;
layout(set = 1, binding = 1, rgba32f) uniform readonly image2D scale_1;
layout(set = 1, binding = 2, rgba32f) uniform readonly image2D scale_2;
layout(set = 1, binding = 3, rgba32f) uniform readonly image2D scale_3;
layout(set = 1, binding = 4, rgba32f) uniform readonly image2D scale_4;
layout(set = 1, binding = 5, rgba32f) uniform readonly image2D scale_5;
layout(set = 1, binding = 6, rgba32f) uniform readonly image2D scale_6;
layout(set = 1, binding = 7, rgba32f) uniform readonly image2D scale_7;
layout(set = 1, binding = 8, rgba32f) uniform writeonly image2D exaggerated;

// The normal of blurred scale i (1 .. 7) at p.
vec3 scale_normal(int i, ivec2 p) {
    switch (i) {
        case 1: return imageLoad(scale_1, p).xyz;
        case 2: return imageLoad(scale_2, p).xyz;
        case 3: return imageLoad(scale_3, p).xyz;
        case 4: return imageLoad(scale_4, p).xyz;
        case 5: return imageLoad(scale_5, p).xyz;
        case 6: return imageLoad(scale_6, p).xyz;
        default: return imageLoad(scale_7, p).xyz;
    }
}

void main() {
    for (int k = 0; k < PIXELS_PER_INVOCATION; ++k) {
        ivec2 p = invocation_pixel(k);
        if (!inside(p)) continue;
        vec4 g = imageLoad(normal_depth, p);
        if (g.w <= 0.0) {
            imageStore(exaggerated, p, vec4(0.0));
            continue;
        }
        vec3 n[MAX_EXAGGERATED_SCALES];
        n[0] = g.xyz;
        [[unroll]] for (int i = 1; i < EXAGGERATED_SCALES; ++i) {
            n[i] = scale_normal(i, p);
        }
        vec3 light = vec3(0.0);
        [[unroll]] for (uint j = 0u; j < LIGHTS; ++j) {
            light += frame.light_color[j].rgb * exaggerated_light(n, EXAGGERATED_SCALES, frame.light_direction[j].xyz);
        }
        imageStore(exaggerated, p, vec4(light, 1.0));
    }
}
