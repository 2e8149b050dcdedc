#version 450 core
// Shadow pass (spec 5.3.3): depth of the scene from one spotlight. The bias is applied here, at
// write time: a constant part along the light ray plus a normal offset along the vertex normal
// (vertex, not face, normals keep the offset surface closed). Both are measured in shadow-map
// texels at the vertex's distance, so they hold at any scene scale.
#include "interop.h"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
out float gl_ClipDistance[1];

void main() {
  vec3 p = in_position;
  bool distant = shadow_pass.position_distant.w > 0.5;
  vec3 forward = shadow_pass.direction_texel.xyz;
  vec3 to_light = distant ? -forward : normalize(shadow_pass.position_distant.xyz - p);
  float axial = distant ? 1.0 : max(dot(p - shadow_pass.position_distant.xyz, forward), 0.0);
  float texel = shadow_pass.direction_texel.w * axial;
  vec3 n = normalize(in_normal);
  float cos_nl = dot(n, to_light);
  if (cos_nl < 0.0) {  // double-sided surfaces: offset away from the light either way
    n = -n;
    cos_nl = -cos_nl;
  }
  float sin_nl = sqrt(max(1.0 - cos_nl * cos_nl, 0.0));
  p -= n * (shadow_pass.bias.y * texel * sin_nl);
  p -= to_light * (shadow_pass.bias.x * texel);
  gl_ClipDistance[0] = dot(in_position, shadow_pass.clip_plane.xyz) + shadow_pass.clip_plane.w;
  gl_Position = shadow_pass.view_proj * vec4(p, 1.0);
}
