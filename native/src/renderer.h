// The renderer: owns the GPU scene and the passes; render() runs one frame in the order of the
// spec's Figure 5.2 and reads the image back. Runs on the render thread only.
#pragma once
#include <atomic>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "environment.h"
#include "gpu_timer.h"
#include "hud_pass.h"
#include "passes.h"
#include "voxel_gi.h"
#include "voxel_inspect.h"
#include "voxel_stages.h"

namespace vct {

// Thrown by Renderer::render when request_cancel() was called during the frame.
// A 2D colour image and the framebuffer that reads it, re-created when the size changes.
struct ColorTarget {
  GlTexture texture;
  GlFramebuffer fbo;
  int width = 0, height = 0;
  void ensure(GLenum format, int w, int h, const char* what);
};

struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("render cancelled") {}
};

// The render passes besides the image (Combined), in VCT_PASS_* order (docs/native-api.md
// "Render passes"): the name the Python API uses and the channels read back.
struct RenderPassInfo {
  int id;
  const char* name;
  int channels;
};
extern const RenderPassInfo kRenderPasses[VCT_PASS_COUNT];
// Bits 1 << VCT_PASS_* of the named passes; std::invalid_argument names an unknown one.
uint32_t render_pass_mask(const std::vector<std::string>& names);

struct RenderResult {
  int width = 0, height = 0;
  std::vector<float> rgba;  // row 0 = bottom; empty for a half-float read-back
  std::vector<uint16_t> rgba_half;  // the same as IEEE float16 when render(..., half = true)
  size_t nonfinite_pixels = 0;      // pixels that had a NaN or Inf channel (now 0) before read-back
  // With set_count_samples(true): 3D texture samples the cone-tracing passes issued this frame,
  // "deferred_diffuse", "deferred_specular", "gather_diffuse", "gather_specular" (sub-sampled
  // gather), "bounce".
  std::map<std::string, uint64_t> samples;
  // The render passes asked for: name -> float [height][width][channels], row 0 = bottom.
  std::map<std::string, std::vector<float>> passes;
  std::map<std::string, double> timings_ms;    // GPU time per pass (this frame)
  std::map<std::string, double> median_gpu_ms;  // median of the last 32 readings per pass
  std::map<std::string, double> cpu_ms;        // CPU wall time per stage
  std::map<std::string, size_t> memory_bytes;  // per resource
  size_t triangles = 0, lights = 0, shadow_maps = 0;
  bool uploaded = false;  // whether this frame uploaded meshes or materials
  size_t mesh_uploads = 0;       // meshes uploaded this frame (vertex + index buffers)
  size_t uploaded_bytes = 0;     // bytes of meshes, materials, textures and instance matrices
  size_t transform_updates = 0;  // instance matrices uploaded this frame
  bool materials_uploaded = false;
  size_t instances = 0;          // visible instances drawn
  size_t instances_culled = 0;   // instance draws skipped this frame: outside a shadow frustum or the view
  bool shadows_drawn = false;  // whether the shadow maps were redrawn (else reused)
  bool voxelized = false;  // whether this frame ran voxel work (voxelization or a bounce pass)
  size_t voxel_triangles = 0;  // of the voxelization LOD mesh (spec 5.2.1)
  bool gbuffer_drawn = false;  // whether the G-buffer was redrawn (else reused: same camera and geometry)
  bool gathered = false;       // whether the cone-traced gather ran (else the sub-sampled one was reused)
  bool rasterized = false;  // whether it rasterized the scene into the voxels (else re-injected or reused)
  bool relit = false;       // whether it re-injected the direct light into the kept voxels
  bool converged = true;   // multi-bounce light has reached the requested bounces
  int bounces_done = 0;
  glm::ivec3 voxel_dims{0};
  float voxel_size = 0.0f;
  std::vector<std::string> warnings;
  int shadow_map_size = 0;            // the size used (the budget may lower the requested one)
  std::vector<size_t> shadowless;     // lights (frusta) whose shadow the budget dropped
};

