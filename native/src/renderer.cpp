#include "renderer.h"

#include "host_pool.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <utility>

#include <unistd.h>

namespace vct {
namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The warning for voxel light beyond the emittance format; its words before the colon are the
// add-on's title for its own estimate (addon/export/scene.py Issues), which reports it instead
// when it named the light or emitter already.
std::string emittance_clip_warning(EmittanceMode mode, float peak) {
  const bool ldr = mode == EmittanceMode::Ldr;
  const double limit = ldr ? VCT_LDR_MAX : VCT_CHDR_MAX;
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "%s: voxel faces were lit up to %.3g (their indirect light is up to %.3g times too dark); use %s",
                ldr ? "Emittance LDR clips radiance above 1" : "Emittance Compressed HDR clips radiance above 127",
                static_cast<double>(peak), static_cast<double>(peak) / limit, ldr ? "Compressed HDR or HDR" : "HDR");
  return buf;
}

#ifndef GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX
#define GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX 0x9049
#endif
#ifndef GL_TEXTURE_FREE_MEMORY_ATI
#define GL_TEXTURE_FREE_MEMORY_ATI 0x87FC
#endif

// Free GPU memory as the driver reports it (NVX/ATI extensions); a software rasteriser's is the
// machine's available RAM; a driver that tells nothing is assumed to have 2 GiB free.
size_t free_gpu_memory() {
  GLint kib[4] = {0, 0, 0, 0};
  if (epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) {
    glGetIntegerv(GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX, kib);
  } else if (epoxy_has_gl_extension("GL_ATI_meminfo")) {
    glGetIntegerv(GL_TEXTURE_FREE_MEMORY_ATI, kib);  // [0]: total free in the pool, KiB
  } else {
    if (software_rasterizer()) {
      long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
      if (pages > 0 && page > 0) return static_cast<size_t>(pages) * static_cast<size_t>(page);
    }
  }
  while (glGetError() != GL_NO_ERROR) {
  }
  if (kib[0] > 0) return static_cast<size_t>(kib[0]) * 1024;
  return size_t{2} << 30;
}
}  // namespace

// memcpy of a large image out of the read-back mapping in up to 4 slices on threads of their own:
// one core copies ~10 GB/s, a 1080p float32 image is 33 MB.
static void parallel_copy(void* dst, const void* src, size_t bytes) {
  const size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const size_t slices = std::min<size_t>({4, cores, bytes / (size_t{4} << 20) + 1});
  if (slices <= 1) {
    std::memcpy(dst, src, bytes);
    return;
  }
  const size_t step = (bytes / slices + 63) & ~size_t{63};
  std::vector<std::thread> helpers;
  for (size_t i = 1; i < slices; ++i) {
    const size_t at = i * step;
    if (at >= bytes) break;
    helpers.emplace_back([=] {
      std::memcpy(static_cast<char*>(dst) + at, static_cast<const char*>(src) + at, std::min(step, bytes - at));
    });
  }
  std::memcpy(dst, src, std::min(step, bytes));
  for (std::thread& t : helpers) t.join();
}

size_t Renderer::shadow_memory_budget() const {
  if (shadow_budget_override_) return shadow_budget_override_;
  // Half of what is free when the renderer first asks: the voxel grids, G-buffer and textures
  // need the rest. Asked once, so that the plan does not change with what was allocated since.
  if (!shadow_budget_queried_) shadow_budget_queried_ = std::max<size_t>(free_gpu_memory() / 2, 16u << 20);
  return shadow_budget_queried_;
}

Renderer::Renderer()
    : shadow_pass_(shaders_),
      geometry_pass_(shaders_),
      deferred_pass_(shaders_),
      compute_programs_(shaders_),
      voxelize_pass_(shaders_, compute_programs_),
      inject_pass_(compute_programs_),
      fixup_pass_(compute_programs_),
      mip_pass_(compute_programs_),
      bounce_pass_(compute_programs_),
      voxel_debug_pass_(shaders_),
      probes_(compute_programs_),
      frame_ubo_(make_buffer(sizeof(interop::FrameUniforms), nullptr)),
      debug_fbo_(make_framebuffer()),
      resolve_program_(shaders_.build_program({{GL_COMPUTE_SHADER, "resolve.comp"}})),
      nonfinite_counter_(make_buffer(sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT)),
      emittance_clip_(make_buffer(sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT)) {
  // Reversed depth (spec 5.3.2): depth in [0, 1], near -> 1, compared with GL_GREATER.
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  check_gl("renderer setup");
}

