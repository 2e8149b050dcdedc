// What voxelization stores as a voxel face's emittance, shared by the voxelization (per fragment)
// and the light re-injection (per voxel face, voxel_inject.comp) so that both compute the same
// radiance from the same inputs: the direct diffuse light with PCF visibility plus emission
// (spec 5.3.6.4, 8.1.4), and the packed formats it is stored in.
// Needs interop.h, shadows.glsl and lighting.glsl.

uint pack_unorm4x8u(vec4 v) {
  uvec4 b = uvec4(v);
  return (b.w << 24u) | (b.z << 16u) | (b.y << 8u) | b.x;
}
vec4 unpack_unorm4x8u(uint v) {
  return vec4(uvec4(v, v >> 8u, v >> 16u, v >> 24u) & 0xFFu);
}

// HDR: a value as the (low, high) words of its 64-bit fixed-point form (scale voxel.trace2.z).
uvec2 hdr_fixed(float value) {
  float x = max(value, 0.0) * voxel.trace2.z;
  float hi_f = floor(x / 4294967296.0);
  return uvec2(uint(clamp(x - hi_f * 4294967296.0, 0.0, 4294967295.0)), uint(hi_f));
}

// The mean surface point of a voxel face, stored in RGBA8 as (p - voxel corner) / voxel mapped
// from [-1, 2] (a fragment's point may lie in the neighbouring voxel of its depth range).
vec3 encode_surface_point(vec3 offset_in_voxel) { return clamp((offset_in_voxel + 1.0) / 3.0, 0.0, 1.0); }
vec3 decode_surface_point(vec3 stored) { return stored * 3.0 - 1.0; }

// Diffuse emittance of one side of the surface at p with normal n: direct light with PCF
// visibility, plus emission. (On the voxelization's LOD mesh p may lie up to the LOD's error
// bound behind the real surface, whose shadow maps these are. Looking the light up that far above
// it was measured and dropped: it lit what the real surface shadows, docs/gi.md.)
#ifdef VCT_NOTE_EMITTANCE_CLIP
// The brightest radiance given to a voxel face beyond what the emittance format stores (LDR 1,
// CHDR 127; HDR's range is the image's), for the renderer's warning: the add-on's estimate at a
// typical receiver misses a light that almost touches a wall.
layout(std430, binding = VCT_SSBO_EMITTANCE_CLIP) coherent buffer EmittanceClip { uint emittance_clip_bits; };
void note_emittance_clip(vec3 radiance) {
  int mode = voxel.modes.x;
  if (mode == VCT_EMITTANCE_HDR) return;  // (side_radiance's 65504 is the image's own limit)
  float limit = mode == VCT_EMITTANCE_LDR ? VCT_LDR_MAX : VCT_CHDR_MAX;
  float peak = max(radiance.r, max(radiance.g, radiance.b));
  if (peak > limit) atomicMax(emittance_clip_bits, floatBitsToUint(peak));  // (positive floats order as their bits)
}
#endif

vec3 side_radiance(vec3 p, vec3 n, vec3 albedo, GpuMaterial m) {
  vec3 e = vec3(0.0);
  for (int i = 0; i < frame.counts.x; ++i) {
    vec3 l;
    e += incident_light(lights.items[i], p, n, min(frame.counts.y, VCT_SHADOW_PCF), 1.0, l);
  }
  vec3 radiance = albedo / VCT_PI * e + m.emission_f0.rgb;
  if (any(isnan(radiance))) radiance = vec3(0.0);
  return clamp(radiance, vec3(0.0), vec3(65504.0));
}
