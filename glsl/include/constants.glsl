// Constants shared by the shaders and the Rust side (src/params.rs, src/passes/globals.rs),
// kept apart from frame.glsl so that the probe shader, which has no frame uniforms, can
// use them too.

#ifndef CONSTANTS_GLSL
#define CONSTANTS_GLSL

#define MAX_LIGHTS 8
#define MAX_KERNEL 15

// Style indices (params.rs, Style): the shading pass's specialization constant STYLE.
#define STYLE_PHONG 0u
#define STYLE_TOON 1u
#define STYLE_GOOCH 2u
#define STYLE_NORMALS 3u
#define STYLE_ENHANCED_NORMALS 4u
#define STYLE_CURVATURE 5u
#define STYLE_DEPTH 6u

// Technique indices (params.rs, Technique): the shading pass's constant TECHNIQUE.
#define TECHNIQUE_NONE 0u
#define TECHNIQUE_NORMAL 1u
#define TECHNIQUE_RS 2u
#define TECHNIQUE_GBS 3u

// Normal modes (params.rs, NormalMode).
#define NORMAL_NONE 0u
#define NORMAL_SMOOTH 1u
#define NORMAL_SHARPEN 2u

// Bits of mode.y (src/passes/globals.rs, FLAG_*).
#define FLAG_DEPTH_AWARE_BLUR 1u
#define FLAG_TOON_SCALE_FIRST 2u
#define FLAG_GOOCH_AS_PRINTED 4u
#define FLAG_TOON_SPECULAR 8u
#define FLAG_WRITE_BLURRED 16u

#endif
