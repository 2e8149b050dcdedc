#version 450 core
// Dominant-axis projection (spec 5.3.6.2) with one viewport per axis, and optionally the first
// half of software conservative rasterization (Hasselgren et al. 2005, GPU Gems 2 ch. 42): each
// edge is pushed out by the pixel's semi-diagonal; the fragment shader clips to the triangle's
// bounding box grown by half a pixel.
#include "interop.h"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 vs_grid[];
in vec3 vs_normal[];
in vec2 vs_uv[];

out vec3 gs_grid;
out vec3 gs_normal;
out vec2 gs_uv;
flat out vec4 gs_aabb;   // NDC bounding box (xy min, zw max) for conservative clipping
flat out int gs_axis;
flat out vec2 gs_depth_range;  // the triangle's extent along the dominant axis (voxels)
flat out vec2 gs_tri[3];       // the (unexpanded) triangle in viewport pixels, for its coverage
flat out vec3 gs_face_normal;  // the triangle's geometric normal (unit), for its projected areas
flat out float gs_depth_slope; // half the depth (voxels) the triangle spans across one pixel

// The voxelization LOD mesh (spec 5.2.1) keeps the full mesh's vertices, whose normals belong to
// the triangles they came from, not to the simplified ones: those are shaded with their own
// plane's normal, turned to the side their vertices' normals point to.
layout(location = 1) uniform bool lod_face_normals;

// Swizzles grid coordinates so that the dominant axis becomes depth.
vec3 to_view(vec3 g, int axis) {
  return axis == 0 ? g.yzx : (axis == 1 ? g.zxy : g.xyz);
}
vec3 from_view(vec3 v, int axis) {
  return axis == 0 ? v.zxy : (axis == 1 ? v.yzx : v.xyz);
}

void main() {
  vec3 face_n = cross(vs_grid[1] - vs_grid[0], vs_grid[2] - vs_grid[0]);
  vec3 an = abs(face_n);
  if (!(max(an.x, max(an.y, an.z)) > 0.0)) return;  // degenerate
  int axis = (an.x >= an.y && an.x >= an.z) ? 0 : (an.y >= an.z ? 1 : 2);
  vec3 dims = vec3(voxel.dims.xyz);
  vec3 vdims = to_view(dims, axis);  // viewport width, height, depth in voxels
  // NDC: xy in [-1, 1] over the viewport, depth z in [0, 1] over the grid's depth axis.
  vec3 p[3];
  for (int i = 0; i < 3; ++i) {
    vec3 v = to_view(vs_grid[i], axis);
    p[i] = vec3(v.xy / vdims.xy * 2.0 - 1.0, v.z / vdims.z);
  }
  vec2 half_pixel = 1.0 / vdims.xy;  // NDC spans 2 across the viewport
  vec3 zs = vec3(p[0].z, p[1].z, p[2].z) * vdims.z;
  vec2 depth_range = vec2(min(zs.x, min(zs.y, zs.z)), max(zs.x, max(zs.y, zs.z)));
  // Depth plane in voxel units per pixel, from the triangle itself (not dFdx after a discard).
  vec3 pv[3];
  for (int i = 0; i < 3; ++i) pv[i] = vec3((p[i].xy + 1.0) * 0.5 * vdims.xy, zs[i]);
  vec3 pn = cross(pv[1] - pv[0], pv[2] - pv[0]);
  vec2 slope = abs(pn.z) > 1e-20 ? abs(pn.xy / pn.z) : vec2(1.0);
  float depth_slope = 0.5 * min(slope.x + slope.y, 2.0);
  vec3 face_unit = face_n / length(face_n);
  vec3 face_side = dot(face_unit, vs_normal[0] + vs_normal[1] + vs_normal[2]) < 0.0 ? -face_unit : face_unit;
  vec4 aabb = vec4(min(p[0].xy, min(p[1].xy, p[2].xy)) - half_pixel,
                   max(p[0].xy, max(p[1].xy, p[2].xy)) + half_pixel);
  vec3 q[3] = p;
  int order[3] = int[](0, 1, 2);
  if (voxel.modes.y == VCT_RASTER_SOFTWARE) {
    float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (area < 0.0) order = int[](0, 2, 1);  // make it counter-clockwise
    vec3 a = p[order[0]], b = p[order[1]], c = p[order[2]];
    vec3 v2[3] = vec3[](a, b, c);
    // Edge lines as homogeneous 2D lines; inside is positive for a CCW triangle.
    vec3 lines[3];
    for (int i = 0; i < 3; ++i) {
      vec3 l = cross(vec3(v2[i].xy, 1.0), vec3(v2[(i + 1) % 3].xy, 1.0));
      l.z += dot(half_pixel, abs(l.xy));  // push outward by the semi-diagonal
      lines[i] = l;
    }
    // Depth plane of the triangle: z = z0 + gx (x - x0) + gy (y - y0).
    vec3 n = cross(v2[1] - v2[0], v2[2] - v2[0]);
    vec2 g = abs(n.z) > 1e-20 ? -n.xy / n.z : vec2(0.0);
    for (int i = 0; i < 3; ++i) {
      vec3 x = cross(lines[(i + 2) % 3], lines[i]);  // vertex i: intersection of its two edges
      vec2 xy = abs(x.z) > 1e-20 ? x.xy / x.z : v2[i].xy;
      q[order[i]] = vec3(xy, v2[0].z + dot(g, xy - v2[0].xy));
    }
  }
  // (twice the signed area of the original triangle in NDC, for barycentrics)
  float tri_area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
  for (int i = 0; i < 3; ++i) {
    // Grid position of the (possibly moved) vertex, for lighting and voxel addressing.
    vec3 v = vec3((q[i].xy + 1.0) * 0.5 * vdims.xy, q[i].z * vdims.z);
    gs_grid = from_view(v, axis);
    gs_normal = lod_face_normals ? face_side : vs_normal[i];
    // UVs at the moved vertex, extrapolated across the original triangle's plane: the enlarged
    // triangle given the original vertices' UVs would squeeze the texture into the triangle
    // (an alpha cut-out's edge moved by up to half a voxel).
    gs_uv = vs_uv[i];
    if (abs(tri_area) > 1e-20) {
      vec2 x = q[i].xy;
      vec2 d = x - p[0].xy, e1 = p[1].xy - p[0].xy, e2 = p[2].xy - p[0].xy;
      float w1 = (d.x * e2.y - e2.x * d.y) / tri_area;
      float w2 = (e1.x * d.y - d.x * e1.y) / tri_area;
      gs_uv = vs_uv[0] + w1 * (vs_uv[1] - vs_uv[0]) + w2 * (vs_uv[2] - vs_uv[0]);
    }
    gs_aabb = aabb;
    gs_axis = axis;
    gs_depth_range = depth_range;
    gs_face_normal = face_unit;
    gs_depth_slope = depth_slope;
    for (int j = 0; j < 3; ++j) gs_tri[j] = (p[j].xy + 1.0) * 0.5 * vdims.xy;
    gl_ViewportIndex = axis;
    gl_Position = vec4(q[i].xy, q[i].z, 1.0);
    EmitVertex();
  }
  EndPrimitive();
}
