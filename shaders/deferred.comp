#version 450 core
// Deferred pass as a compute shader over the G-buffer: one invocation per pixel. (On NVIDIA's GL
// driver the long cone-tracing loops ran several times slower in a fragment shader.) Built a
// second time with VCT_PASSES for renders that ask for render passes.
#include "deferred_shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba32f) uniform writeonly image2D out_image;
#ifdef VCT_PASSES
layout(binding = 1, rgba32f) uniform writeonly image2DArray out_passes;  // a layer per pass asked for

// Pass `id` (a constant: pass_values stays in registers) into its layer, if it was asked for.
void store_pass(int id, ivec2 pixel) {
  int mask = frame.gi.y;
  if ((mask & (1 << id)) == 0) return;
  vec3 value = pass_values[id];
  // Nothing non-finite leaves the renderer: NaN -> 0, +-Inf -> +-3e38, tested on the bits (as in
  // resolve.comp) so that no fast-math folds it away.
  uvec3 bits = floatBitsToUint(value);
  bvec3 nan = bvec3(((bits.x & 0x7f800000u) == 0x7f800000u) && ((bits.x & 0x007fffffu) != 0u),
                    ((bits.y & 0x7f800000u) == 0x7f800000u) && ((bits.y & 0x007fffffu) != 0u),
                    ((bits.z & 0x7f800000u) == 0x7f800000u) && ((bits.z & 0x007fffffu) != 0u));
  value = vec3(nan.x ? 0.0 : value.x, nan.y ? 0.0 : value.y, nan.z ? 0.0 : value.z);
  value = clamp(value, vec3(-3.0e38), vec3(3.0e38));
  imageStore(out_passes, ivec3(pixel, bitCount(mask & ((1 << id) - 1))), vec4(value, 1.0));
}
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
  pass_values = vec3[VCT_PASS_COUNT](vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0),
                                     vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
  vec4 color = shade_pixel(pixel, ndc);
  imageStore(out_image, pixel, color);
  if (texelFetch(gbuffer_depth, pixel, 0).r <= 0.0) {  // the background: what the camera sees of the world
    pass_values[VCT_PASS_DEPTH] = vec3(VCT_PASS_BACKGROUND_DEPTH);
    pass_values[VCT_PASS_ENVIRONMENT] = color.rgb;
  }
  store_pass(VCT_PASS_DEPTH, pixel);
  store_pass(VCT_PASS_NORMAL, pixel);
  store_pass(VCT_PASS_DIFFUSE_DIRECT, pixel);
  store_pass(VCT_PASS_DIFFUSE_INDIRECT, pixel);
  store_pass(VCT_PASS_DIFFUSE_COLOR, pixel);
  store_pass(VCT_PASS_GLOSSY_DIRECT, pixel);
  store_pass(VCT_PASS_GLOSSY_INDIRECT, pixel);
  store_pass(VCT_PASS_GLOSSY_COLOR, pixel);
  store_pass(VCT_PASS_EMISSION, pixel);
  store_pass(VCT_PASS_ENVIRONMENT, pixel);
  store_pass(VCT_PASS_AO, pixel);
#endif
  vct_flush_samples(0);
}
