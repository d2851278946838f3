#version 460
// Pass 1 (G-buffer): writes (n.xyz, linear depth); the clear value (0, 0, 0, 0) marks
// background, so coverage is depth > 0.
layout(location = 0) in vec3 in_normal;
layout(location = 1) in float in_depth;

layout(location = 0) out vec4 out_normal_depth;

void main() {
    vec3 n = normalize(in_normal);
    // No culling: a back face seen through an open mesh still faces the eye.
    if (!gl_FrontFacing) {
        n = -n;
    }
    out_normal_depth = vec4(n, in_depth);
}
