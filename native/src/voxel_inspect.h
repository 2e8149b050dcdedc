// Looking at the voxel grid without changing it: the voxel visualization (spec 5.3.6.13) and the
// probes and read-back that tests and tools use.
#pragma once
#include <string>
#include <vector>

#include "voxel_gi.h"
#include "voxel_stages.h"

namespace vct {

// Voxel visualization into the bound framebuffer, with its own depth test. In: the traced grid,
// the normal grid (mip 0).
class VoxelDebugPass {
 public:
  explicit VoxelDebugPass(const ShaderLibrary& shaders);
  void execute(VoxelGi& voxels, const Settings& s);

 private:
  GlProgram program_;
  GlVertexArray empty_vao_;
};

class VoxelProbes {
 public:
  explicit VoxelProbes(ComputePrograms& programs) : programs_(programs) {}
  // Level `mip` of the traced radiance ("radiance"), the opacity grid ("opacity") or the direct
  // copy ("direct"), as floats [Z][Y][6X][4] in coverage form (premultiplied rgb, opacity; the
  // grids store extinction); returns the dims of that level.
  glm::ivec3 read_back(const VoxelGi& voxels, const std::string& what, int mip, std::vector<float>& out) const;
  // The renderer's own tracer on the GPU. gather false: one cone per probe (origin, direction +
  // cone ratio) -> rgb radiance + opacity. gather true: the diffuse gather of the final and bounce
  // passes at (point, normal) -> rgb radiance + AO, with the last frame's sky.
  std::vector<glm::vec4> trace(const VoxelGi& voxels, const std::vector<glm::vec4>& origins,
                               const std::vector<glm::vec4>& dirs, float max_dist, bool gather) const;

 private:
  ComputePrograms& programs_;
};

}  // namespace vct
