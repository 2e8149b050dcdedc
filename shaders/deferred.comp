#version 450 core
// Deferred pass as a compute shader over the G-buffer: one invocation per pixel. (On NVIDIA's GL
// driver the long cone-tracing loops ran several times slower in a fragment shader.)
#include "deferred_shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba32f) uniform writeonly image2D out_image;
layout(location = 0) uniform ivec2 band_origin;  // the image is shaded in bands of rows

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + band_origin;
  ivec2 size = imageSize(out_image);
  if (any(greaterThanEqual(pixel, size))) return;
  vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
  imageStore(out_image, pixel, shade_pixel(pixel, ndc));
}
