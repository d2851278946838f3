#version 460
// Pass 1 with --estimator mesh: gbuffer.frag, plus the mesh's own k1 + k2 per view unit
// (src/scene/mesh_curvature.rs) interpolated over the triangle into a second attachment.
#include "gbuffer.glsl"

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec3 in_position;  // view space
layout(location = 2) in float in_curvature;

layout(location = 0) out vec4 out_normal_depth;
layout(location = 1) out float out_mesh_curvature;

void main() {
    out_normal_depth = vec4(visible_normal(in_normal, in_position), -in_position.z);
    out_mesh_curvature = in_curvature;
}
