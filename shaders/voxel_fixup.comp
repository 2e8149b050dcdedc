#version 450 core
// Emittance fix-up after voxelization (spec Figure 5.17): turns what the atomics left into the
// traced radiance texture (rgb emittance, a opacity) and, for bounces, a copy of the direct light.
//   LDR:  expands the RGBA8 moving average (Listing 7, counter in alpha) into RGBA16F; the
//         counter becomes opacity ("emittance opacity fix").
//   CHDR: expands the shared-scale moving average (voxel_light.glsl) into RGBA16F.
//   HDR:  divides the 64-bit fixed-point sums by the fragment count into RGBA16F.
#include "interop.h"
#include "voxel_common.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = VCT_IMG_COVERAGE, r32ui) uniform readonly uimage3D coverage_img;
#ifdef VCT_FIXUP_OPACITY
layout(binding = VCT_IMG_MIP_DST, r16f) uniform writeonly image3D opacity_img;
#else
layout(binding = VCT_IMG_EMITTANCE, r32ui) uniform uimage3D packed_img;
layout(binding = VCT_IMG_MIP_DST, rgba16f) uniform writeonly image3D radiance_img;
#endif
#ifdef VCT_FIXUP_HDR
layout(std430, binding = VCT_SSBO_HDR_SUMS) readonly buffer HdrSums { uint hdr_sums[]; };
#endif
#ifndef VCT_FIXUP_OPACITY
layout(binding = VCT_IMG_DIRECT, rgba16f) uniform writeonly image3D direct_img;
#endif
#ifdef VCT_FIXUP_LIST
// the blocks that hold a surface, for the bounce pass (VoxelGrids::occupied): the list, then one
// flag per block (cleared before this pass) so that each block is listed once
layout(std430, binding = VCT_SSBO_OCCUPIED) buffer Occupied { uint occupied[]; };
layout(std430, binding = VCT_SSBO_OCCUPIED_ARGS) buffer OccupiedArgs { uint groups_x, groups_y, groups_z, count; } list;
// The other radiance grid, which the bounce passes write only where a surface is: its faces
// without one are zeroed here, once per voxelization, instead of clearing it before every
// bounce pass (glClearTexImage of its mip 0 cost 0.9 ms a pass on an H200).
layout(binding = VCT_IMG_BOUNCE_TARGET, rgba16f) uniform writeonly image3D bounce_target_img;
#endif

void main() {
  ivec3 tc = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(tc, ivec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z)))) return;
  // Opacity from the summed coverage of the surfaces in the face, in extinction form.
  float coverage = min(float(imageLoad(coverage_img, tc).r) / VCT_COVERAGE_ONE, 1.0);
  // A voxel that the content box's side cuts holds surfaces only over the part inside: coverage
  // is of that part (a wall ending at the box's side covers it whole), else the box's edges
  // would be partly open at every mip (docs/gi.md "Content box").
  // Only where the box is closed there (a surface on its side: a wall of a closed room, not the
  // open top of a card), else rays do pass the cut part.
  {
    int face = tc.x / voxel.dims.x;
    ivec3 v = ivec3(tc.x - face * voxel.dims.x, tc.y, tc.z);
    vec3 o = voxel_content_overlap(v);
    float share = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (a == face / 2 || o[a] >= 1.0 || o[a] <= 0.0) continue;
      bool low = voxel.content_lo[a] > float(v[a]);
      float closing = float(imageLoad(coverage_img, voxel_texel(v, voxel_closing_face(a, low))).r) / VCT_COVERAGE_ONE;
      vec3 across = o;
      across[a] = 1.0;  // the closing face's own cross-section share
      closing = min(closing / max(across.x * across.y * across.z, 1e-6), 1.0);
      share *= mix(1.0, o[a], closing);
    }
    coverage = min(coverage / share, 1.0);
  }
  vec4 value;  // (radiance, 1) where a surface was voxelized, else 0
#if defined(VCT_FIXUP_OPACITY)
  imageStore(opacity_img, tc, vec4(voxel_to_extinction(vec4(0.0, 0.0, 0.0, coverage)).a));
  return;
#elif defined(VCT_FIXUP_LDR)
  uint p = imageLoad(packed_img, tc).r;
  value = (p >> 24u) > 0u ? vec4(vec3(uvec3(p, p >> 8u, p >> 16u) & 0xFFu) / 255.0, 1.0) : vec4(0.0);
#elif defined(VCT_FIXUP_CHDR)
  vec4 c = unpack_chdr(imageLoad(packed_img, tc).r);
  value = c.a > 0.0 ? vec4(c.rgb, 1.0) : vec4(0.0);
#else
  uint base = uint(voxel_linear_index(tc)) * uint(VCT_HDR_WORDS);
  uint count = hdr_sums[base + 6u];
  value = vec4(0.0);
  if (count > 0u) {
    vec3 sum;
    for (int c = 0; c < 3; ++c)
      sum[c] = float(hdr_sums[base + uint(2 * c) + 1u]) * 4294967296.0 + float(hdr_sums[base + uint(2 * c)]);
    value = vec4(min(sum / (voxel.trace2.z * float(count)), vec3(65504.0)), 1.0);
  }
#endif
#ifndef VCT_FIXUP_OPACITY
  // (radiance, 1) -> extinction form with the face's coverage: (radiance * a, a)
  value = value.a > 0.0 && coverage > 0.0 ? voxel_to_extinction(vec4(value.rgb * coverage, coverage)) : vec4(0.0);
  imageStore(radiance_img, tc, value);
  if ((voxel.modes.z & VCT_GI_NORMALS) != 0) imageStore(direct_img, tc, value);
#ifdef VCT_FIXUP_LIST
  if (value.a <= 0.0) imageStore(bounce_target_img, tc, vec4(0.0));
  if (value.a > 0.0) {
    uvec3 b = voxel_block_dims();
    uint block = (gl_WorkGroupID.z * b.y + gl_WorkGroupID.y) * b.x + gl_WorkGroupID.x;
    if (atomicExchange(occupied[voxel_block_count() + block], 1u) == 0u) {
      uint i = atomicAdd(list.count, 1u);
      occupied[i] = block;
      // (groups_x at most 65535, the least GL guarantees: the rest in y)
      // (one bounce work group per VCT_BOUNCE_LIST_BLOCKS listed blocks)
      uint group = i / uint(VCT_BOUNCE_LIST_BLOCKS);
      atomicMax(list.groups_x, min(group + 1u, 65535u));
      atomicMax(list.groups_y, group / 65535u + 1u);
    }
  }
#endif
#endif
}
