// Per-frame uniforms shared by every pass (set 0, binding 0). Mirrors
// `FrameUniforms` in src/passes/globals.rs field for field (std140, vec4 granularity).
//
// Conventions (SPEC section 2): view space is right-handed, x right, y up, the camera
// looks down -z, so a visible surface has n.z > 0. Image rows grow downward.
// "Linear depth" is the distance along the view axis, -z_view > 0; 0 marks background.

#ifndef FRAME_GLSL
#define FRAME_GLSL

#define MAX_LIGHTS 8

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view;           // world -> view
    mat4 proj;           // view -> clip
    mat4 normal_matrix;  // world -> view for normals (inverse transpose of view)
    vec4 viewport;       // width, height, 1 / width, 1 / height
    vec4 projection;     // x: 1 orthographic, 0 perspective; y: 1 / proj[0][0]; z: 1 / proj[1][1]
    vec4 ambient;        // rgb: k_a L_a
    vec4 diffuse;        // rgb: k_d
    vec4 specular;       // rgb: k_s; a: Blinn-Phong exponent f
    vec4 background;     // rgb: colour where no surface is
    uvec4 counts;        // x: number of lights
    vec4 light_direction[MAX_LIGHTS];  // xyz: unit direction toward the light, view space
    vec4 light_color[MAX_LIGHTS];      // rgb: L_d = L_s of the light
} frame;

// Unit direction from the surface at pixel `pixel` (framebuffer coordinates, y down)
// and linear depth `depth` toward the eye, in view space.
vec3 view_direction(vec2 pixel, float depth) {
    if (frame.projection.x > 0.5) {
        return vec3(0.0, 0.0, 1.0);
    }
    vec2 ndc = vec2(pixel.x * frame.viewport.z * 2.0 - 1.0, 1.0 - pixel.y * frame.viewport.w * 2.0);
    vec3 position = vec3(ndc * depth * frame.projection.yz, -depth);
    return normalize(-position);
}

#endif
