#version 450 core
// Voxelization (spec 5.3.6.2): positions go to grid space (voxel units); the geometry shader picks
// the dominant axis.
#include "interop.h"
#include "instance.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

out vec3 vs_grid;
out vec3 vs_normal;
out vec2 vs_uv;

void main() {
  vs_grid = (instance_position(in_position) - voxel.origin_voxel.xyz) / voxel.origin_voxel.w;
  vs_normal = instance_normal(in_normal);
  vs_uv = in_uv;
  gl_Position = vec4(vs_grid, 1.0);
}