std::map<std::string, std::string> Renderer::info() const {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return std::string(s ? reinterpret_cast<const char*>(s) : "");
  };
  GLint max3d = 0, max2d = 0, max_layers = 0;
  GLint64 max_ssbo = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max2d);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_ssbo);
  return {{"vendor", str(GL_VENDOR)},
          {"renderer", str(GL_RENDERER)},
          {"version", str(GL_VERSION)},
          {"glsl", str(GL_SHADING_LANGUAGE_VERSION)},
          {"max_3d_texture_size", std::to_string(max3d)},
          {"max_texture_size", std::to_string(max2d)},
          {"max_storage_block_size", std::to_string(max_ssbo)},
          {"max_array_texture_layers", std::to_string(max_layers)},
          {"shadow_memory_budget", std::to_string(shadow_memory_budget())},
          {"conservative_raster",
           (epoxy_has_gl_extension("GL_NV_conservative_raster") ||
            epoxy_has_gl_extension("GL_INTEL_conservative_rasterization"))
               ? "1"
               : "0"}};
}

void Renderer::fill_stats(RenderResult& result, int width, int height) const {
  result.width = width;
  result.height = height;
  result.timings_ms = timers_.last_ms();
  result.triangles = gpu_scene_.triangles;
  result.instances = gpu_scene_.instance_mesh.size();
  result.instances_culled = gpu_scene_.instances_culled;
  result.voxel_triangles = gpu_scene_.voxel_triangles;
  result.lights = gpu_scene_.lights.size();
  result.shadow_maps = static_cast<size_t>(shadow_pass_.layers());
  result.voxel_dims = voxels_.layout().dims;
  result.voxel_size = voxels_.layout().voxel_size;
  if (!voxels_.warning().empty()) result.warnings.push_back(voxels_.warning());
  if (!shadow_plan_.warning.empty()) result.warnings.push_back(shadow_plan_.warning);
  result.shadow_map_size = shadow_plan_.size;
  result.shadowless = shadow_plan_.shadowless;
  for (const auto& [name, bytes] : voxels_.memory_bytes()) result.memory_bytes["voxel_" + name] = bytes;
  result.memory_bytes.insert({{"vertices", gpu_scene_.vertex_bytes},
                         {"indices", gpu_scene_.index_bytes},
                         {"textures", gpu_scene_.texture_bytes},
                         {"shadow_maps", shadow_pass_.memory_bytes()},
                         {"gbuffer", gbuffer_.bytes},
                         {"output", static_cast<size_t>(width) * height * 16}});
  if (deferred_pass_.memory_bytes()) result.memory_bytes["indirect_subsampled"] = deferred_pass_.memory_bytes();
  if (deferred_pass_.near_field_bytes()) result.memory_bytes["near_field"] = deferred_pass_.near_field_bytes();
  if (environment_.memory_bytes()) result.memory_bytes["environment"] = environment_.memory_bytes();
  if (deferred_pass_.pass_bytes()) result.memory_bytes["render_passes"] = deferred_pass_.pass_bytes();
}

std::vector<std::string> Renderer::hud_lines(const RenderResult& r) const {
  char buf[160];
  std::vector<std::string> lines;
  auto add = [&](const char* fmt, auto... args) {
    std::snprintf(buf, sizeof(buf), fmt, args...);
    lines.emplace_back(buf);
  };
  add("VCT  %dx%d", r.width, r.height);
  add("frame %.1f ms (previous, CPU)", last_frame_ms_);
  add("#GPU ms (median of 32)");
  double total = 0.0;
  for (const auto& [pass, ms] : r.median_gpu_ms) {
    add("%-12s %8.2f", pass.c_str(), ms);
    total += ms;
  }
  add("%-12s %8.2f", "sum", total);
  add("#voxel memory (MiB)");
  for (const auto& [name, bytes] : r.memory_bytes)
    if (name.rfind("voxel_", 0) == 0) add("%-18s %6.2f", name.c_str() + 6, bytes / 1048576.0);
  add("#scene");
  add("triangles %zu  lights %zu  shadow maps %zu", r.triangles, r.lights, r.shadow_maps);
  add("grid %dx%dx%d", r.voxel_dims.x, r.voxel_dims.y, r.voxel_dims.z);
  add("bounces %d %s", r.bounces_done, r.converged ? "(converged)" : "(converging)");
  return lines;
}

