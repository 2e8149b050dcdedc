// The state of voxel cone tracing between frames (spec 5.3.6): the fitted grid and its resources,
// what the voxel data was made from (so that it is redone only when an input changed), and the
// bounce schedule. The GPU work itself is done by the stages of voxel_stages.h, which the
// renderer runs in the order of the spec's Figure 5.2.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "voxel_grids.h"

namespace vct {

struct GpuScene;

// Which grid each bounce pass reads and writes (spec Figure 5.24). Final renders: grids 0 and 1
// in ping-pong, every bounce in the frame that voxelized. Progressive (viewport): three grids,
// one bounce pass per frame, never in a frame that voxelized (spec 7.1); the last complete result
// stays on display while the next one converges.
class BounceSchedule {
 public:
  void reset();
  void configure(int grids, int target_bounces, bool progressive);
  int voxelize_target() const;              // the grid a new voxelization writes
  void voxelized(int target);
  int passes_now(bool voxelized_this_frame) const;
  std::pair<int, int> next_pass() const;    // (from, to)
  void pass_done(int to);
  void frame_done();
  int display() const { return display_; }
  int bounces_done() const { return complete_ ? target_ : chain_bounces_; }
  bool converged() const { return complete_ && chain_ == display_; }

 private:
  int free_grid() const;
  int grids_ = 0, target_ = 1;
  bool progressive_ = false;
  int display_ = -1;        // grid the deferred pass reads
  int chain_ = -1;          // newest grid of the bounce chain in progress
  int chain_bounces_ = 0;   // bounces that grid holds (1 = the injected light only)
  bool complete_ = false;   // the display holds the target bounces
};

// What this frame's voxel stages must do.
struct VoxelWork {
  bool voxelize = false;  // voxelize -> fix-up -> mips into grid `target`
  bool relight = false;   // re-inject the direct light (no rasterization) -> fix-up -> mips
  int target = 0;
  int zero_grid = -1;     // the other grid whose empty faces the fix-up zeroes (the next bounce's target)
};

class VoxelGi {
 public:
  VoxelGi();
  // Fits the grid to the scene (or the manual box), allocates what the settings need (halving
  // the grid when GPU memory runs out), uploads the voxel UBO and says whether the voxel data
  // must be rebuilt: it depends on the geometry and materials (scene_key), every light, the grid,
  // the world colour (sky light in bounces) and the voxel settings.
  // `s` may be changed where the GPU cannot do what it asks (HDR sums larger than one storage
  // buffer may be: CHDR instead); the voxel stages run with it, and warning() says so.
  VoxelWork prepare(const GpuScene& scene, Settings& s, uint64_t scene_key,
                    const glm::vec3& world_color, const std::vector<uint8_t>& sky_key,
                    bool hw_conservative);
  void voxelized(const VoxelWork& work);
  int bounce_passes_now(const VoxelWork& work) const;
  std::pair<int, int> next_bounce() const { return schedule_.next_pass(); }
  void bounce_done(int to) {
    schedule_.pass_done(to);
    written_ |= 1u << to;
  }
  void frame_done();

  // Forgets what the voxel data was made from: the next frame re-voxelizes (benchmarks).
  void invalidate() {
    geometry_key_.clear();
    light_key_.clear();
  }
  // Binds the traced grid and the voxel UBO for the deferred pass.
  void bind_for_tracing() const;

  VoxelGrids& grids() { return grids_; }
  const VoxelGrids& grids() const { return grids_; }
  VoxelUniformBuffer& uniforms() { return ubo_; }
  const VoxelGridLayout& layout() const { return grids_.layout; }
  const VoxelNeeds& needs() const { return needs_; }
  const std::map<std::string, size_t>& memory_bytes() const { return grids_.memory; }
  const std::string& warning() const { return warning_; }
  int bounces_done() const { return schedule_.bounces_done(); }
  bool converged() const { return !needs_.radiance || schedule_.converged(); }
  GLuint traced() const { return traced_; }  // the grid the deferred pass reads (0: none)
  // Changes whenever what the deferred pass traces changed (another grid on display, or new
  // content in the one on display): a gather of an unchanged grid can be reused.
  uint64_t traced_revision() const { return traced_revision_; }
  const glm::vec3& world_color() const { return world_color_; }

 private:
  VoxelGrids grids_;
  VoxelUniformBuffer ubo_;
  GlSampler trace_sampler_;
  BounceSchedule schedule_;
  VoxelNeeds needs_;
  std::string warning_;
  // The grid of the last render with Settings::keep_grid (voxels == 0: none).
  VoxelGridLayout kept_;
  // What the current voxel data was made from: the geometry side (triangles, materials, grid,
  // storage formats) needs a new voxelization; the light side (lights, world, shadow and
  // tracing settings) only a re-injection where the grids keep what it needs (needs.relight).
  std::vector<uint8_t> geometry_key_, light_key_;
  glm::vec3 world_color_{0.0f};
  GLuint traced_ = 0;
  uint64_t traced_revision_ = 0;
  unsigned written_ = 0;  // grids written this frame (bit per radiance grid; all: a voxelization)
};

}  // namespace vct
