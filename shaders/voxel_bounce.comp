#version 450 core
// Bounce pass (spec 5.3.6.10-11): every non-empty voxel face gathers the previous radiance grid
// with the diffuse cone set around its averaged normal; new radiance = direct + albedo * gather.
#include "interop.h"
#include "shading_math.h"
#include "voxel_common.glsl"

#ifdef VCT_BOUNCE_LIST
// One work group per VCT_BOUNCE_LIST_BLOCKS blocks of 4x4x4 faces that hold a surface
// (voxel_fixup.comp's list). A wall fills one layer of a block, a quarter of its faces, so an
// invocation per face of a block left three lanes of four idle; the group first gathers the
// indices of its blocks' surface faces in shared memory, then each invocation traces one of
// them (docs/performance.md "The bounce pass: surface faces compacted per work group"). The faces
// without a surface, in these blocks and the others, were zeroed by the fix-up.
layout(local_size_x = 64) in;
layout(std430, binding = VCT_SSBO_OCCUPIED) readonly buffer Occupied { uint occupied[]; };
layout(std430, binding = VCT_SSBO_OCCUPIED_ARGS) readonly buffer OccupiedArgs { uint groups_x, groups_y, groups_z, count; } list;
shared uint live_faces[64 * VCT_BOUNCE_LIST_BLOCKS];
shared uint live_count;
#ifdef VCT_BOUNCE_PER_CONE
shared vec3 cone_light[64];
#endif
#else
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;  // every face of the grid
#endif
layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D previous;
layout(binding = VCT_TEX_VOXEL_DIRECT) uniform sampler3D direct_tex;
layout(binding = VCT_TEX_VOXEL_NORMAL) uniform sampler3D normal_tex;
layout(binding = VCT_TEX_VOXEL_ALBEDO) uniform sampler3D albedo_tex;
layout(binding = VCT_IMG_MIP_DST, rgba16f) uniform writeonly image3D dst;

// A face at texel tc of the packed grid that holds a surface (direct.a > 0): where its gather
// starts, around which normal, and what it reflects.
struct BounceFace {
  vec3 p, n, albedo;
};

BounceFace bounce_face_setup(ivec3 tc) {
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
  // The same gather as the final one, from the centre of the voxel's part inside the content box
  // (one voxel off along the normal): a voxel that the box's side cuts holds its surfaces there,
  // and its own centre may lie outside the box (a cone from there sees nothing) or behind the wall.
  vec3 part_lo = max(vec3(v), voxel.content_lo.xyz), part_hi = min(vec3(v + 1), voxel.content_hi.xyz);
  vec3 centre = mix(vec3(v) + 0.5, 0.5 * (part_lo + part_hi), lessThanEqual(part_lo, part_hi));
  return BounceFace(voxel.origin_voxel.xyz + centre * voxel.origin_voxel.w, n, texelFetch(albedo_tex, tc, 0).rgb);
}

// At most VCT_BOUNCE_CONES_MAX cones (interop.h): the bounce passes gather the voxels' smooth
// light at voxel resolution, where 16 cones bought nothing over 9 for 56 % of a Final still.
int bounce_cones() { return cone_set_size(min(voxel.modes.w, VCT_BOUNCE_CONES_MAX)); }

// New radiance = direct + albedo * gather, in the grid's extinction form.
void bounce_face_store(ivec3 tc, vec4 direct, vec3 albedo, vec3 gathered) {
  // Mip 0 is in extinction form (radiance * a, a): the face's own radiance is rgb / a.
  vec3 own = direct.rgb / direct.a;
  vec3 result = own + albedo * gathered;
  if (any(isnan(result))) result = own;
  imageStore(dst, tc, vec4(min(result, vec3(65504.0)) * direct.a, direct.a));
}

void bounce_face(ivec3 tc, vec4 direct) {
  BounceFace f = bounce_face_setup(tc);
  vec3 gathered = gather_diffuse_cones(previous, true, f.p, f.n, frame.world_color.rgb, bounce_cones()).radiance;
  bounce_face_store(tc, direct, f.albedo, gathered);
}

#ifdef VCT_BOUNCE_LIST
// Texel of face `local` (0..63) of listed block `index`, or x = -1 past the grid's edge.
ivec3 listed_face(uint index, uint local) {
  uint block = occupied[index];
  uvec3 b = voxel_block_dims();
  uvec3 l = uvec3(local & 3u, (local >> 2) & 3u, local >> 4);
  ivec3 tc = ivec3(uvec3(block % b.x, (block / b.x) % b.y, block / (b.x * b.y)) * 4u + l);
  return any(greaterThanEqual(tc, ivec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z))) ? ivec3(-1) : tc;
}

void main() {
  uint first = (gl_WorkGroupID.y * 65535u + gl_WorkGroupID.x) * uint(VCT_BOUNCE_LIST_BLOCKS);
  uint local = gl_LocalInvocationIndex;
  if (local == 0u) live_count = 0u;
  barrier();
  for (uint k = 0u; k < uint(VCT_BOUNCE_LIST_BLOCKS); ++k) {
    if (first + k >= list.count) break;  // (uniform over the group)
    ivec3 tc = listed_face(first + k, local);
    if (tc.x >= 0 && texelFetch(direct_tex, tc, 0).a > 0.0) live_faces[atomicAdd(live_count, 1u)] = (k << 6) | local;
  }
  barrier();
  uint n = live_count;
#ifdef VCT_BOUNCE_PER_CONE
  // One invocation per cone (64 / cones faces at a time, their cones summed in shared memory):
  // cones times as many invocations in flight as faces (a pass of faces alone likely left the
  // GPU's cores short of work: H100 0.81 -> 0.64 ms for two passes at 128 voxels).
  uint cones = uint(bounce_cones()), per_round = 64u / cones;
  for (uint round_first = 0u; round_first < n; round_first += per_round) {  // (uniform)
    uint i = round_first + local / cones, c = local % cones;
    vec3 l = vec3(0.0);
    if (local < per_round * cones && i < n) {
      uint f = live_faces[i];
      BounceFace face = bounce_face_setup(listed_face(first + (f >> 6), f & 63u));
      l = gather_diffuse_cone(previous, true, face.p, face.n, frame.world_color.rgb, int(cones), int(c)).radiance;
    }
    cone_light[local] = l;
    barrier();
    if (local < per_round && round_first + local < n) {
      uint f = live_faces[round_first + local];
      ivec3 tc = listed_face(first + (f >> 6), f & 63u);
      vec3 gathered = vec3(0.0);
      for (uint k = 0u; k < cones; ++k) gathered += cone_light[local * cones + k];
      bounce_face_store(tc, texelFetch(direct_tex, tc, 0), texelFetch(albedo_tex, tc, 0).rgb, gathered);
    }
    barrier();
  }
#else
  for (uint i = local; i < n; i += 64u) {
    uint f = live_faces[i];
    ivec3 tc = listed_face(first + (f >> 6), f & 63u);
    bounce_face(tc, texelFetch(direct_tex, tc, 0));
  }
#endif
  vct_flush_samples(2);
}
#else
void main() {
  ivec3 tc = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(tc, ivec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z)))) return;
  vec4 direct = texelFetch(direct_tex, tc, 0);
  if (direct.a <= 0.0) {
    imageStore(dst, tc, vec4(0.0));
    return;
  }
  bounce_face(tc, direct);
  vct_flush_samples(2);
}
#endif
