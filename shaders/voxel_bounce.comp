#version 450 core
// Bounce pass (spec 5.3.6.10-11): every non-empty voxel face gathers the previous radiance grid
// with the diffuse cone set around its averaged normal; new radiance = direct + albedo * gather.
#include "interop.h"
#include "shading_math.h"
#include "voxel_common.glsl"

#ifdef VCT_BOUNCE_LIST
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
// one work group per block of 4x4x4 faces that holds a surface (voxel_fixup.comp's list); the
// faces without a surface, in these blocks and the others, were zeroed by the fix-up
layout(std430, binding = VCT_SSBO_OCCUPIED) readonly buffer Occupied { uint occupied[]; };
layout(std430, binding = VCT_SSBO_OCCUPIED_ARGS) readonly buffer OccupiedArgs { uint groups_x, groups_y, groups_z, count; } list;
#else
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;  // every face of the grid
#endif
layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D previous;
layout(binding = VCT_TEX_VOXEL_DIRECT) uniform sampler3D direct_tex;
layout(binding = VCT_TEX_VOXEL_NORMAL) uniform sampler3D normal_tex;
layout(binding = VCT_TEX_VOXEL_ALBEDO) uniform sampler3D albedo_tex;
layout(binding = VCT_IMG_MIP_DST, rgba16f) uniform writeonly image3D dst;

void main() {
#ifdef VCT_BOUNCE_LIST
  uint index = gl_WorkGroupID.y * 65535u + gl_WorkGroupID.x;
  if (index >= list.count) return;
  uint block = occupied[index];
  uvec3 b = voxel_block_dims();
  ivec3 tc = ivec3(uvec3(block % b.x, (block / b.x) % b.y, block / (b.x * b.y)) * 4u + gl_LocalInvocationID);
  if (any(greaterThanEqual(tc, ivec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z)))) return;
  vec4 direct = texelFetch(direct_tex, tc, 0);
  if (direct.a <= 0.0) return;  // (zeroed by the fix-up)
#else
  ivec3 tc = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(tc, ivec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z)))) return;
  vec4 direct = texelFetch(direct_tex, tc, 0);
  if (direct.a <= 0.0) {
    imageStore(dst, tc, vec4(0.0));
    return;
  }
#endif
  int face = tc.x / voxel.dims.x;
  ivec3 v = ivec3(tc.x - face * voxel.dims.x, tc.y, tc.z);
  vec3 n = texelFetch(normal_tex, tc, 0).xyz * 2.0 - 1.0;
  float len = length(n);
  if (!(len > 1e-3)) {  // no usable averaged normal: the face's own axis
    n = vec3(0.0);
    n[face / 2] = (face & 1) == 1 ? 1.0 : -1.0;
  } else {
    n /= len;
  }
  vec3 albedo = texelFetch(albedo_tex, tc, 0).rgb;
  // The same gather as the final one, from the centre of the voxel's part inside the content box
  // (one voxel off along the normal): a voxel that the box's side cuts holds its surfaces there,
  // and its own centre may lie outside the box (a cone from there sees nothing) or behind the wall.
  vec3 part_lo = max(vec3(v), voxel.content_lo.xyz), part_hi = min(vec3(v + 1), voxel.content_hi.xyz);
  vec3 centre = mix(vec3(v) + 0.5, 0.5 * (part_lo + part_hi), lessThanEqual(part_lo, part_hi));
  vec3 p = voxel.origin_voxel.xyz + centre * voxel.origin_voxel.w;
  // At most VCT_BOUNCE_CONES_MAX cones (interop.h): the bounce passes gather the voxels' smooth
  // light at voxel resolution, where 16 cones bought nothing over 9 for 56 % of a Final still.
  vec3 gathered = gather_diffuse_cones(previous, true, p, n, frame.world_color.rgb,
                                       min(voxel.modes.w, VCT_BOUNCE_CONES_MAX)).radiance;
  // Mip 0 is in extinction form (radiance * a, a): the face's own radiance is rgb / a.
  vec3 own = direct.rgb / direct.a;
  vec3 result = own + albedo * gathered;
  if (any(isnan(result))) result = own;
  imageStore(dst, tc, vec4(min(result, vec3(65504.0)) * direct.a, direct.a));
  vct_flush_samples(2);
}
