// The G-buffer's fragment logic, shared by gbuffer.frag and gbuffer_mesh.frag.

#ifndef GBUFFER_GLSL
#define GBUFFER_GLSL

#include "frame.glsl"

// The unit view-space normal the G-buffer stores for a fragment with the interpolated
// vertex normal `normal` at view-space `position`.
vec3 visible_normal(vec3 normal, vec3 position) {
    float len = length(normal);
    if (len > 1e-6) {
        vec3 n = normal / len;
        // No culling. A back face seen through an open mesh has normals pointing away:
        // flip them. A triangle wound against its neighbours (scans have some) is back
        // facing too, but its vertex normals already face the eye: keep those, or each
        // such triangle shows as a dark speck.
        vec3 to_eye = frame.projection.x > 0.5 ? vec3(0.0, 0.0, 1.0) : normalize(-position);
        if (!gl_FrontFacing && dot(n, to_eye) < 0.0) {
            n = -n;
        }
        return n;
    }
    // Vertex normals that cancel inside a triangle (opposed normals on a sliver, as scans
    // have) interpolate to zero: take the face's own normal, which faces the eye (window y
    // grows downward, so dFdy runs toward -y in view space).
    return normalize(cross(dFdy(position), dFdx(position)));
}

#endif
