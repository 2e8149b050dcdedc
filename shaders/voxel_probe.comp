#version 450 core
// Probes of the voxel grid with the renderer's own tracer (tests, tools). Mode 0: one cone each
// (in: origin xyz, direction xyz + cone ratio; out: radiance rgb, opacity). Mode 1: the diffuse
// gather of the final and bounce passes (in: point xyz, normal xyz; out: radiance rgb, AO).
#include "interop.h"
#include "voxel_common.glsl"

layout(local_size_x = 64) in;
layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D grid;
layout(std430, binding = VCT_SSBO_PROBES) buffer Probes { vec4 probe_data[]; };
layout(location = 0) uniform int probe_count;
layout(location = 1) uniform float probe_max_dist;
layout(location = 2) uniform int probe_mode;     // 0: one cone per probe, 1: the diffuse gather
layout(location = 3) uniform vec3 probe_sky;     // world radiance seen by escaping cones (gather)

void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (i >= probe_count) return;
  vec4 o = probe_data[3 * i], d = probe_data[3 * i + 1];
  if (probe_mode == 1) {
    bool radiance = (voxel.modes.z & VCT_GI_RADIANCE) != 0;
    Gather g = gather_diffuse(grid, radiance, o.xyz, normalize(d.xyz), probe_sky);
    probe_data[3 * i + 2] = vec4(g.radiance, g.ao);
    return;
  }
  ConeResult r = cone_trace(grid, o.xyz, normalize(d.xyz), d.w, probe_max_dist);
  probe_data[3 * i + 2] = vec4(r.radiance, r.opacity);
}
