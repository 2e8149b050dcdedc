#version 450 core
// The final gather's near field (docs/gi.md "Near field"), for every pixel before the shading
// pass reads it: rgb the light of the share of the hemisphere that a surface within a voxel
// blocks, a the visibility. A pass of its own: inside the shading pass, which keeps the cone
// tracer's registers live, it cost an H100 1.8 ms at 1080p.
#include "deferred_shading.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 1, rgba16f) uniform writeonly image2D out_near;
layout(location = 0) uniform ivec2 band_origin;  // the image runs in bands of rows

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + band_origin;
  if (any(greaterThanEqual(pixel, imageSize(out_near)))) return;
  float depth = texelFetch(gbuffer_depth, pixel, 0).r;
  NearField near = NearField(1.0, vec3(0.0));
  if (depth > 0.0) {
    vec3 p = world_position_at(pixel, depth);
    vec3 v = frame.camera_position.w > 0.5 ? -frame.camera_forward.xyz
                                            : normalize(frame.camera_position.xyz - p);
    vec3 n = oct_decode(texelFetch(gbuffer_normal, pixel, 0).xy);
    near = near_field(pixel, p, n, v, depth, (voxel.modes.z & VCT_GI_RADIANCE) != 0);
  }
  if (!(near.visibility >= 0.0)) near = NearField(1.0, vec3(0.0));  // (NaN)
  imageStore(out_near, pixel, vec4(clamp(near.radiance, vec3(0.0), vec3(65504.0)), clamp(near.visibility, 0.0, 1.0)));
}
