#version 450 core
// Geometry pass (spec 5.3.4).
#include "interop.h"
#include "instance.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;

void main() {
  v_position = instance_position(in_position);
  v_normal = instance_normal(in_normal);
  v_uv = in_uv;
  gl_Position = frame.view_proj * vec4(v_position, 1.0);
}
