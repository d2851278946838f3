#version 460
// Shader-function probe for tests: evaluates the GLSL functions the shading pass uses on
// inputs from a buffer, so the tests compare the shader itself against CPU references.
//   function 0: out.x = theta(delta = in.x, P = in.y)
//   function 1: out.x = curvature_mapping(k = in.x, lambda_k = in.y, alpha = in.z)
//   function 2: out.x = rs_sigma(g = in.x, delta = in.y, a = in.z);
//               out.y = radiance_scaling(delta = in.y, kappa = in.x, gamma = 1, a = in.z)
#include "theta.glsl"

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
    }
    outputs[i] = y;
}