void Renderer::checkpoint(bool wait_for_gpu) {
  if (wait_for_gpu) glFinish();  // the queued work has run: a cancel now stops what is left
  if (cancel_.load()) throw Cancelled();
}

const RenderPassInfo kRenderPasses[VCT_PASS_COUNT] = {
    {VCT_PASS_DEPTH, "depth", 1},
    {VCT_PASS_NORMAL, "normal", 3},
    {VCT_PASS_DIFFUSE_DIRECT, "diffuse_direct", 3},
    {VCT_PASS_DIFFUSE_INDIRECT, "diffuse_indirect", 3},
    {VCT_PASS_DIFFUSE_COLOR, "diffuse_color", 3},
    {VCT_PASS_GLOSSY_DIRECT, "glossy_direct", 3},
    {VCT_PASS_GLOSSY_INDIRECT, "glossy_indirect", 3},
    {VCT_PASS_GLOSSY_COLOR, "glossy_color", 3},
    {VCT_PASS_EMISSION, "emission", 3},
    {VCT_PASS_ENVIRONMENT, "environment", 3},
    {VCT_PASS_AO, "ao", 3},
};

uint32_t render_pass_mask(const std::vector<std::string>& names) {
  uint32_t mask = 0;
  for (const std::string& name : names) {
    const RenderPassInfo* found = nullptr;
    for (const RenderPassInfo& info : kRenderPasses)
      if (name == info.name) found = &info;
    if (!found) {
      std::string all;
      for (const RenderPassInfo& info : kRenderPasses) all += std::string(all.empty() ? "" : ", ") + info.name;
      throw std::invalid_argument("render: unknown render pass '" + name + "' (passes: " + all + ")");
    }
    mask |= 1u << found->id;
  }
  return mask;
}

RenderResult Renderer::render(const Scene& scene, const Settings& settings, int width, int height,
                              uint32_t passes, bool half) {
  cancel_.store(false);
  try {
    return render_frame(scene, settings, width, height, passes, half);
  } catch (const Cancelled&) {
    // Passes may have stopped half-way: nothing of this frame is reused.
    voxels_.invalidate();
    geometry_pass_.invalidate();
    deferred_pass_.invalidate();
    shadow_pass_.invalidate();
    timers_.resolve();
    throw;
  }
}

