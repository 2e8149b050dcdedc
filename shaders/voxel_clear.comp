#version 450 core
// Zeroes one R32UI image (mip 0 of a voxel attribute, or the R32UI view of an RGBA8 one). On a
// GPU this runs at memory speed where glClearTexImage of the same 3D textures did not (an H200
// cleared 50 MB in 0.9 ms, ~55 GB/s: docs/performance.md); llvmpipe keeps glClearTexImage, a
// memset there.
#include "interop.h"
layout(local_size_x = 8, local_size_y = 4, local_size_z = 4) in;
layout(binding = VCT_IMG_MIP_DST, r32ui) uniform writeonly uimage3D target;

void main() {
  ivec3 p = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(p, imageSize(target)))) return;
  imageStore(target, p, uvec4(0u));
}
