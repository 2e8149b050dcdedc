#version 450 core
// Voxel visualization (spec 5.3.6.13, Listing 17): a point list with no attributes; the vertex id
// gives the voxel.
#include "interop.h"

flat out ivec3 vs_voxel;

void main() {
  int mip = int(voxel.trace2.w);
  ivec3 d = max(voxel.dims.xyz >> mip, ivec3(1));
  int slice = d.x * d.y;
  int s = gl_VertexID % slice;
  vs_voxel = ivec3(s % d.x, s / d.x, gl_VertexID / slice);
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
