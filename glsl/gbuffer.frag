#version 460
// Pass 1 (G-buffer): writes (n.xyz, linear depth); the clear value (0, 0, 0, 0) marks
// background, so coverage is depth > 0.
#include "frame.glsl"

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec3 in_position;  // view space

layout(location = 0) out vec4 out_normal_depth;

void main() {
    vec3 n;
    float len = length(in_normal);
    if (len > 1e-6) {
        n = in_normal / len;
        // No culling. A back face seen through an open mesh has normals pointing away:
        // flip them. A triangle wound against its neighbours (scans have some) is back
        // facing too, but its vertex normals already face the eye: keep those, or each
        // such triangle shows as a dark speck.
        vec3 to_eye = frame.projection.x > 0.5 ? vec3(0.0, 0.0, 1.0) : normalize(-in_position);
        if (!gl_FrontFacing && dot(n, to_eye) < 0.0) {
            n = -n;
        }
    } else {
        // Vertex normals that cancel inside a triangle (opposed normals on a sliver, as
        // scans have) interpolate to zero: take the face's own normal, which faces the
        // eye (window y grows downward, so dFdy runs toward -y in view space).
        n = normalize(cross(dFdy(in_position), dFdx(in_position)));
    }
    out_normal_depth = vec4(n, -in_position.z);
}
