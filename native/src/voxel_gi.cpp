#include "voxel_gi.h"

#include <algorithm>
#include <cstdio>

#include "passes.h"

namespace vct {
namespace {
template <class T>
void append(std::vector<uint8_t>& key, const T& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  key.insert(key.end(), p, p + sizeof(T));
}
}  // namespace

// ---- BounceSchedule ----

void BounceSchedule::reset() {
  display_ = chain_ = -1;
  chain_bounces_ = 0;
  complete_ = false;
}

void BounceSchedule::configure(int grids, int target_bounces, bool progressive) {
  grids_ = grids;
  target_ = std::max(target_bounces, 1);
  progressive_ = progressive;
}

int BounceSchedule::free_grid() const {
  for (int i = 0; i < grids_; ++i)
    if (i != display_ && i != chain_) return i;
  // Two grids (final render): the one that is not the chain's head.
  for (int i = 0; i < grids_; ++i)
    if (i != chain_) return i;
  return 0;
}

int BounceSchedule::voxelize_target() const {
  // Progressive: into a grid that is not on display, so the last result stays visible.
  return progressive_ && grids_ >= 3 && display_ >= 0 ? free_grid() : 0;
}

void BounceSchedule::voxelized(int target) {
  chain_ = target;
  chain_bounces_ = 1;
  // Until a complete result exists, show the chain as it grows.
  if (display_ < 0 || !complete_ || target_ == 1) {
    display_ = chain_;
    complete_ = target_ == 1;
  }
}

int BounceSchedule::passes_now(bool voxelized_this_frame) const {
  if (grids_ < 2 || chain_ < 0 || chain_bounces_ >= target_) return 0;
  if (progressive_) return voxelized_this_frame ? 0 : 1;
  return target_ - chain_bounces_;
}

std::pair<int, int> BounceSchedule::next_pass() const { return {chain_, free_grid()}; }

void BounceSchedule::pass_done(int to) {
  chain_ = to;
  ++chain_bounces_;
  if (!complete_) display_ = chain_;
}

void BounceSchedule::frame_done() {
  if (chain_ >= 0 && chain_bounces_ >= target_) {
    display_ = chain_;
    complete_ = true;
  }
}

// ---- VoxelGi ----

namespace {
// An animation's grid: its longest axis padded by 9 % of the scene's length on each side.
constexpr float kAnimationPad = 0.0905f;

// Whether an animation keeps the grid `kept` rather than the still's fit `fresh` of [lo, hi]:
// the same resolution, the bounds inside it, and voxels at most 30 % coarser (a scene that shrank
// that much gets finer voxels again).
bool keeps(const VoxelGridLayout& kept, const VoxelGridLayout& fresh, const glm::vec3& lo,
           const glm::vec3& hi) {
  auto longest = [](const glm::ivec3& d) { return std::max(d.x, std::max(d.y, d.z)); };
  if (longest(kept.dims) != longest(fresh.dims)) return false;
  if (kept.voxel_size > fresh.voxel_size * 1.3f) return false;
  glm::vec3 klo = kept.origin, khi = kept.origin + kept.extent();
  float eps = 1e-5f * kept.voxel_size;
  return glm::all(glm::greaterThanEqual(glm::min(lo, hi), klo - eps)) &&
         glm::all(glm::lessThanEqual(glm::max(lo, hi), khi + eps));
}
}  // namespace

VoxelGi::VoxelGi() : trace_sampler_(make_voxel_trace_sampler()) {}

VoxelWork VoxelGi::prepare(const GpuScene& scene, Settings& s, uint64_t scene_key,
                           const glm::vec3& world_color, const std::vector<uint8_t>& sky_key,
                           bool hw_conservative) {
  VoxelWork work;
  VoxelNeeds n = VoxelNeeds::of(s);
  needs_ = n;
  warning_.clear();
  if (!n.any || !scene.has_geometry) {
    needs_ = VoxelNeeds{};  // nothing to voxelize: nothing to converge either
    grids_.release();  // nothing the settings need stays allocated
    schedule_.reset();
    invalidate();
    traced_ = 0;
    ++traced_revision_;
    return work;
  }
  glm::vec3 lo = s.grid_override ? s.grid_min : scene.grid_lo;
  glm::vec3 hi = s.grid_override ? s.grid_max : scene.grid_hi;
  if (!s.grid_override && scene.outlier_area > 0.0f) {
    char buf[320];
    std::snprintf(buf, sizeof(buf),
                  "geometry far from the rest of the scene (%.2g %% of its surface, up to %.3g m away) lies "
                  "outside the voxel grid and gets no indirect light: the grid covers the rest; use a "
                  "Manual Grid to choose",
                  100.0 * scene.outlier_area, scene.outlier_distance);
    warning_ = buf;
  }
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  VoxelGridLayout g = fit_voxel_grid(lo, hi, s.voxel_resolution, max3d, &warning_);
  // A Manual Grid may be larger than the scene: the content box is the part the scene covers.
  if (s.grid_override) set_content(g, glm::max(lo, scene.bounds_lo), glm::min(hi, scene.bounds_hi));
  if (s.animation_grid && !s.grid_override) {
    if (s.keep_grid && kept_.voxel_size > 0.0f && keeps(kept_, g, lo, hi)) {
      g.dims = kept_.dims;
      g.origin = kept_.origin;
      g.voxel_size = kept_.voxel_size;
      g.levels = kept_.levels;
    } else {
      glm::vec3 size = glm::abs(hi - lo), pad(0.0f);
      int a = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
      pad[a] = kAnimationPad * size[a];
      g = fit_voxel_grid(glm::min(lo, hi) - pad, glm::max(lo, hi) + pad, s.voxel_resolution, max3d, nullptr);
    }
    set_content(g, lo, hi);
  }
  if (s.raster_mode == RasterMode::Hardware && !hw_conservative) {
    if (!warning_.empty()) warning_ += "; ";
    warning_ += "hardware conservative rasterization is not available here: using software";
  }
  if (s.emittance_mode == EmittanceMode::Hdr && n.radiance) {
    // HDR's fixed-point sums are one storage buffer, 28 B per voxel face; past the GPU's limit
    // (128 MiB on llvmpipe: a 128^3 grid) shaders cannot address it (llvmpipe crashed at 256^3).
    GLint64 max_block = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
    double bytes = 6.0 * g.dims.x * g.dims.y * g.dims.z * VCT_HDR_WORDS * 4.0;
    if (max_block > 0 && bytes > static_cast<double>(max_block)) {
      s.emittance_mode = EmittanceMode::Chdr;
      if (!warning_.empty()) warning_ += "; ";
      warning_ += "HDR emittance needs " + std::to_string(static_cast<long long>(bytes / 1048576.0)) +
                  " MiB in one storage buffer at this voxel resolution, more than this GPU allows (" +
                  std::to_string(static_cast<long long>(max_block / 1048576)) + " MiB): using CHDR";
    }
  }
  int generation = grids_.generation;
  std::string oom = allocate_with_fallback(grids_, g, lo, hi, max3d, s, n);
  if (!oom.empty()) warning_ += (warning_.empty() ? "" : "; ") + oom;
  if (grids_.generation != generation) {  // new textures: their content is undefined
    schedule_.reset();
    invalidate();
  }
  g = grids_.layout;
  kept_ = s.animation_grid && !s.grid_override ? g : VoxelGridLayout{};
  ubo_.set(s, grids_, hw_conservative);
  schedule_.configure(grids_.grid_count, s.bounces, s.progressive);
  world_color_ = world_color;

  std::vector<uint8_t> geometry, light;
  append(geometry, scene_key);
  append(geometry, g.dims);
  append(geometry, g.origin);
  append(geometry, g.voxel_size);
  append(geometry, s.voxel_lod_error);
  for (auto v : {static_cast<int>(s.emittance_mode), static_cast<int>(s.raster_mode),
                 static_cast<int>(n.radiance), static_cast<int>(n.opacity), static_cast<int>(n.bounce),
                 static_cast<int>(n.normals), static_cast<int>(n.relight)})
    append(geometry, v);
  light.insert(light.end(), reinterpret_cast<const uint8_t*>(scene.lights.data()),
               reinterpret_cast<const uint8_t*>(scene.lights.data() + scene.lights.size()));
  for (auto v : {s.bounces, s.diffuse_cones, s.shadow_map_size, static_cast<int>(s.shadow_filter)})
    append(light, v);
  for (auto v : {s.step_scale, s.opacity_threshold, s.mip_bias, s.max_distance, s.shadow_bias_constant,
                 s.shadow_bias_normal})
    append(light, v);
  append(light, world_color);
  light.insert(light.end(), sky_key.begin(), sky_key.end());  // the environment image bounces too
  if (geometry != geometry_key_) {
    work.voxelize = true;
  } else if (light != light_key_) {
    // Only what the light side feeds changed: re-inject into the kept voxels where they are
    // kept, else voxelize again. (AO-only grids hold no light: nothing to redo.)
    work.relight = n.radiance && grids_.needs.relight;
    work.voxelize = n.radiance && !grids_.needs.relight;
  }
  if (work.voxelize || work.relight) {
    work.target = n.radiance ? schedule_.voxelize_target() : 0;
    // The grid the first bounce pass will write: not the target, and (progressive) not the one on
    // display, which stays as it is.
    for (int i = 0; i < grids_.grid_count && work.zero_grid < 0; ++i)
      if (i != work.target && (grids_.grid_count == 2 || i != schedule_.display())) work.zero_grid = i;
  }
  geometry_key_ = std::move(geometry);
  light_key_ = std::move(light);
  return work;
}

void VoxelGi::voxelized(const VoxelWork& work) {
  written_ |= needs_.radiance ? 1u << work.target : ~0u;
  if (needs_.radiance) schedule_.voxelized(work.target);
}

int VoxelGi::bounce_passes_now(const VoxelWork& work) const {
  // (a re-injection counts as a voxelization: the frame that shows the edit first stays short)
  return needs_.radiance && needs_.bounce ? schedule_.passes_now(work.voxelize || work.relight) : 0;
}

void VoxelGi::frame_done() {
  if (!needs_.any || !grids_) return;
  if (needs_.radiance) schedule_.frame_done();
  GLuint traced = needs_.radiance ? grids_.radiance[schedule_.display()].get() : grids_.opacity.get();
  bool display_written = needs_.radiance ? (written_ >> schedule_.display()) & 1u : written_ != 0;
  if (traced != traced_ || display_written) ++traced_revision_;
  traced_ = traced;
  written_ = 0;
  check_gl("voxel passes");
}

void VoxelGi::bind_for_tracing() const {
  ubo_.bind();
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, needs_.radiance ? traced_ : 0);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, trace_sampler_.get());
  glBindTextureUnit(VCT_TEX_VOXEL_OPACITY, needs_.opacity ? traced_ : 0);
  glBindSampler(VCT_TEX_VOXEL_OPACITY, trace_sampler_.get());
}

}  // namespace vct
