// The voxel grid's GPU resources (spec 5.3.6, docs/gi.md "What is allocated"): only what the
// settings need exists, each texture owned here (RAII), re-created only when the layout or the
// needs change. And the voxel UBO with its CPU copy.
#pragma once
#include <array>
#include <map>
#include <string>

#include "gl_resources.h"
#include "interop.h"
#include "scene.h"
#include "voxel_grid.h"

namespace vct {

// What the settings ask of the voxel grid.
struct VoxelNeeds {
  bool any = false;        // GI on with something to trace
  bool radiance = false;   // emittance grid (indirect diffuse/specular)
  bool opacity = false;    // opacity-only grid (AO without emittance)
  bool bounce = false;     // bounce passes (second grid)
  bool normals = false;    // averaged normals, albedo and a direct copy (bounces, normal view)
  bool relight = false;    // progressive renders: keep what light re-injection needs
  static VoxelNeeds of(const Settings& s);
  bool operator==(const VoxelNeeds& o) const {
    return any == o.any && radiance == o.radiance && opacity == o.opacity && bounce == o.bounce &&
           normals == o.normals && relight == o.relight;
  }
};

struct VoxelGrids {
  // Traced radiance grids (RGBA16F, extinction form, full mips). Final renders use two (ping-pong
  // bounces); progressive ones three (spec Figure 5.24): one complete grid stays on display while
  // the other two carry the new bounce chain.
  std::array<GlTexture, 3> radiance;
  GlTexture packed_emittance;  // R32UI mip 0: LDR moving average / CHDR packed max
  GlBuffer hdr_sums;           // HDR: 64-bit fixed-point sums + count per face
  GlTexture coverage;          // R32UI mip 0: summed surface coverage per face
  GlTexture opacity;           // R16F, full mips: AO-only grid (extinction)
  GlTexture direct;            // RGBA16F mip 0: the injected light (bounce input)
  GlTexture normal, normal_view, albedo, albedo_view;  // RGBA8 mip 0 (+ R32UI views for atomics)
  GlTexture surface, surface_view;  // RGBA8 mip 0: mean surface point per face (re-injection)
  GlTexture material;               // R32UI mip 0: 1 + material index per face (re-injection)
  // With bounces: the blocks of 4x4x4 faces that hold a surface, appended by the fix-up, so that
  // the bounce pass runs one work group per such block instead of one per block of the grid
  // (most of them empty); then one flag per block (each is listed once). `occupied_args`:
  // glDispatchComputeIndirect's (groups x, y, 1) and the count. 8 B per block (1/8 B per face):
  // the count is known only on the GPU, and reading it back would stall the frame.
  GlBuffer occupied, occupied_args;
  size_t occupied_bytes = 0;
  // Whether radiance[i] holds 0 at every face without a surface of the last voxelization (the
  // fix-up writes its target whole and zeroes one more grid's empty faces; a bounce pass over
  // the list writes only the faces with a surface, so its target must be such a grid).
  std::array<bool, 3> empty_faces_zero{};
  VoxelGridLayout layout;
  VoxelNeeds needs;
  EmittanceMode emittance = EmittanceMode::Chdr;
  int grid_count = 0;
  int generation = 0;                    // counts re-creations: what was in the grids is gone
  std::map<std::string, size_t> memory;  // bytes per resource

  // Allocates for this layout and these needs (keeps what is there when nothing changed; returns
  // whether it re-created). Throws std::runtime_error (GL_OUT_OF_MEMORY) when they do not fit.
  bool allocate(const VoxelGridLayout& layout, const Settings& s, const VoxelNeeds& n);
  void release();
  explicit operator bool() const { return needs.any && (radiance[0] || opacity); }
};

// The voxel UBO (interop.h VoxelUniforms) and a CPU copy: passes change one field and re-upload.
class VoxelUniformBuffer {
 public:
  VoxelUniformBuffer();
  void set(const Settings& s, const VoxelGrids& grids, bool hw_conservative);
  void set_pass(int value);       // pass.x: mip level being written / bounce index
  void set_debug_mip(int mip);    // trace2.w
  void bind() const;
  const interop::VoxelUniforms& values() const { return u_; }

 private:
  void upload();
  GlBuffer ubo_;
  interop::VoxelUniforms u_{};
};

// The sampler cones read the grids with: trilinear within a mip, clamped to the grid's edge.
GlSampler make_voxel_trace_sampler();

// Halves the grid until it fits in GPU memory; returns the warning (empty when it fit at once).
std::string allocate_with_fallback(VoxelGrids& grids, VoxelGridLayout layout, const glm::vec3& lo,
                                   const glm::vec3& hi, int max_texture_size, const Settings& s,
                                   const VoxelNeeds& n);

}  // namespace vct
