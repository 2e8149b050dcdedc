#version 450 core
// Geometry pass (spec 5.3.4): albedo + specular intensity (RGBA8 sRGB), octahedral world normal
// (RG16_SNORM), material index (R16UI), roughness + metallic of textured materials (RG8). Depth is the hardware reversed float depth; the deferred
// pass rebuilds world positions from it.
#include "interop.h"
#include "shading_math.h"

// The variant for materials without an alpha test (GeometryPass::opaque_program_) tests depth
// before shading: without it the discard below keeps the driver from testing early, so every
// fragment that fails the depth test was shaded and written first (docs/performance.md, "the
// G-buffer pass"). Alpha-tested materials keep the late test: their discarded fragments write no
// depth.
#ifdef VCT_GBUFFER_EARLY_DEPTH
layout(early_fragment_tests) in;
#endif

in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out vec2 out_normal;
layout(location = 2) out uint out_material;
layout(location = 3) out vec2 out_params;

layout(binding = VCT_TEX_BASE_COLOR) uniform sampler2D base_color_tex;
layout(binding = VCT_TEX_SPECULAR) uniform sampler2D specular_tex;
layout(binding = VCT_TEX_NORMAL_MAP) uniform sampler2D normal_map_tex;
layout(binding = VCT_TEX_PARAMS) uniform sampler2D params_tex;
layout(location = 0) uniform uint material_index;

// Tangent frame from screen-space derivatives (Schüler 2013, "Followup: Normal Mapping Without
// Precomputed Tangents"): no tangent attribute needed.
mat3 cotangent_frame(vec3 n, vec3 dp1, vec3 dp2, vec2 duv1, vec2 duv2) {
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
  // derivatives first, in uniform control flow, of the interpolated inputs only
  vec3 dpdx = dFdx(v_position), dpdy = dFdy(v_position);
  vec2 mesh_dx = dFdx(v_uv), mesh_dy = dFdy(v_uv);
  GpuMaterial m = materials.items[material_index];
  vec2 uv = material_uv(m.uv_u.xyz, m.uv_v.xyz, v_uv);
  vec2 uv_dx = material_duv(m.uv_u.xyz, m.uv_v.xyz, mesh_dx);
  vec2 uv_dy = material_duv(m.uv_u.xyz, m.uv_v.xyz, mesh_dy);
  // Textured roughness/metallic/alpha (docs/mapping.md "Textured inputs"). Alpha test: Blender's
  // Alpha Clip (and the approximation of Blend/Hashed/Dithered at 0.5).
  vec4 params = vec4(0.0, 0.0, 0.0, 1.0);
  if (m.textures.w != 0) params = textureGrad(params_tex, uv, uv_dx, uv_dy);
  if (m.uv_v.w >= 0.0) {
    float alpha = m.uv_u.w * ((m.textures.w & VCT_PARAM_ALPHA) != 0 ? params.a : 1.0);
    if (alpha < m.uv_v.w || alpha <= 0.0) discard;
  }
  // With a metallic texture, kd is the base colour: the deferred pass mixes it per pixel.
  vec3 albedo = m.kd.rgb;
  float spec_scale = 1.0;
  if (m.textures.x != 0) albedo *= textureGrad(base_color_tex, uv, uv_dx, uv_dy).rgb;
  if (m.textures.y != 0) spec_scale = textureGrad(specular_tex, uv, uv_dx, uv_dy).r;

  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;  // Blender surfaces are double-sided
  if (m.textures.z != 0 && frame.counts.w != 0) {
    vec3 t = textureGrad(normal_map_tex, uv, uv_dx, uv_dy).xyz * 2.0 - 1.0;
    t.xy *= m.normal_strength.x;
    mat3 tbn = cotangent_frame(n, dpdx, dpdy, uv_dx, uv_dy);
    vec3 perturbed = tbn * t;
    if (dot(perturbed, perturbed) > 1e-12) n = normalize(perturbed);
  }
  if (any(isnan(n))) n = vec3(0.0, 0.0, 1.0);
  out_albedo = vec4(clamp(albedo, 0.0, 1.0), clamp(spec_scale, 0.0, 1.0));
  out_normal = oct_encode(n);
  out_material = material_index;
  out_params = clamp(params.rg, 0.0, 1.0);
}
