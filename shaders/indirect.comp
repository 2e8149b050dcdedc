#version 450 core
// Sub-sampled final gather (spec 8.1.8, screen-space sub-sampling): cone traces for one pixel in
// f x f; the deferred pass upsamples them with depth and normal weights.
#include "deferred_shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 1, rgba16f) uniform writeonly image2D out_diffuse_ao;
layout(binding = 2, rgba16f) uniform writeonly image2D out_specular;
layout(location = 0) uniform ivec2 band_origin;  // the gather runs in bands of rows

void main() {
  ivec2 lo = ivec2(gl_GlobalInvocationID.xy) + band_origin;
  if (any(greaterThanEqual(lo, imageSize(out_diffuse_ao)))) return;
  ivec2 pixel = indirect_source_pixel(lo);
  float depth = texelFetch(gbuffer_depth, pixel, 0).r;
  Indirect ind = Indirect(vec3(0.0), vec3(0.0), 1.0, false);
  if (depth > 0.0) {
    vec3 p = world_position_at(pixel, depth);
    vec3 v = frame.camera_position.w > 0.5 ? -frame.camera_forward.xyz
                                            : normalize(frame.camera_position.xyz - p);
    vec3 n = oct_decode(texelFetch(gbuffer_normal, pixel, 0).xy);
    GpuMaterial m = materials.items[texelFetch(gbuffer_material, pixel, 0).r];
    bool want_diffuse, want_specular;
    indirect_wants(want_diffuse, want_specular);
    if (want_diffuse || want_specular) ind = gather_indirect(p, n, v, pixel_ns(pixel, m), want_diffuse, want_specular);
  }
  imageStore(out_diffuse_ao, lo, vec4(min(ind.diffuse, vec3(65504.0)), ind.ao));
  imageStore(out_specular, lo, vec4(min(ind.specular, vec3(65504.0)), 1.0));
  vct_flush_samples(1);
}
