#version 460
// Pass 1 (G-buffer): writes (n.xyz, linear depth); the clear value (0, 0, 0, 0) marks
// background, so coverage is depth > 0.
#include "gbuffer.glsl"

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec3 in_position;  // view space

layout(location = 0) out vec4 out_normal_depth;

void main() {
    out_normal_depth = vec4(visible_normal(in_normal, in_position), -in_position.z);
}
