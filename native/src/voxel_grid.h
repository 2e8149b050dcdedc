// Fitting the voxel grid to the scene (spec 5.3.6): the longest axis gets the chosen resolution,
// the others the power of two that keeps voxels closest to cubic (128x64x64 for an elongated
// atrium); voxels are exactly cubic and the grid is centred on the covered box.
#pragma once
#include <glm/glm.hpp>

#include <string>

namespace vct {

struct VoxelGridLayout {
  glm::ivec3 dims{0};      // voxels per axis at mip 0
  glm::vec3 origin{0.0f};  // world position of the min corner
  float voxel_size = 0.0f;
  int levels = 0;          // mips: down to 1 voxel on the shortest axis
  // The box that holds the scene (world, within the grid): the grid's own box is padded to whole
  // powers of two on its short axes, and what lies between is outside the scene (docs/gi.md
  // "Content box"). Not part of ==: it changes no allocation.
  glm::vec3 content_lo{0.0f}, content_hi{0.0f};
  glm::vec3 extent() const { return glm::vec3(dims) * voxel_size; }
  bool operator==(const VoxelGridLayout& o) const {
    return dims == o.dims && origin == o.origin && voxel_size == o.voxel_size;
  }
};

// resolution: voxels along the longest axis (rounded down to a power of two, >= 1).
// max_texture_size: GL_MAX_3D_TEXTURE_SIZE; six faces pack along X, so 6 * dims.x must fit too.
// When the grid does not fit, the resolution is halved until it does and `warning` says so.
// The content box is [lo, hi] clipped to the grid.
VoxelGridLayout fit_voxel_grid(const glm::vec3& lo, const glm::vec3& hi, int resolution,
                               int max_texture_size, std::string* warning);

// Sets g's content box to [lo, hi] clipped to the grid.
void set_content(VoxelGridLayout& g, const glm::vec3& lo, const glm::vec3& hi);

}  // namespace vct
