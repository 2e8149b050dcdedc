// Shadow-map visibility (spec 5.3.3): hardware PCF and PCSS (Fernando 2005) with 16 Poisson blocker
// taps and 16 Poisson filter taps, rotated per fragment by interleaved gradient noise (Listing 3).
// Shadow maps hold reversed depth: larger is closer to the light.
//
// VCT_SHADOW_FILTER_MAX (a define; PCSS if unset) is the most a program may filter: the code of
// the filters above it is left out. The filter itself stays a uniform (frame.counts.y), capped by
// it. On llvmpipe a branch is not skipped when no invocation takes it: every invocation runs
// both sides under a mask, so a PCSS path that a PCF render never takes cost it all of PCSS's 32
// taps per light and pixel (the atrium at 1280 x 720 with shadows off: 2.6 s of deferred pass
// with the PCSS code in the program, 1.4 s without; docs/performance.md).
#ifndef VCT_SHADOW_FILTER_MAX
#define VCT_SHADOW_FILTER_MAX VCT_SHADOW_PCSS
#endif

layout(binding = VCT_TEX_SHADOW_COMPARE) uniform sampler2DArrayShadow shadow_compare;
layout(binding = VCT_TEX_SHADOW_DEPTH) uniform sampler2DArray shadow_depth;

const vec2 POISSON16[16] = vec2[](
  vec2(-0.94201624, -0.39906216), vec2(0.94558609, -0.76890725),
  vec2(-0.09418410, -0.92938870), vec2(0.34495938, 0.29387760),
  vec2(-0.91588581, 0.45771432), vec2(-0.81544232, -0.87912464),
  vec2(-0.38277543, 0.27676845), vec2(0.97484398, 0.75648379),
  vec2(0.44323325, -0.97511554), vec2(0.53742981, -0.47373420),
  vec2(-0.26496911, -0.41893023), vec2(0.79197514, 0.19090188),
  vec2(-0.24188840, 0.99706507), vec2(-0.81409955, 0.91437590),
  vec2(0.19984126, 0.78641367), vec2(0.14383161, -0.14100790));

mat2 random_rotation(vec3 world_position) {
  float angle = interleaved_gradient_noise3(world_position) * 2.0 * VCT_PI;
  float s = sin(angle), c = cos(angle);
  return mat2(c, s, -s, c);
}

// Distance from the light along its axis for a stored depth (perspective) or the ortho depth.
float shadow_depth_to_distance(GpuLight light, float depth) {
  if (light.cone.w > 0.5) return (1.0 - depth) * (light.clip.y - light.clip.x) + light.clip.x;
  return reversed_depth_to_distance(depth, light.clip.x, light.clip.y);
}

float pcf_tap(float layer, vec2 uv, float depth) {
  return texture(shadow_compare, vec4(uv, layer, depth));
}

// Projects a world position into the light's shadow map: xy = uv, z = reversed depth.
vec3 shadow_coords(GpuLight light, vec3 q) {
  vec4 c = light.view_proj * vec4(q, 1.0);
  vec3 ndc = c.xyz / max(c.w, 1e-30);
  return vec3(ndc.xy * 0.5 + 0.5, ndc.z);
}

// PCSS taps are placed on the receiver's tangent plane and re-projected, so every tap compares
// against the receiver's own depth at that spot: a slanted receiver never shadows itself however
// wide the kernel grows (a world-space form of receiver-plane depth bias).
float shadow_visibility(GpuLight light, vec3 world_position, vec3 normal, int filter_mode,
                        float size_scale) {
#if VCT_SHADOW_FILTER_MAX == VCT_SHADOW_NONE
  return 1.0;
#else
  filter_mode = min(filter_mode, VCT_SHADOW_FILTER_MAX);
  if (light.intensity.w < 0.5 || filter_mode == VCT_SHADOW_NONE) return 1.0;
  vec4 clip = light.view_proj * vec4(world_position, 1.0);
  if (clip.w <= 0.0) return 1.0;
  vec3 ndc = clip.xyz / clip.w;
  vec2 uv = ndc.xy * 0.5 + 0.5;
  float depth = ndc.z;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || depth > 1.0 || depth < 0.0)
    return 1.0;  // outside the shadow frustum: the light's cone/frustum mask decides
  float layer = light.shadow.x;
#if VCT_SHADOW_FILTER_MAX == VCT_SHADOW_PCF
  return pcf_tap(layer, uv, depth);
#else
  if (filter_mode == VCT_SHADOW_PCF) return pcf_tap(layer, uv, depth);

  // PCSS. Kernel sizes in shadow-map UV (0..1 across the frustum).
  bool distant = light.cone.w > 0.5;
  float radius = light.position_radius.w * size_scale;
  float texel = light.shadow.w;
  float receiver = shadow_depth_to_distance(light, depth);
  float frustum_half = light.direction_fov.w;  // tan(fov/2), or the ortho half extent
  // Metres per UV unit across the frustum at the receiver's distance.
  float metres_per_uv = distant ? 2.0 * frustum_half : 2.0 * receiver * frustum_half;
  float search_uv;
  if (distant) {
    // radius is tan(angular radius): blockers up to the near end of the depth range count.
    search_uv = radius * (receiver - light.clip.x) / metres_per_uv;
  } else {
    float t_search = max(light.clip.x, 0.1 * receiver);
    search_uv = radius * (receiver - t_search) / (receiver * 2.0 * t_search * frustum_half);
  }
  search_uv = clamp(search_uv, texel, 0.1);
  vec3 tangent = normalize(abs(normal.z) < 0.999 ? cross(normal, vec3(0.0, 0.0, 1.0))
                                                  : cross(normal, vec3(1.0, 0.0, 0.0)));
  vec3 bitangent = cross(normal, tangent);
  mat2 rot = random_rotation(world_position);
  // (Each tap is projected with the whole matrix. Projecting the tangent and bitangent once and
  // adding them in clip space, which is the same sum, made the deferred pass 2.94 -> 4.16 ms on
  // an H200 at the thesis' settings, though 6 % faster on llvmpipe: docs/performance.md.)

  float blocker_sum = 0.0;
  float blockers = 0.0;
  for (int i = 0; i < VCT_PCSS_BLOCKER_TAPS; ++i) {
    vec2 o = rot * POISSON16[i] * (search_uv * metres_per_uv);
    vec3 tap = shadow_coords(light, world_position + tangent * o.x + bitangent * o.y);
    float d = texture(shadow_depth, vec3(tap.xy, layer)).r;
    if (d > tap.z) {  // reversed depth: closer to the light than the receiver
      blocker_sum += shadow_depth_to_distance(light, d);
      blockers += 1.0;
    }
  }
  if (blockers == 0.0) return 1.0;
  float blocker = max(blocker_sum / blockers, 1e-6);
  // Penumbra (Fernando 2005): light size scaled by (receiver - blocker) / blocker.
  float penumbra_uv = distant ? radius * max(receiver - blocker, 0.0) / metres_per_uv
                              : radius * max(receiver - blocker, 0.0) / blocker / metres_per_uv;
  float filter_uv = clamp(penumbra_uv, texel, 0.1);
  float sum = 0.0;
  for (int i = 0; i < VCT_PCSS_FILTER_TAPS; ++i) {
    vec2 o = rot * POISSON16[i] * (filter_uv * metres_per_uv);
    vec3 tap = shadow_coords(light, world_position + tangent * o.x + bitangent * o.y);
    sum += pcf_tap(layer, tap.xy, tap.z);
  }
  return sum / float(VCT_PCSS_FILTER_TAPS);
#endif
#endif
}
