#version 460
// Pass 1 (G-buffer): world-space mesh to view-space normal and linear depth.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec3 out_position;  // view space

void main() {
    vec4 view_position = frame.view * vec4(in_position, 1.0);
    out_normal = mat3(frame.normal_matrix) * in_normal;
    out_position = view_position.xyz;
    gl_Position = frame.proj * view_position;
}
