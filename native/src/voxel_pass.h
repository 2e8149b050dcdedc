// Voxel cone tracing resources and passes (spec 5.3.6): voxelization -> fix-up -> mip
// pre-integration -> bounces. Allocates only what the settings need and re-voxelizes only when the
// scene, the lights or the voxel settings changed.
#pragma once
#include <array>
#include <map>
#include <string>
#include <vector>

#include "passes.h"
#include "voxel_grid.h"

namespace vct {

class GpuTimers;

class VoxelPass {
 public:
  explicit VoxelPass(const ShaderLibrary& shaders);

  // What the settings ask of the voxel grid.
  struct Needs {
    bool any = false;        // GI on with something to trace
    bool radiance = false;   // emittance grid (indirect diffuse/specular)
    bool opacity = false;    // opacity-only grid (AO without emittance)
    bool bounce = false;     // bounce passes (second grid)
    bool normals = false;    // averaged normals, albedo and a direct copy (bounces, normal view)
  };
  static Needs needs_of(const Settings& s);

  // Runs voxelization and everything after it when its inputs changed; returns whether it did.
  bool update(const GpuScene& scene, const ShadowPass& shadows, const Settings& settings,
              uint64_t scene_key, const glm::vec3& world_color, GpuTimers& timers);

  // Forgets what the voxel data was made from: the next update() re-voxelizes (benchmarks).
  void invalidate() { key_.clear(); }

  // Binds the traced textures and the voxel UBO for the deferred pass.
  void bind_for_tracing() const;
  const VoxelGridLayout& layout() const { return layout_; }
  const Needs& needs() const { return needs_; }
  std::map<std::string, size_t> memory_bytes() const { return memory_; }
  const std::string& warning() const { return warning_; }
  // Bounces the displayed grid holds, and whether the display has reached the target.
  int bounces_done() const { return display_complete_ ? target_bounces_ : chain_bounces_; }
  bool converged() const { return !needs_.radiance || (display_complete_ && chain_ == display_); }
  bool hardware_conservative() const { return hw_conservative_; }

  // Voxel visualization (spec 5.3.6.13) into the bound framebuffer, with its own depth test.
  void draw_debug(const Settings& s);

  // Read-back for tests and tools: level `mip` of the traced radiance ("radiance": rgba) or of the
  // opacity grid ("opacity"), as floats [Z][Y][6X][4]; returns the dims of that level.
  glm::ivec3 read_back(const std::string& what, int mip, std::vector<float>& out) const;
  // Probes with the renderer's own tracer (GPU). gather false: one cone per probe (origin,
  // direction + cone ratio) -> rgb radiance + opacity. gather true: the diffuse gather of the final
  // and bounce passes at (point, normal) -> rgb radiance + AO, with the last render's sky.
  std::vector<glm::vec4> trace_probes(const std::vector<glm::vec4>& origins,
                                      const std::vector<glm::vec4>& dirs_ratio, float max_dist,
                                      bool gather = false);

 private:
  void release();
  void allocate(const VoxelGridLayout& layout, const Settings& s, const Needs& n);
  void upload_uniforms(const Settings& s, int pass_value);
  void voxelize(const GpuScene& scene, const ShadowPass& shadows, const Settings& s, int target);
  void fixup(const Settings& s, int target);
  void build_mips(GLuint texture, bool opacity_only);
  int free_grid() const;
  void bounce(const Settings& s, GLuint from, GLuint to);

  const ShaderLibrary& shaders_;
  GlProgram voxelize_program_, debug_program_;
  GlVertexArray empty_vao_;
  std::map<std::string, GlProgram> programs_;  // compute variants, built on first use
  GLuint program(const std::string& file, const std::string& defines);

  GlBuffer ubo_;
  interop::VoxelUniforms uniforms_{};  // CPU copy of ubo_: passes change one field and re-upload
  GlFramebuffer empty_fbo_;
  GlSampler trace_sampler_;
  VoxelGridLayout layout_;
  Needs needs_;
  Settings allocated_settings_;
  bool allocated_ = false;
  int target_bounces_ = 1;
  bool progressive_ = false;
  bool hw_conservative_ = false;
  std::string warning_;
  // Textures (each exists only when needed).
  // Traced radiance grids (RGBA16F, extinction form). Final renders use two (ping-pong
  // bounces); progressive ones three (spec Figure 5.24): one complete grid keeps being shown while
  // the other two carry the new bounce chain, one bounce pass per frame.
  std::array<GlTexture, 3> grids_;
  int display_ = -1;         // grid the deferred pass reads
  int chain_ = -1;           // newest grid of the bounce chain in progress
  int chain_bounces_ = 0;    // bounces that grid holds (1 = direct emittance only)
  bool display_complete_ = false;
  GlTexture packed_emittance_, coverage_, opacity_, direct_, normal_, normal_view_, albedo_, albedo_view_;
  GlBuffer hdr_sums_;
  size_t hdr_bytes_ = 0;
  std::map<std::string, size_t> memory_;
  GLuint traced_ = 0;  // the grid the deferred pass reads
  // What the current voxel data was made from.
  std::vector<uint8_t> key_;
  glm::vec3 world_color_{0.0f};  // sky radiance of the last update (probes)
};

}  // namespace vct
