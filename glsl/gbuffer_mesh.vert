#version 460
// Pass 1 with --estimator mesh: gbuffer.vert, passing the mesh's curvature per vertex on
// (binding 1; the view is rigid, so per world unit is per view unit).
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in float in_curvature;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec3 out_position;  // view space
layout(location = 2) out float out_curvature;

void main() {
    vec4 view_position = frame.view * vec4(in_position, 1.0);
    out_normal = mat3(frame.normal_matrix) * in_normal;
    out_position = view_position.xyz;
    out_curvature = in_curvature;
    gl_Position = frame.proj * view_position;
}