RenderResult Renderer::render_frame(const Scene& scene, const Settings& settings, int width, int height,
                                    uint32_t passes, bool half) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (width < 1 || height < 1 || width > max_size || height > max_size)
    throw std::invalid_argument("render: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside 1.." + std::to_string(max_size));
  validate(settings);
  validate(scene.camera);
  if (passes >= (1u << VCT_PASS_COUNT))
    throw std::invalid_argument("render: render pass bits outside the " + std::to_string(VCT_PASS_COUNT) + " passes");
  if (passes && settings.debug_view != DebugView::Full)
    throw std::invalid_argument("render: render passes need debug_view 'full'");
  RenderResult result;
  auto t0 = Clock::now();
  // Upload what changed: the meshes edited, the instance matrices moved, the materials
  // (everything for another scene object).
  if (gpu_scene_.sync(scene, settings)) {
    const GpuScene::Uploads& up = gpu_scene_.last_upload;
    result.uploaded = up.meshes > 0 || up.materials;
    result.mesh_uploads = up.meshes;
    result.uploaded_bytes = up.bytes;
    result.transform_updates = up.transforms;
    result.materials_uploaded = up.materials;
  }
  gpu_scene_.upload_lights(scene, settings);
  gpu_scene_.instances_culled = 0;
  environment_.update(scene);
  environment_.bind();
  // Shadow maps within the GPU's limits (plan_shadow_maps): smaller maps or fewer shadowed lights
  // instead of an allocation error. One that fails within the budget teaches a smaller budget.
  Settings shadow_settings = settings;
  {
    GLint max_layers = 0;
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
    for (;;) {
      size_t budget = shadow_memory_budget();
      if (shadow_budget_learned_) budget = std::min(budget, shadow_budget_learned_);
      shadow_plan_ = plan_shadow_maps(gpu_scene_.lights, scene.light_names, settings.shadow_map_size,
                                      max_layers, budget, gpu_scene_.bounds_lo, gpu_scene_.bounds_hi);
      if (shadow_pass_.allocate(shadow_plan_.size, static_cast<int>(shadow_plan_.frusta))) break;
      shadow_budget_learned_ = shadow_plan_.bytes() / 2;
    }
    if (shadow_plan_.size != settings.shadow_map_size || !shadow_plan_.shadowless.empty())
      apply_shadow_budget(gpu_scene_, shadow_plan_);
    shadow_settings.shadow_map_size = shadow_plan_.size;
  }
  glFinish();
  result.cpu_ms["upload"] = ms_since(t0);

  color_.ensure(GL_RGBA32F, width, height, "output allocation");
  gbuffer_.resize(width, height);

  // Frame constants.
  const Camera& cam = scene.camera;
  glm::mat4 proj = reversed_z_projection(cam.projection, cam.near_plane, cam.far_plane, cam.ortho);
  interop::FrameUniforms fu{};
  fu.view_proj = proj * cam.view;
  fu.inv_view_proj = glm::inverse(fu.view_proj);
  glm::mat4 cam_to_world = glm::inverse(cam.view);
  fu.camera_position = glm::vec4(glm::vec3(cam_to_world[3]), cam.ortho ? 1.0f : 0.0f);
  fu.camera_forward = glm::vec4(-glm::normalize(glm::vec3(cam_to_world[2])), 0.0f);
  fu.world_color = glm::vec4(glm::clamp(scene.world_color, 0.0f, 65504.0f),
                             settings.film_transparent ? 0.0f : 1.0f);
  fu.counts = glm::ivec4(static_cast<int>(gpu_scene_.lights.size()),
                         static_cast<int>(settings.shadow_filter),
                         static_cast<int>(settings.debug_view), settings.normal_mapping ? 1 : 0);
  glm::vec3 extent = gpu_scene_.bounds_hi - gpu_scene_.bounds_lo;
  fu.shadow_params = glm::vec4(settings.pcss_light_size_scale, glm::length(extent),
                               static_cast<float>(width), static_cast<float>(height));
  const int gi_subsample = settings.effective_gi_subsample(height);  // the gather's, at this size
  fu.gi = glm::ivec4(gi_subsample, static_cast<int>(passes), 0, 0);
  environment_.fill(scene, fu);
  glNamedBufferSubData(frame_ubo_.get(), 0, sizeof(fu), &fu);
  glBindBufferBase(GL_UNIFORM_BUFFER, VCT_UBO_FRAME, frame_ubo_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_MATERIALS, gpu_scene_.material_buffer.get());

  if (count_samples_) {
    glClearNamedBufferData(sample_counts_.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_SAMPLES, sample_counts_.get());
  }
  auto t1 = Clock::now();
  const uint64_t scene_key = (scene.id << 32) ^ scene.revision;  // geometry and materials
  // Stills wait for the GPU at each check so that a cancel stops the frame within a pass; the
  // viewport's short frames only look at the flag.
  const bool stills = !settings.progressive;
  auto timed = [this, stills](const char* pass, auto&& work) {
    timers_.begin(pass);
    work();
    timers_.end(pass);
    checkpoint(stills);
  };
  // The frame (spec Figure 5.2): shadow -> voxelize -> fix-up -> mips -> bounce -> geometry ->
  // deferred -> debug views. Each step runs only when what it depends on changed.
  timed("shadow", [&] { result.shadows_drawn = shadow_pass_.execute(gpu_scene_, shadow_settings, scene_key); });
  Settings voxel_settings = settings;  // what the GPU can do of it (VoxelGi::prepare)
  VoxelWork voxel_work = voxels_.prepare(gpu_scene_, voxel_settings, scene_key,
                                         glm::clamp(scene.world_color, 0.0f, 65504.0f),
                                         environment_.key(scene), voxelize_pass_.hardware_conservative());
  VoxelGrids& grids = voxels_.grids();
  if (voxel_work.voxelize || voxel_work.relight) {
    const GLuint zero = 0;
    glNamedBufferSubData(emittance_clip_.get(), 0, sizeof(zero), &zero);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_EMITTANCE_CLIP, emittance_clip_.get());
    emittance_clip_pending_ = grids.needs.radiance;
    emittance_clip_mode_ = voxel_settings.emittance_mode;
    if (!grids.needs.radiance) emittance_clip_peak_ = 0.0f;
    if (voxel_work.voxelize) {
      auto t_lod = Clock::now();
      gpu_scene_.prepare_voxel_lod(voxel_settings.voxel_lod_error * grids.layout.voxel_size);
      result.cpu_ms["voxel_lod"] = ms_since(t_lod);
      timed("voxelize", [&] { voxelize_pass_.execute(gpu_scene_, shadow_pass_, grids, voxel_settings); });
    }
    else
      timed("voxel_inject", [&] { inject_pass_.execute(gpu_scene_, shadow_pass_, grids, voxel_settings); });
    timed("voxel_fixup", [&] { fixup_pass_.execute(grids, voxel_work.target, voxel_work.zero_grid, voxel_settings); });
    timed("voxel_mips", [&] {
      if (grids.needs.radiance) mip_pass_.execute(grids.radiance[voxel_work.target].get(), false, grids.layout, voxels_.uniforms());
      if (grids.needs.opacity) mip_pass_.execute(grids.opacity.get(), true, grids.layout, voxels_.uniforms());
    });
    voxels_.voxelized(voxel_work);
  }
  int bounce_passes = voxels_.bounce_passes_now(voxel_work);
  if (bounce_passes > 0)
    timed("voxel_bounce", [&] {
      for (int i = 0; i < bounce_passes; ++i) {
        auto [from, to] = voxels_.next_bounce();
        bounce_pass_.execute(grids, from, to);
        mip_pass_.execute(grids.radiance[to].get(), false, grids.layout, voxels_.uniforms());
        voxels_.bounce_done(to);
        checkpoint(stills);
      }
    });
  voxels_.frame_done();
  result.voxelized = voxel_work.voxelize || voxel_work.relight || bounce_passes > 0;
  result.rasterized = voxel_work.voxelize;
  result.relit = voxel_work.relight;
  result.converged = voxels_.converged();
  result.bounces_done = voxels_.needs().radiance ? voxels_.bounces_done() : 0;
  voxels_.bind_for_tracing();
  timed("geometry", [&] {
    result.gbuffer_drawn = geometry_pass_.execute(gpu_scene_, gbuffer_, scene_key, fu.view_proj,
                                                  settings.normal_mapping);
  });
  // What the sub-sampled gather reads: the G-buffer (geometry, camera), the traced grid's
  // content, the voxel UBO (tracing settings) and the frame constants but the lights'.
  std::vector<uint8_t> gather_key;
  if (voxels_.needs().any) {
    interop::FrameUniforms masked = fu;
    masked.counts.x = masked.counts.y = 0;
    masked.shadow_params.x = 0.0f;
    const uint64_t ids[3] = {scene_key, static_cast<uint64_t>(gbuffer_.generation), voxels_.traced_revision()};
    const auto* a = reinterpret_cast<const uint8_t*>(ids);
    const auto* b = reinterpret_cast<const uint8_t*>(&masked);
    interop::VoxelUniforms vu = voxels_.uniforms().values();
    vu.pass = glm::ivec4(0);  // (which mip or bounce a voxel stage last wrote)
    const auto* c = reinterpret_cast<const uint8_t*>(&vu);
    gather_key.insert(gather_key.end(), a, a + sizeof(ids));
    gather_key.insert(gather_key.end(), b, b + sizeof(masked));
    gather_key.insert(gather_key.end(), c, c + sizeof(interop::VoxelUniforms));
    const std::vector<uint8_t> sky = environment_.key(scene);  // (which image: rotation and strength are in fu)
    gather_key.insert(gather_key.end(), sky.begin(), sky.end());
  }
  deferred_pass_.set_shadow_filter(fu.counts.y);
  deferred_pass_.set_gather(voxels_.needs().any);
  const bool near = voxels_.needs().any && (voxels_.uniforms().values().modes.z & VCT_GI_NEAR) != 0;
  if (near)
    timed("near_field", [&] {
      deferred_pass_.near_field(gbuffer_, true, width, height, gather_key, [&] { checkpoint(stills); });
    });
  else
    deferred_pass_.near_field(gbuffer_, false, width, height, gather_key, nullptr);
  timed("deferred", [&] {
    result.gathered = deferred_pass_.execute(gpu_scene_, gbuffer_, shadow_pass_, color_.texture.get(), width, height,
                                             voxels_.needs().any ? gi_subsample : 1, gather_key,
                                             [&] { checkpoint(stills); }, passes);
  });
  if ((passes & (1u << VCT_PASS_AO)) && !voxels_.needs().any)
    result.warnings.push_back("AO pass: no voxel grid is traced (global illumination off, or nothing to trace), "
                              "so the pass is white on surfaces");
  const bool voxel_view = settings.debug_view == DebugView::VoxelOpacity ||
                          settings.debug_view == DebugView::VoxelEmittance ||
                          settings.debug_view == DebugView::VoxelNormal;
  if (voxel_view && voxels_.needs().any)
    timed("voxel_debug", [&] {
      // Voxels drawn over the world colour with their own depth (the G-buffer's, cleared).
      glBindFramebuffer(GL_FRAMEBUFFER, debug_fbo_.get());
      glNamedFramebufferTexture(debug_fbo_.get(), GL_COLOR_ATTACHMENT0, color_.texture.get(), 0);
      glNamedFramebufferTexture(debug_fbo_.get(), GL_DEPTH_ATTACHMENT, gbuffer_.depth.get(), 0);
      glViewport(0, 0, width, height);
      const float far_depth = 0.0f;
      glm::vec4 bg = fu.world_color;
      glClearNamedFramebufferfv(debug_fbo_.get(), GL_COLOR, 0, &bg.x);
      glClearNamedFramebufferfv(debug_fbo_.get(), GL_DEPTH, 0, &far_depth);
      voxel_debug_pass_.execute(voxels_, settings);
      geometry_pass_.invalidate();  // its depth is the G-buffer's
    });
  // The non-finite clean-up runs on the GPU, timed with the frame's passes; after the HUD when
  // there is one (the HUD shows this frame's medians, so it draws after timers_.resolve()).
  if (!settings.hud) timed("resolve", [&] { resolve_image(width, height, half); });
  timers_.resolve();
  result.cpu_ms["passes"] = ms_since(t1);
  result.median_gpu_ms = timers_.median_ms();
  fill_stats(result, width, height);
  if (settings.hud) {
    // After resolve(): the medians include this frame; the HUD itself is not timed.
    if (!hud_pass_) hud_pass_ = std::make_unique<HudPass>(shaders_);
    hud_pass_->execute(color_.fbo.get(), width, height, hud_lines(result));
    if (!HudPass::available()) result.warnings.push_back("HUD: built without Dear ImGui");
    resolve_image(width, height, half);
  }

  auto t2 = Clock::now();
  result.width = width;
  result.height = height;
  read_back(result, width, height, half);
  if (emittance_clip_pending_) {  // (the read-back waited for the frame: no stall)
    GLuint bits = 0;
    glGetNamedBufferSubData(emittance_clip_.get(), 0, sizeof(bits), &bits);
    std::memcpy(&emittance_clip_peak_, &bits, sizeof(bits));
    emittance_clip_pending_ = false;
  }
  if (emittance_clip_peak_ > 0.0f && voxels_.needs().radiance)
    result.warnings.push_back(emittance_clip_warning(emittance_clip_mode_, emittance_clip_peak_));
  // The passes are finite already (deferred.comp's store_pass clamps them, as resolve.comp the image).
  for (const RenderPassInfo& info : kRenderPasses)
    if (passes & (1u << info.id)) result.passes[info.name] = deferred_pass_.read_pass(info.id, info.channels);
  result.cpu_ms["readback"] = ms_since(t2);
  if (count_samples_) {
    GLuint c[12] = {};
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(sample_counts_.get(), 0, sizeof(c), c);
    auto count = [&](int i) { return static_cast<uint64_t>(c[i]) | (static_cast<uint64_t>(c[i + 1]) << 32); };
    result.samples = {{"deferred_diffuse", count(0)}, {"deferred_specular", count(2)},
                      {"gather_diffuse", count(4)},   {"gather_specular", count(6)},
                      {"bounce", count(8) + count(10)}};
  }

  last_frame_ms_ = ms_since(t0);
  return result;
}

