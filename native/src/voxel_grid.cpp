#include "voxel_grid.h"

#include <algorithm>
#include <cmath>

namespace vct {
namespace {
constexpr int kVoxelLadder = 64;  // voxel sizes 2^(k/64) m: steps of 1.09 %

int floor_pow2(int v) {
  int p = 1;
  while (p * 2 <= v) p *= 2;
  return p;
}
}  // namespace

VoxelGridLayout fit_voxel_grid(const glm::vec3& lo_in, const glm::vec3& hi_in, int resolution,
                               int max_texture_size, std::string* warning) {
  const glm::vec3 content_lo = glm::min(lo_in, hi_in), content_hi = glm::max(lo_in, hi_in);
  glm::vec3 lo = content_lo, hi = content_hi;
  glm::vec3 size = hi - lo;
  float longest = std::max(size.x, std::max(size.y, size.z));
  if (!(longest > 0.0f) || !std::isfinite(longest)) {
    // A flat or point-like scene: give it a small cube around its centre.
    longest = std::max(1e-3f, 1e-3f * std::max(glm::length(lo), glm::length(hi)));
    size = glm::max(size, glm::vec3(longest));
    glm::vec3 centre = 0.5f * (lo + hi);
    lo = centre - 0.5f * size;
    hi = centre + 0.5f * size;
  }
  int res = floor_pow2(std::clamp(resolution, 1, 1 << 14));
  VoxelGridLayout g;
  for (;;) {
    // The grid lies on a world lattice (docs/gi.md "Placing the grid"): the voxel size is the
    // finest step of the ladder 2^(k / kVoxelLadder) m at which the grid, centred on the scene
    // and its origin rounded to a whole number of voxels, holds the scene. The same bounds give
    // the same grid in any process, and bounds that move by less than the lattice's steps move
    // no voxel.
    // The grid gets no more voxels on any axis than an exact fit would (the smallest power of
    // two that covers the axis at longest / res): lattice rounding coarsens the voxels instead.
    double exact = static_cast<double>(longest) / res;
    glm::ivec3 most;
    for (int a = 0; a < 3; ++a) {
      double want = std::max(static_cast<double>(size[a]) / exact, 1.0);
      most[a] = std::min(res, std::max(1, 1 << std::max(0, static_cast<int>(std::ceil(std::log2(want) - 1e-9)))));
    }
    int k = static_cast<int>(std::ceil(std::log2(exact) * kVoxelLadder - 1e-6));
    double voxel = 0.0;
    glm::dvec3 origin(0.0);
    for (int tries = 0; tries < 4 * kVoxelLadder; ++tries, ++k) {
      voxel = std::exp2(static_cast<double>(k) / kVoxelLadder);
      bool holds = true;
      for (int a = 0; a < 3; ++a) {
        if (size[a] < voxel) {
          // An axis thinner than a voxel (a flat scene's) spans one voxel around its middle.
          origin[a] = 0.5 * (static_cast<double>(lo[a]) + hi[a]) - 0.5 * voxel;
        } else {
          // centred on the scene, rounded to the lattice
          double centred = 0.5 * (static_cast<double>(lo[a]) + hi[a]) - 0.5 * most[a] * voxel;
          origin[a] = std::floor(centred / voxel + 0.5) * voxel;
          holds = holds && origin[a] <= static_cast<double>(lo[a]) &&
                  origin[a] + most[a] * voxel >= static_cast<double>(hi[a]);
        }
      }
      if (holds) break;
    }
    glm::ivec3 dims;
    for (int a = 0; a < 3; ++a) {
      double want = std::max((static_cast<double>(hi[a]) - origin[a]) / voxel, 1.0);
      int p = std::max(1, 1 << std::max(0, static_cast<int>(std::ceil(std::log2(want) - 1e-9))));
      dims[a] = std::min(p, most[a]);
    }
    bool fits = 6 * dims.x <= max_texture_size && dims.y <= max_texture_size && dims.z <= max_texture_size;
    if (fits || res <= 1) {
      g.dims = dims;
      g.voxel_size = static_cast<float>(voxel);
      g.origin = glm::vec3(origin);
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
  int shortest = std::min(g.dims.x, std::min(g.dims.y, g.dims.z));
  g.levels = 1 + static_cast<int>(std::log2(static_cast<float>(shortest)) + 0.5f);
  set_content(g, content_lo, content_hi);
  return g;
}

void set_content(VoxelGridLayout& g, const glm::vec3& lo, const glm::vec3& hi) {
  glm::vec3 glo = g.origin, ghi = g.origin + g.extent();
  g.content_lo = glm::clamp(glm::min(lo, hi), glo, ghi);
  g.content_hi = glm::clamp(glm::max(lo, hi), g.content_lo, ghi);
}

}  // namespace vct