class Renderer {
 public:
  Renderer();
  // Throws Cancelled if request_cancel() is called while it runs: a still render (not
  // progressive) waits for the GPU between passes and between bands of the deferred pass, so a
  // cancel is seen within one band; whatever the frame left half-done is redone next time.
  // `passes`: render passes to return besides the image (render_pass_mask; needs the full
  // view): nothing of them is allocated, shaded or read back for 0.
  // `half`: read the image back as float16 (rgba_half, values clamped to +-65504) instead of
  // float32 (rgba): half the bytes, for the viewport.
  RenderResult render(const Scene& scene, const Settings& settings, int width, int height,
                      uint32_t passes = 0, bool half = false);
  // Any thread: asks the render in flight to stop at its next check.
  void request_cancel() { cancel_.store(true); }
  std::map<std::string, std::string> info() const;
  VoxelGi& voxels() { return voxels_; }
  const VoxelProbes& probes() const { return probes_; }
  std::map<std::string, double> median_gpu_ms() const { return timers_.median_ms(); }
  // Bytes the shadow maps may take; 0: half of what the GPU reports free, queried once
  // (shadow_memory_budget()). Tests set it to force the degradation of plan_shadow_maps.
  void set_shadow_memory_budget(size_t bytes) { shadow_budget_override_ = bytes; }
  size_t shadow_memory_budget() const;
  // Tests: rectangles (x, y, w, h) of the image set to `value` (NaN, Inf) in every channel after
  // shading, before the non-finite clean-up; empty for none.
  struct Poison {
    int x, y, w, h;
    float value;
  };
  void set_debug_poison(std::vector<Poison> rects) { poison_ = std::move(rects); }
  // vct_bench: the cone-tracing passes' VCT_COUNT_SAMPLES variants (slower: atomics) on or off.
  void set_count_samples(bool on);
  bool count_samples() const { return count_samples_; }
  // vct_bench: the GPU's sustained rate of trilinear-mip textureLod from a 3D texture of
  // `dims` (the packed grid's: 6X x Y x Z) with `levels` mips in `format` (shaders/texel_rate.comp).
  struct TexelRate {
    double samples_per_s = 0.0, gpu_ms = 0.0;
    uint64_t samples = 0;
    bool wall_clock = false;  // timed by the wall clock (the GPU's timestamps did not bracket it)
  };
  TexelRate measure_texel_rate(glm::ivec3 dims, int levels, GLenum format);

 private:
  RenderResult render_frame(const Scene& scene, const Settings& settings, int width, int height,
                            uint32_t passes, bool half);
  // The image's clean-up on the GPU (shaders/resolve.comp): poison (tests), non-finite -> 0
  // counted, the float16 clamp for a half read-back.
  void resolve_image(int width, int height, bool half);
  // glReadPixels into the pixel-pack buffer, a fence, then one copy out of its mapping.
  void read_back(RenderResult& result, int width, int height, bool half);
  // Between passes: throws Cancelled when asked to (after waiting for the GPU, in stills).
  void checkpoint(bool wait_for_gpu);
  // Sizes, counts, memory and warnings of the frame into `result`.
  void fill_stats(RenderResult& result, int width, int height) const;
  // The HUD's text: per-pass GPU medians, frame time, voxel memory, scene, convergence.
  std::vector<std::string> hud_lines(const RenderResult& r) const;

  ShaderLibrary shaders_;
  GpuScene gpu_scene_;
  ShadowPass shadow_pass_;
  GeometryPass geometry_pass_;
  DeferredPass deferred_pass_;
  // Voxel cone tracing (spec 5.3.6): the grid's state, and the passes that build and read it.
  ComputePrograms compute_programs_;
  VoxelGi voxels_;
  VoxelizePass voxelize_pass_;
  VoxelInjectPass inject_pass_;
  VoxelFixupPass fixup_pass_;
  VoxelMipPass mip_pass_;
  VoxelBouncePass bounce_pass_;
  VoxelDebugPass voxel_debug_pass_;
  VoxelProbes probes_;
  EnvironmentMap environment_;  // the world's image, while the scene has one
  std::unique_ptr<HudPass> hud_pass_;  // built on first use
  double last_frame_ms_ = 0.0;         // CPU wall time of the previous render()
  std::atomic<bool> cancel_{false};
  GBuffer gbuffer_;
  ColorTarget color_;  // RGBA32F: the frame
  // The half-float read-back's copy of color_ (RGBA16F, written by the resolve pass): read back
  // in its own format, so that no driver converts float32 to float16 on the CPU (NVIDIA did:
  // 50 ms at 1920x1080 against 2 ms for float32, docs/performance.md).
  ColorTarget color_half_;
  GlBuffer frame_ubo_;
  GlFramebuffer debug_fbo_;
  GlProgram resolve_program_;
  GlBuffer nonfinite_counter_;
  // The brightest radiance the last voxelization or re-injection gave a voxel face beyond its
  // emittance format (VCT_SSBO_EMITTANCE_CLIP), read with the frame's pixels; its warning stays
  // while the voxels hold that light.
  GlBuffer emittance_clip_;
  bool emittance_clip_pending_ = false;
  float emittance_clip_peak_ = 0.0f;
  EmittanceMode emittance_clip_mode_ = EmittanceMode::Chdr;
  GlBuffer pack_buffer_;          // persistently mapped GL_PIXEL_PACK_BUFFER for the read-back
  size_t pack_bytes_ = 0;
  const void* pack_map_ = nullptr;
  std::vector<Poison> poison_;
  bool count_samples_ = false;
  GlBuffer sample_counts_;  // 3 passes x (diffuse, specular) x (lo, hi) uint
  GpuTimers timers_;
  size_t shadow_budget_override_ = 0;
  mutable size_t shadow_budget_queried_ = 0;
  size_t shadow_budget_learned_ = 0;  // lowered when an allocation within the budget still failed
  ShadowBudget shadow_plan_;          // the last frame's
};

}  // namespace vct