void Renderer::set_count_samples(bool on) {
  if (on == count_samples_) return;
  count_samples_ = on;
  const std::string defines = on ? "#define VCT_COUNT_SAMPLES\n" : "";
  deferred_pass_.set_defines(defines);
  bounce_pass_.set_defines(defines);
  if (on && !sample_counts_) sample_counts_ = make_buffer(12 * sizeof(GLuint), nullptr);
}

Renderer::TexelRate Renderer::measure_texel_rate(glm::ivec3 dims, int levels, GLenum format) {
  GlTexture tex = make_texture(GL_TEXTURE_3D);
  glTextureStorage3D(tex.get(), levels, format, dims.x, dims.y, dims.z);
  const float value[4] = {0.25f, 0.5f, 0.75f, 0.5f};
  for (int l = 0; l < levels; ++l) glClearTexImage(tex.get(), l, GL_RGBA, GL_FLOAT, value);
  GlSampler sampler = make_voxel_trace_sampler();
  GlProgram program(shaders_.build_program({{GL_COMPUTE_SHADER, "texel_rate.comp"}}));
  GlBuffer sink = make_buffer(64 * 16, nullptr);
  check_gl("texel rate setup");
  glUseProgram(program.get());
  glBindTextureUnit(0, tex.get());
  glBindSampler(0, sampler.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, sink.get());
  const int steps = 64;
  glUniform1i(0, steps);
  glUniform1f(1, static_cast<float>(levels - 1));
  GLuint q[2];
  glGenQueries(2, q);
  // Times one dispatch of groups^2 work groups: {GPU timestamps, wall clock around it with the
  // GPU idle before and after}.
  auto timed_dispatch = [&](int groups) {
    glFinish();
    auto t0 = Clock::now();
    glQueryCounter(q[0], GL_TIMESTAMP);
    glDispatchCompute(static_cast<GLuint>(groups), static_cast<GLuint>(groups), 1);
    glQueryCounter(q[1], GL_TIMESTAMP);
    GLuint64 a = 0, b = 0;
    glGetQueryObjectui64v(q[0], GL_QUERY_RESULT, &a);
    glGetQueryObjectui64v(q[1], GL_QUERY_RESULT, &b);
    glFinish();
    return std::pair<double, double>((b - a) * 1e-6, ms_since(t0));
  };
  timed_dispatch(8);  // warm-up (first use of the program and texture)
  // Grow the dispatch until it takes >= 20 ms by either clock; there the wall clock's own
  // overhead is small. llvmpipe runs compute outside its timestamps (they read ~0): where they
  // show less than half the wall time, the wall clock times the lone dispatch.
  int groups = 8;
  auto [gpu, wall] = timed_dispatch(groups);
  while (std::max(gpu, wall) < 20.0 && groups < 4096) {
    const double seen = std::max({gpu, wall, 1e-3});
    groups = std::min(4096, static_cast<int>(groups * std::clamp(std::sqrt(25.0 / seen), 1.2, 8.0)));
    std::tie(gpu, wall) = timed_dispatch(groups);
  }
  const bool use_wall = gpu < 0.5 * wall;
  double ms = use_wall ? wall : gpu;
  for (int i = 0; i < 2; ++i) {
    auto [g, w] = timed_dispatch(groups);
    ms = std::min(ms, use_wall ? w : g);
  }
  glDeleteQueries(2, q);
  glBindSampler(0, 0);
  check_gl("texel rate");
  TexelRate r;
  r.samples = static_cast<uint64_t>(groups) * groups * 64 * steps;
  r.gpu_ms = ms;
  r.samples_per_s = ms > 0.0 ? r.samples / (ms * 1e-3) : 0.0;
  r.wall_clock = use_wall;
  return r;
}

