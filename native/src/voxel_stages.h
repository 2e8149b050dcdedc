// The four GPU stages of the voxel pipeline (spec Figure 5.2): voxelize -> fix-up -> mips ->
// bounce. Each is a small pass with declared inputs and outputs (textures of VoxelGrids) and one
// execute(); the voxel UBO (VoxelUniformBuffer) is bound by the caller.
#pragma once
#include <map>
#include <string>

#include "compute_programs.h"
#include "passes.h"
#include "voxel_grids.h"

namespace vct {

// Voxelization (spec 5.3.6.2-5.3.6.5). In: the scene's triangles, materials, lights and shadow
// maps. Out (mip 0): coverage; emittance (LDR/CHDR packed, or HDR sums); normal and albedo when
// bounces need them. Clears its outputs first.
class VoxelizePass {
 public:
  VoxelizePass(const ShaderLibrary& shaders, ComputePrograms& programs);
  void execute(const GpuScene& scene, const ShadowPass& shadows, const VoxelGrids& grids,
               const Settings& s);
  bool hardware_conservative() const { return hw_conservative_; }

 private:
  // Zeroes every attribute the grids hold for these settings (its outputs).
  void clear_attributes(const VoxelGrids& g);
  GlProgram program_;
  GlFramebuffer empty_fbo_;
  ComputePrograms& programs_;
  bool hw_conservative_ = false;
  bool compute_clears_ = false;  // a compute pass instead of glClearTexImage (not on llvmpipe)
};

// Light re-injection (issue 9). In: coverage, normal, albedo, surface point and material of the
// last voxelization, the lights and shadow maps. Out: what the voxelization's emittance atomics
// would leave for those faces (LDR/CHDR packed, or HDR sums), for the fix-up to read.
class VoxelInjectPass {
 public:
  explicit VoxelInjectPass(ComputePrograms& programs) : programs_(programs) {}
  void execute(const GpuScene& scene, const ShadowPass& shadows, const VoxelGrids& grids,
               const Settings& s);

 private:
  ComputePrograms& programs_;
};

// Fix-up (spec Figure 5.17). In: coverage and emittance. Out: mip 0 of the traced grid `target`
// (extinction form) and the direct copy; or, for AO-only grids, mip 0 of the opacity grid.
// The define of the bounce list's variant (one invocation per cone or per face): the fix-up
// sizes the bounce pass's dispatch for it (voxel_stages.cpp).
std::string bounce_list_define();

class VoxelFixupPass {
 public:
  explicit VoxelFixupPass(ComputePrograms& programs) : programs_(programs), list_define_(bounce_list_define()) {}
  // Writes every face of grid `target`; with the bounce list also zeroes the faces without a
  // surface of grid `zero_grid` (-1: none), the next bounce pass's target.
  void execute(VoxelGrids& grids, int target, int zero_grid, const Settings& s);

 private:
  ComputePrograms& programs_;
  std::string list_define_;
};

// Directional mip pre-integration (spec 5.3.6.7). In: mip 0 of `texture`. Out: its other mips.
class VoxelMipPass {
 public:
  explicit VoxelMipPass(ComputePrograms& programs) : programs_(programs) {}
  void execute(GLuint texture, bool opacity_only, const VoxelGridLayout& layout, VoxelUniformBuffer& ubo);

 private:
  ComputePrograms& programs_;
};

// One bounce (spec 5.3.6.10-11). In: the traced grid `from` (all mips), the direct copy, normal
// and albedo. Out: mip 0 of grid `to` = direct + albedo x diffuse gather.
class VoxelBouncePass {
 public:
  explicit VoxelBouncePass(ComputePrograms& programs);
  void execute(VoxelGrids& grids, int from, int to);
  void set_defines(const std::string& defines) { defines_ = defines; }

 private:
  ComputePrograms& programs_;
  GlSampler trace_sampler_;
  std::string defines_;
  std::string list_define_;
};

}  // namespace vct
