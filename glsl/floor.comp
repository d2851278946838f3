#version 460
// The floor: the cheapest full-image compute pass, reading an RGBA32F image of the
// G-buffer's size and writing one of the same. Every compute pass of the frame reads and
// writes at least that much, so the bench reports each pass as a multiple of it. The
// workgroup shape and the pixels each invocation handles (along a row) are specialization
// constants, so the bench can try several and keep the fastest (passes/floor.rs).
layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;
layout(constant_id = 2) const int PIXELS = 4;

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D source;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D destination;

void main() {
    ivec2 size = imageSize(source);
    for (int i = 0; i < PIXELS; ++i) {
        ivec2 p = ivec2(int(gl_GlobalInvocationID.x) * PIXELS + i, int(gl_GlobalInvocationID.y));
        if (p.x < size.x && p.y < size.y) {
            imageStore(destination, p, imageLoad(source, p));
        }
    }
}
