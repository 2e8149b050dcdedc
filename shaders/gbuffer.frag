#version 450 core
// Geometry pass (spec 5.3.4): albedo + specular intensity (RGBA8 sRGB), octahedral world normal
// (RG16_SNORM), material index (R16UI). Depth is the hardware reversed float depth; the deferred
// pass rebuilds world positions from it.
#include "interop.h"
#include "shading_math.h"

in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out vec2 out_normal;
layout(location = 2) out uint out_material;

layout(binding = VCT_TEX_BASE_COLOR) uniform sampler2D base_color_tex;
layout(binding = VCT_TEX_SPECULAR) uniform sampler2D specular_tex;
layout(binding = VCT_TEX_NORMAL_MAP) uniform sampler2D normal_map_tex;
layout(location = 0) uniform uint material_index;

// Tangent frame from screen-space derivatives (Schüler 2013, "Followup: Normal Mapping Without
// Precomputed Tangents"): no tangent attribute needed.
mat3 cotangent_frame(vec3 n, vec3 p, vec2 uv) {
  vec3 dp1 = dFdx(p);
  vec3 dp2 = dFdy(p);
  vec2 duv1 = dFdx(uv);
  vec2 duv2 = dFdy(uv);
  vec3 dp2perp = cross(dp2, n);
  vec3 dp1perp = cross(n, dp1);
  vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 b = dp2perp * duv1.y + dp1perp * duv2.y;
  float len2 = max(dot(t, t), dot(b, b));
  if (!(len2 > 1e-30)) return mat3(vec3(0.0), vec3(0.0), n);  // degenerate UVs: no perturbation
  float inv = inversesqrt(len2);
  return mat3(t * inv, b * inv, n);
}

void main() {
  GpuMaterial m = materials.items[material_index];
  vec3 albedo = m.kd.rgb;
  float spec_scale = 1.0;
  if (m.textures.x != 0) albedo *= texture(base_color_tex, v_uv).rgb;
  if (m.textures.y != 0) spec_scale = texture(specular_tex, v_uv).r;

  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;  // Blender surfaces are double-sided
  if (m.textures.z != 0 && frame.counts.w != 0) {
    vec3 t = texture(normal_map_tex, v_uv).xyz * 2.0 - 1.0;
    t.xy *= m.normal_strength.x;
    mat3 tbn = cotangent_frame(n, v_position, v_uv);
    vec3 perturbed = tbn * t;
    if (dot(perturbed, perturbed) > 1e-12) n = normalize(perturbed);
  }
  if (any(isnan(n))) n = vec3(0.0, 0.0, 1.0);
  out_albedo = vec4(clamp(albedo, 0.0, 1.0), clamp(spec_scale, 0.0, 1.0));
  out_normal = oct_encode(n);
  out_material = material_index;
}
