#version 450 core
// Directional pre-integration of one mip level (spec 5.3.6.7, eq. 5.5-5.6): for each face, the
// 2x2x2 children are composited front to back in pairs along the direction the face is seen
// from, and the four pairs averaged. Compositing is done on coverage; the grids store extinction
// (VCT_SIGMA_MAX in interop.h), so each child is converted on the way in and the result on the
// way out.
#include "interop.h"
#include "voxel_common.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D src;   // level L, read by texelFetch
#if defined(VCT_MIP_OPACITY)
layout(binding = VCT_IMG_MIP_DST, r16f) uniform writeonly image3D dst;
#else
layout(binding = VCT_IMG_MIP_DST, rgba16f) uniform writeonly image3D dst;
#endif

// (the opacity grid is swizzled to read as (0, 0, 0, opacity))
vec4 fetch_cell(ivec3 v, int face, int dim_x, int level) {
  return voxel_to_coverage(texelFetch(src, ivec3(v.x + face * dim_x, v.y, v.z), level));
}

vec4 fetch(ivec3 v, int face, int dim_x, int level) {
  // Children beyond the content box (the padding around the scene) are read as the nearest one
  // inside it, as far as the box is closed there (the coverage of the surface on its side): a
  // cell that holds a closed room's wall is as opaque as the wall, not diluted by the empty
  // padding beside it, while the padding above an open scene stays empty (docs/gi.md
  // "Content box").
  ivec3 c = clamp(v, voxel_content_cell_lo(level), voxel_content_cell_hi(level));
  float closed = 1.0;
  for (int a = 0; a < 3; ++a)
    if (v[a] != c[a]) closed *= fetch_cell(c, voxel_closing_face(a, v[a] < c[a]), dim_x, level).a;
  return closed > 0.0 ? fetch_cell(c, face, dim_x, level) * closed : vec4(0.0);
}

void main() {
  int level = voxel.pass.x;  // source level
  ivec3 d0 = max(voxel.dims.xyz >> level, ivec3(1));
  ivec3 d1 = max(d0 >> 1, ivec3(1));
  ivec3 id = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(id, ivec3(6 * d1.x, d1.y, d1.z)))) return;
  int face = id.x / d1.x;
  ivec3 v = ivec3(id.x - face * d1.x, id.y, id.z);
  int axis = face / 2;
  // Face 2k is seen by traces moving along +k: the child with the lower k is in front.
  int front = (face & 1) == 0 ? 0 : 1;
  ivec3 ua = axis == 0 ? ivec3(0, 1, 0) : ivec3(1, 0, 0);
  ivec3 ub = axis == 2 ? ivec3(0, 1, 0) : ivec3(0, 0, 1);
  ivec3 uk = ivec3(axis == 0 ? 1 : 0, axis == 1 ? 1 : 0, axis == 2 ? 1 : 0);
  vec4 sum = vec4(0.0);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      ivec3 base = 2 * v + a * ua + b * ub;
      vec4 f = fetch(base + front * uk, face, d0.x, level);
      vec4 k = fetch(base + (1 - front) * uk, face, d0.x, level);
      sum.a += f.a + (1.0 - f.a) * k.a;        // eq. 5.5
      sum.rgb += f.rgb + (1.0 - f.a) * k.rgb;  // eq. 5.6
    }
  sum = voxel_to_extinction(sum * 0.25);
#ifdef VCT_MIP_OPACITY
  imageStore(dst, ivec3(id), vec4(sum.a));
#else
  imageStore(dst, ivec3(id), sum);
#endif
}
