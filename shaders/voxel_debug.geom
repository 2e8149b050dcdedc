#version 450 core
// One quad per non-empty face of the voxel, read here so that empty voxels make no geometry.
#include "interop.h"

layout(points) in;
layout(triangle_strip, max_vertices = 24) out;

flat in ivec3 vs_voxel[];
out vec3 gs_color;

layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D grid;       // radiance or opacity
layout(binding = VCT_TEX_VOXEL_NORMAL) uniform sampler3D normal_grid;
layout(location = 0) uniform int shown;  // 0 opacity, 1 emittance, 2 normal

void main() {
  int mip = int(voxel.trace2.w);
  ivec3 d = max(voxel.dims.xyz >> mip, ivec3(1));
  float size = voxel.origin_voxel.w * float(1 << mip);
  vec3 centre = voxel.origin_voxel.xyz + (vec3(vs_voxel[0]) + 0.5) * size;
  for (int face = 0; face < 6; ++face) {
    ivec3 tc = ivec3(vs_voxel[0].x + face * d.x, vs_voxel[0].y, vs_voxel[0].z);
    vec4 value = texelFetch(grid, tc, mip);
    if (value.a <= 0.0) continue;
    int axis = face / 2;
    float sgn = (face & 1) == 1 ? 1.0 : -1.0;
    vec3 n = vec3(0.0);
    n[axis] = sgn;
    vec3 color;
    if (shown == 0) {
      color = vec3(1.0 - exp(-VCT_SIGMA_MAX * value.a)) * (0.55 + 0.45 * abs(dot(n, normalize(vec3(0.3, 0.5, 0.8)))));
    } else if (shown == 1) {
      color = value.rgb / max(value.a, 1e-6);
    } else {
      // averaged normals exist at mip 0 only; coarser mips show the face's axis
      color = mip == 0 ? texelFetch(normal_grid, tc, 0).rgb : n * 0.5 + 0.5;
    }
    vec3 u = vec3(0.0), w = vec3(0.0);
    u[(axis + 1) % 3] = 0.5 * size;
    w[(axis + 2) % 3] = 0.5 * size;
    vec3 c = centre + n * (0.5 * size);
    vec3 corners[4] = vec3[](c - u - w, c + u - w, c - u + w, c + u + w);
    for (int i = 0; i < 4; ++i) {
      gs_color = color;
      gl_Position = frame.view_proj * vec4(corners[i], 1.0);
      EmitVertex();
    }
    EndPrimitive();
  }
}
