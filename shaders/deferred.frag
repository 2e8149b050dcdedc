#version 450 core
// Deferred direct lighting (spec 5.3.5, eq. 5.1-5.3): every light, its BRDF, intensity and shadow.
#include "interop.h"
#include "shading_math.h"
#include "shadows.glsl"

in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

layout(binding = VCT_TEX_GBUFFER_ALBEDO) uniform sampler2D gbuffer_albedo;
layout(binding = VCT_TEX_GBUFFER_NORMAL) uniform sampler2D gbuffer_normal;
layout(binding = VCT_TEX_GBUFFER_MATERIAL) uniform usampler2D gbuffer_material;
layout(binding = VCT_TEX_GBUFFER_DEPTH) uniform sampler2D gbuffer_depth;

vec3 light_contribution(GpuLight light, vec3 p, vec3 n, vec3 v, vec3 kd, vec3 ks, float ns, float f0) {
  bool distant = light.cone.w > 0.5;
  vec3 to_point;
  float falloff;
  if (distant) {
    to_point = light.direction_fov.xyz;
    falloff = 1.0;
  } else {
    vec3 d = p - light.position_radius.xyz;
    float dist2 = dot(d, d);
    if (!(dist2 > 1e-12)) return vec3(0.0);
    to_point = d * inversesqrt(dist2);
    falloff = 1.0 / dist2;
    // Square-frustum lights (faces of a point or area light) cover exactly their frustum.
    if (light.cone.x < -1.0) {
      vec4 c = light.view_proj * vec4(p, 1.0);
      if (c.w <= 0.0 || any(greaterThan(abs(c.xy), vec2(c.w)))) return vec3(0.0);
    }
  }
  vec3 l = -to_point;
  float n_dot_l = dot(n, l);
  if (n_dot_l <= 0.0) return vec3(0.0);
  float shape = spot_cone_falloff(to_point, light.direction_fov.xyz, light.cone.x, light.cone.y) *
                emission_profile(to_point, light.profile_axis.xyz, light.cone.z);
  if (shape <= 0.0) return vec3(0.0);
  float visibility = shadow_visibility(light, p, n, frame.counts.y, frame.shadow_params.x);
  vec3 f = phong_brdf(kd, ks, ns, f0, n, l, v);
  return f * light.intensity.rgb * (shape * falloff * visibility * n_dot_l);
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float depth = texelFetch(gbuffer_depth, pixel, 0).r;
  if (depth <= 0.0) {  // reversed Z: 0 is the far plane, nothing was drawn
    out_color = frame.world_color;
    return;
  }
  vec4 world = frame.inv_view_proj * vec4(v_ndc, depth, 1.0);
  vec3 p = world.xyz / world.w;
  vec3 v = frame.camera_position.w > 0.5 ? -frame.camera_forward.xyz
                                          : normalize(frame.camera_position.xyz - p);
  vec3 n = oct_decode(texelFetch(gbuffer_normal, pixel, 0).xy);
  vec4 albedo_spec = texelFetch(gbuffer_albedo, pixel, 0);
  uint material_index = texelFetch(gbuffer_material, pixel, 0).r;
  GpuMaterial m = materials.items[material_index];
  vec3 kd = albedo_spec.rgb;
  vec3 ks = m.ks_ns.rgb * albedo_spec.a;
  float ns = m.ks_ns.a;
  float f0 = m.emission_f0.a;

  int view = frame.counts.z;
  vec3 color;
  if (view == VCT_DEBUG_ALBEDO) {
    color = kd;
  } else if (view == VCT_DEBUG_NORMAL) {
    color = n * 0.5 + 0.5;
  } else if (view == VCT_DEBUG_DEPTH) {
    color = vec3(depth);
  } else {
    color = vec3(0.0);
    for (int i = 0; i < frame.counts.x; ++i)
      color += light_contribution(lights.items[i], p, n, v, kd, ks, ns, f0);
    color += m.emission_f0.rgb;
  }
  // No NaN or Inf leaves the renderer; clamp to the float16 range the viewport uploads.
  if (any(isnan(color))) color = vec3(0.0);
  color = clamp(color, vec3(0.0), vec3(65504.0));
  out_color = vec4(color, 1.0);
}
