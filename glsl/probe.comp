#version 460
// Shader-function probe for tests: evaluates the GLSL functions the passes use on inputs
// from a buffer, so the tests compare the shader itself against CPU references.
//   function 0: out.x = theta(delta = in.x, P = in.y)
//   function 1: out.x = curvature_mapping(k = in.x, lambda_k = in.y, alpha = in.z)
//   function 2: out.x = rs_sigma(g = in.x, delta = in.y, a = in.z);
//               out.y = radiance_scaling(delta = in.y, kappa = in.x, gamma = 1, a = in.z)
//   function 3: out.x = curvature_measure(k_sum = in.x, s_k = in.y);
//               out.y = tanh_argument(k_sum = in.x, s_k = in.y)
//   function 4 (inputs in pairs 2i, 2i + 1): out[2i].xyz = enhance_normal(n = in[2i].xyz,
//               n_s = in[2i + 1].xyz, mode = uint(in[2i].w), lambda_n = in[2i + 1].w)
#include "theta.glsl"
#include "enhance.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant) uniform Probe { uint count; uint function; } probe;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= probe.count) return;
    vec4 x = inputs[i];
    vec4 y = vec4(0.0);
    if (probe.function == 0u) {
        y.x = theta(x.x, x.y);
    } else if (probe.function == 1u) {
        y.x = curvature_mapping(x.x, x.y, x.z);
    } else if (probe.function == 2u) {
        y.x = rs_sigma(x.x, x.y, x.z);
        y.y = radiance_scaling(x.y, x.x, 1.0, x.z);
    } else if (probe.function == 3u) {
        y.x = curvature_measure(x.x, x.y);
        y.y = tanh_argument(x.x, x.y);
    } else if (probe.function == 4u) {
        if (i % 2u == 1u || i + 1u >= probe.count) return;
        vec4 second = inputs[i + 1u];
        y = vec4(enhance_normal(x.xyz, second.xyz, uint(x.w), second.w), 0.0);
    }
    outputs[i] = y;
}
