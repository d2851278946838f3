// Shared layout of the image-space compute passes. On lavapipe the cost of a dispatch is
// dominated by per-invocation overhead, so each invocation handles several pixels: a
// register-tiled strip of STRIP (below), or PIXELS_PER_INVOCATION horizontally adjacent
// pixels computed one by one; src/passes/compute.rs (Invocation) sizes the dispatch to
// match and checks the local size (passes/contract.rs).

#ifndef COMPUTE_GLSL
#define COMPUTE_GLSL

// PIXELS_PER_INVOCATION, STRIP and LOCAL_SIZE come from constants.glsl (src/shader_constants.rs).
// Column strips run in 64 x 1 workgroups, so a workgroup reads whole 1 KB runs of each
// row as an 8 x 8 workgroup of row strips does (Invocation::local_size).
#ifdef STRIP_ALONG_COLUMN
layout(local_size_x = LOCAL_SIZE * LOCAL_SIZE, local_size_y = 1, local_size_z = 1) in;
#else
layout(local_size_x = LOCAL_SIZE, local_size_y = LOCAL_SIZE, local_size_z = 1) in;
#endif

ivec2 image_size() { return ivec2(frame.viewport.xy); }

bool inside(ivec2 p) { return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, image_size())); }

// Pixel i (0 <= i < PIXELS_PER_INVOCATION) of this invocation. Each shader's main() is
//   for (int i = 0; i < PIXELS_PER_INVOCATION; ++i) { ivec2 p = invocation_pixel(i); if (inside(p)) ... }
ivec2 invocation_pixel(int i) {
    return ivec2(int(gl_GlobalInvocationID.x) * PIXELS_PER_INVOCATION + i, int(gl_GlobalInvocationID.y));
}

// Register-tiled passes: an invocation handles STRIP adjacent pixels from strip_origin(),
// one strip_step() apart: along a row, or along a column where the shader defines
// STRIP_ALONG_COLUMN before including this file (the passes whose taps are vertical), so
// that each texel of the strip's window is loaded once and reused by every pixel it
// reaches. src/passes/compute.rs sizes the dispatch from the pass's `Invocation`.
#ifdef STRIP_ALONG_COLUMN
ivec2 strip_step() { return ivec2(0, 1); }
ivec2 strip_origin() { return ivec2(gl_GlobalInvocationID.x, gl_GlobalInvocationID.y * STRIP); }
#else
ivec2 strip_step() { return ivec2(1, 0); }
ivec2 strip_origin() { return ivec2(gl_GlobalInvocationID.x * STRIP, gl_GlobalInvocationID.y); }
#endif

#endif
