#include "voxel_grid.h"

#include <algorithm>
#include <cmath>

namespace vct {
namespace {
int floor_pow2(int v) {
  int p = 1;
  while (p * 2 <= v) p *= 2;
  return p;
}
}  // namespace

VoxelGridLayout fit_voxel_grid(const glm::vec3& lo_in, const glm::vec3& hi_in, int resolution,
                               int max_texture_size, std::string* warning) {
  glm::vec3 lo = glm::min(lo_in, hi_in), hi = glm::max(lo_in, hi_in);
  glm::vec3 size = hi - lo;
  float longest = std::max(size.x, std::max(size.y, size.z));
  if (!(longest > 0.0f) || !std::isfinite(longest)) {
    // A flat or point-like scene: give it a small cube around its centre.
    longest = std::max(1e-3f, 1e-3f * std::max(glm::length(lo), glm::length(hi)));
    size = glm::max(size, glm::vec3(longest));
  }
  int res = floor_pow2(std::clamp(resolution, 1, 1 << 14));
  VoxelGridLayout g;
  for (;;) {
    // No margin along the longest axis: the grid's border is the scene's, so the walls of a
    // closed room cover its border voxels whole at every mip. Any margin leaves the border voxels
    // partly empty, and at coarse mips that dilutes the walls' coverage: cones leak through a
    // closed room (docs/gi.md, furnace tests). Geometry on the border is voxelized into the
    // border voxels.
    float voxel = longest / static_cast<float>(res);
    glm::ivec3 dims;
    for (int a = 0; a < 3; ++a) {
      // the smallest power of two that covers the axis
      float want = std::max(size[a] / voxel, 1.0f);
      int p = std::max(1, 1 << std::max(0, static_cast<int>(std::ceil(std::log2(want)))));
      dims[a] = std::min(p, res);
    }
    bool fits = 6 * dims.x <= max_texture_size && dims.y <= max_texture_size && dims.z <= max_texture_size;
    if (fits || res <= 1) {
      g.dims = dims;
      g.voxel_size = voxel;
      break;
    }
    res /= 2;
  }
  const int wanted = floor_pow2(std::clamp(resolution, 1, 1 << 14));
  if (warning) {
    std::string w;
    if (wanted != resolution)  // the grid's axes are powers of two (its mips halve them)
      w = "voxel resolution " + std::to_string(resolution) + " is rounded down to " +
          std::to_string(wanted) + " (voxel grids are powers of two)";
    if (res != wanted)
      w += std::string(w.empty() ? "" : "; ") + "a voxel grid of " + std::to_string(wanted) +
           " needs a 3D texture " + std::to_string(6 * wanted) + " texels wide (six faces side by side), " +
           "this GPU allows " + std::to_string(max_texture_size) + ": using " + std::to_string(res);
    if (!w.empty()) *warning += std::string(warning->empty() ? "" : "; ") + w;
  }
  glm::vec3 centre = 0.5f * (lo + hi);
  g.origin = centre - 0.5f * glm::vec3(g.dims) * g.voxel_size;
  int shortest = std::min(g.dims.x, std::min(g.dims.y, g.dims.z));
  g.levels = 1 + static_cast<int>(std::log2(static_cast<float>(shortest)) + 0.5f);
  set_content(g, lo, hi);
  return g;
}

void set_content(VoxelGridLayout& g, const glm::vec3& lo, const glm::vec3& hi) {
  glm::vec3 glo = g.origin, ghi = g.origin + g.extent();
  g.content_lo = glm::clamp(glm::min(lo, hi), glo, ghi);
  g.content_hi = glm::clamp(glm::max(lo, hi), g.content_lo, ghi);
}

}  // namespace vct
