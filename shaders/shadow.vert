#version 450 core
// Shadow pass (spec 5.3.3): depth of the scene from one spotlight. The bias is applied here, at
// write time, as a push of each vertex away from the light along its own light ray: a constant
// part plus a slope-scaled part (tan of the angle between the vertex normal and the light, capped
// at SHADOW_SLOPE_MAX), both in shadow-map texels at the vertex's distance, so they hold at any
// scene scale. Moving a vertex along its light ray leaves its projection in the map unchanged, so
// a closed caster stays closed whatever its normals: the spec's normal offset moved the faces of a
// flat-shaded box apart at its edges (split normals) and let a point light inside the box leak
// along the edges onto the floor outside (issue 10 item 10, tests/module/test_shadow_leaks.py).
#include "interop.h"
#include "instance.glsl"

// tan 86.4 deg: a plane lit at up to 85 deg (12 m away from a light 1 m above it) stays acne-free;
// the cap bounds how far a caster seen edge-on is pushed (peter panning: 17 texels at most)
const float SHADOW_SLOPE_MAX = 16.0;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
out float gl_ClipDistance[1];
out vec2 v_uv;

void main() {
  vec3 p = instance_position(in_position);
  const vec3 world = p;
  v_uv = in_uv;
  bool distant = shadow_pass.position_distant.w > 0.5;
  vec3 forward = shadow_pass.direction_texel.xyz;
  vec3 to_light = distant ? -forward : normalize(shadow_pass.position_distant.xyz - p);
  float axial = distant ? 1.0 : max(dot(p - shadow_pass.position_distant.xyz, forward), 0.0);
  float texel = shadow_pass.direction_texel.w * axial;
  vec3 n = instance_normal(in_normal);
  float cos_nl = dot(n, to_light);
  if (cos_nl < 0.0) {  // double-sided surfaces: offset away from the light either way
    n = -n;
    cos_nl = -cos_nl;
  }
  float sin_nl = sqrt(max(1.0 - cos_nl * cos_nl, 0.0));
  float slope = min(sin_nl / max(cos_nl, 1e-4), SHADOW_SLOPE_MAX);
  p -= to_light * (texel * (shadow_pass.bias.x + shadow_pass.bias.y * slope));
  gl_ClipDistance[0] = dot(world, shadow_pass.clip_plane.xyz) + shadow_pass.clip_plane.w;
  gl_Position = shadow_pass.view_proj * vec4(p, 1.0);
}