void ColorTarget::ensure(GLenum format, int w, int h, const char* what) {
  if (texture && w == width && h == height) return;
  texture = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(texture.get(), 1, format, w, h);
  fbo = make_framebuffer();
  glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT0, texture.get(), 0);
  width = w;
  height = h;
  check_gl(what);
}

void Renderer::resolve_image(int width, int height, bool half) {
  for (const Poison& p : poison_) {
    int x0 = std::clamp(p.x, 0, width), y0 = std::clamp(p.y, 0, height);
    int x1 = std::clamp(p.x + p.w, 0, width), y1 = std::clamp(p.y + p.h, 0, height);
    if (x1 <= x0 || y1 <= y0) continue;
    const float v[4] = {p.value, p.value, p.value, p.value};
    glClearTexSubImage(color_.texture.get(), 0, x0, y0, 0, x1 - x0, y1 - y0, 1, GL_RGBA, GL_FLOAT, v);
  }
  const GLuint zero = 0;
  glNamedBufferSubData(nonfinite_counter_.get(), 0, sizeof(zero), &zero);
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
  if (half) color_half_.ensure(GL_RGBA16F, width, height, "half-float output allocation");
  glUseProgram(resolve_program_.get());
  glUniform1i(0, half ? 1 : 0);
  glBindImageTexture(0, color_.texture.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
  if (half) glBindImageTexture(1, color_half_.texture.get(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_NONFINITE, nonfinite_counter_.get());
  glDispatchCompute(static_cast<GLuint>((width + 7) / 8), static_cast<GLuint>((height + 7) / 8), 1);
  glMemoryBarrier(GL_PIXEL_BUFFER_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                  GL_BUFFER_UPDATE_BARRIER_BIT);
  check_gl("resolve");
}

void Renderer::read_back(RenderResult& result, int width, int height, bool half) {
  const size_t count = static_cast<size_t>(width) * height * 4;
  const size_t bytes = count * (half ? sizeof(uint16_t) : sizeof(float));
  if (bytes > pack_bytes_ || bytes < pack_bytes_ / 4) {  // grows, and shrinks after a much larger frame
    pack_buffer_.reset();
    pack_map_ = nullptr;
    pack_bytes_ = 0;
    const GLbitfield flags = GL_MAP_READ_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT | GL_CLIENT_STORAGE_BIT;
    GlBuffer buf;
    GLuint id = 0;
    glCreateBuffers(1, &id);
    buf.reset(id);
    glNamedBufferStorage(id, static_cast<GLsizeiptr>(bytes), nullptr, flags);
    check_gl("read-back buffer");
    pack_map_ = glMapNamedBufferRange(id, 0, static_cast<GLsizeiptr>(bytes),
                                      GL_MAP_READ_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT);
    if (!pack_map_) throw std::runtime_error("read back: cannot map the pixel-pack buffer");
    pack_buffer_ = std::move(buf);
    pack_bytes_ = bytes;
  }
  GLuint fbo = half ? color_half_.fbo.get() : color_.fbo.get();
  glNamedFramebufferReadBuffer(fbo, GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffer_.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width, height, GL_RGBA, half ? GL_HALF_FLOAT : GL_FLOAT, nullptr);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  GLsync fence = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  check_gl("read back");
  for (GLbitfield flags = GL_SYNC_FLUSH_COMMANDS_BIT;; flags = 0) {
    GLenum r = glClientWaitSync(fence, flags, 1000000000ull);
    if (r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED) break;
    if (r == GL_WAIT_FAILED) {
      glDeleteSync(fence);
      throw std::runtime_error("read back: waiting for the GPU failed");
    }
  }
  glDeleteSync(fence);
  if (half) {
    result.rgba_half = HostPool<uint16_t>::instance().take(count);
    parallel_copy(result.rgba_half.data(), pack_map_, bytes);
  } else {
    result.rgba = HostPool<float>::instance().take(count);
    parallel_copy(result.rgba.data(), pack_map_, bytes);
  }
  GLuint bad = 0;
  glGetNamedBufferSubData(nonfinite_counter_.get(), 0, sizeof(bad), &bad);
  result.nonfinite_pixels = bad;
}

}  // namespace vct
