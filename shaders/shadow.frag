#version 450 core
// Depth only; built with VCT_SHADOW_ALPHA_TEST for the draws of alpha-tested materials (Alpha
// Clip), which are cut out as in the G-buffer (gbuffer.frag). Opaque draws keep the empty shader.
#ifdef VCT_SHADOW_ALPHA_TEST
#include "interop.h"
#include "shading_math.h"

in vec2 v_uv;
layout(binding = VCT_TEX_PARAMS) uniform sampler2D params_tex;
layout(location = 0) uniform uint material_index;

void main() {
  vec2 mesh_dx = dFdx(v_uv), mesh_dy = dFdy(v_uv);  // (see material_duv)
  GpuMaterial m = materials.items[material_index];
  float alpha = m.uv_u.w;
  if ((m.textures.w & VCT_PARAM_ALPHA) != 0)
    alpha *= textureGrad(params_tex, material_uv(m.uv_u.xyz, m.uv_v.xyz, v_uv),
                         material_duv(m.uv_u.xyz, m.uv_v.xyz, mesh_dx),
                         material_duv(m.uv_u.xyz, m.uv_v.xyz, mesh_dy)).a;
  if (alpha < m.uv_v.w || alpha <= 0.0) discard;
}
#else
in vec2 v_uv;
void main() {}
#endif
