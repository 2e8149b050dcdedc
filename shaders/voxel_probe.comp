#version 450 core
// Traces given cones with the same tracer as the deferred pass (for tests against a CPU
// reference): in: origin xyz + unused, direction xyz + cone ratio; out: radiance rgb, opacity.
#include "interop.h"
#include "voxel_common.glsl"

layout(local_size_x = 64) in;
layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D grid;
layout(std430, binding = VCT_SSBO_PROBES) buffer Probes { vec4 probe_data[]; };
layout(location = 0) uniform int probe_count;
layout(location = 1) uniform float probe_max_dist;

void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (i >= probe_count) return;
  vec4 o = probe_data[3 * i], d = probe_data[3 * i + 1];
  ConeResult r = cone_trace(grid, o.xyz, normalize(d.xyz), d.w, probe_max_dist);
  probe_data[3 * i + 2] = vec4(r.radiance, r.opacity);
}
