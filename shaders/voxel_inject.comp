#version 450 core
// Light re-injection (issue 9): when only the lights, the world or the tracing settings changed,
// the voxel faces keep their geometry (coverage), normal, albedo, surface point and material from
// the last voxelization, and their direct light is computed again here — one invocation per face
// instead of rasterizing every triangle. Writes what the voxelization's atomics would have left
// (LDR/CHDR packed texture, or HDR sums) for a face holding one surface at its mean point; the
// fix-up, mips and bounces then run unchanged. side_radiance is the voxelization's own function.
#include "interop.h"
#include "shading_math.h"
// (light is injected with PCF at most: voxel_light.glsl)
#define VCT_SHADOW_FILTER_MAX VCT_SHADOW_PCF
#include "shadows.glsl"
#include "lighting.glsl"
#include "voxel_common.glsl"
#define VCT_NOTE_EMITTANCE_CLIP
#include "voxel_light.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = VCT_IMG_COVERAGE, r32ui) uniform readonly uimage3D coverage_img;
layout(binding = VCT_IMG_MATERIAL, r32ui) uniform readonly uimage3D material_img;
layout(binding = VCT_IMG_SURFACE, r32ui) uniform readonly uimage3D surface_img;
layout(binding = VCT_TEX_VOXEL_NORMAL) uniform sampler3D normal_tex;
layout(binding = VCT_TEX_VOXEL_ALBEDO) uniform sampler3D albedo_tex;
#ifdef VCT_INJECT_HDR
layout(std430, binding = VCT_SSBO_HDR_SUMS) writeonly buffer HdrSums { uint hdr_sums[]; };
#else
layout(binding = VCT_IMG_EMITTANCE, r32ui) uniform writeonly uimage3D emittance_img;
#endif

void store(ivec3 tc, bool surface, vec3 radiance) {
#ifdef VCT_INJECT_HDR
  uint base = uint(voxel_linear_index(tc)) * uint(VCT_HDR_WORDS);
  for (int c = 0; c < 3; ++c) {
    uvec2 f = surface ? hdr_fixed(radiance[c]) : uvec2(0u);
    hdr_sums[base + uint(2 * c)] = f.x;
    hdr_sums[base + uint(2 * c) + 1u] = f.y;
  }
  hdr_sums[base + 6u] = surface ? 1u : 0u;
#elif defined(VCT_INJECT_LDR)
  imageStore(emittance_img, tc, uvec4(surface ? pack_unorm4x8u(vec4(clamp(radiance, 0.0, 1.0) * 255.0 + 0.5, 1.0)) : 0u));
#else
  imageStore(emittance_img, tc, uvec4(surface ? pack_chdr(radiance, 1.0) : 0u));
#endif
}

void main() {
  ivec3 tc = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(tc, ivec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z)))) return;
  uint material = imageLoad(material_img, tc).r;
  if (material == 0u || imageLoad(coverage_img, tc).r == 0u) {
    store(tc, false, vec3(0.0));
    return;
  }
  int face = tc.x / voxel.dims.x;
  ivec3 v = ivec3(tc.x - face * voxel.dims.x, tc.y, tc.z);
  vec3 n = texelFetch(normal_tex, tc, 0).xyz * 2.0 - 1.0;
  float len = length(n);
  if (!(len > 1e-3)) {  // normals that cancelled out: the face's own axis
    n = vec3(0.0);
    n[face / 2] = (face & 1) == 1 ? 1.0 : -1.0;
  } else {
    n /= len;
  }
  vec3 albedo = texelFetch(albedo_tex, tc, 0).rgb;
  vec3 offset = decode_surface_point(unpack_unorm4x8u(imageLoad(surface_img, tc).r).rgb / 255.0);
  vec3 p = voxel.origin_voxel.xyz + (vec3(v) + offset) * voxel.origin_voxel.w;
  vec3 radiance = side_radiance(p, n, albedo, materials.items[material - 1u]);
  note_emittance_clip(radiance);
  store(tc, true, radiance);
}
