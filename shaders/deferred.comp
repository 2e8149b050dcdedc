#version 450 core
// Deferred pass as a compute shader over the G-buffer: one invocation per pixel. (On NVIDIA's GL
// driver the long cone-tracing loops ran several times slower in a fragment shader.) Built a
// second time with VCT_PASSES for renders that ask for render passes.
#include "deferred_shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba32f) uniform writeonly image2D out_image;
#ifdef VCT_PASSES
layout(binding = 1, rgba32f) uniform writeonly image2DArray out_passes;  // a layer per pass asked for
#endif
layout(location = 0) uniform ivec2 band_origin;  // the image is shaded in bands of rows

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + band_origin;
  ivec2 size = imageSize(out_image);
  if (any(greaterThanEqual(pixel, size))) return;
  vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
#ifndef VCT_PASSES
  imageStore(out_image, pixel, shade_pixel(pixel, ndc));
#else
  for (int i = 0; i < VCT_PASS_COUNT; ++i) pass_values[i] = vec3(0.0);
  vec4 color = shade_pixel(pixel, ndc);
  imageStore(out_image, pixel, color);
  if (texelFetch(gbuffer_depth, pixel, 0).r <= 0.0) {  // the background: what the camera sees of the world
    pass_values[VCT_PASS_DEPTH] = vec3(VCT_PASS_BACKGROUND_DEPTH);
    pass_values[VCT_PASS_ENVIRONMENT] = color.rgb;
  }
  int mask = frame.gi.y;
  for (int i = 0; i < VCT_PASS_COUNT; ++i) {
    if ((mask & (1 << i)) == 0) continue;
    vec3 value = pass_values[i];
    if (any(isnan(value))) value = vec3(0.0);  // nothing non-finite leaves the renderer
    value = clamp(value, vec3(-3.0e38), vec3(3.0e38));
    imageStore(out_passes, ivec3(pixel, bitCount(mask & ((1 << i) - 1))), vec4(value, 1.0));
  }
#endif
}
