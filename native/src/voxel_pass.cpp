#include "voxel_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "gpu_timer.h"

namespace vct {
namespace {

constexpr float kHdrScale = 134217728.0f;  // 2^27: 64-bit sums hold 2^20 fragments of 65504

GLuint groups(int n, int size) { return static_cast<GLuint>((n + size - 1) / size); }

GlTexture make_3d(GLenum format, glm::ivec3 size, int levels) {
  GLuint id = 0;
  glGenTextures(1, &id);  // a generated (not created) name may later become a view's parent
  glBindTexture(GL_TEXTURE_3D, id);
  glTexStorage3D(GL_TEXTURE_3D, levels, format, size.x, size.y, size.z);
  glBindTexture(GL_TEXTURE_3D, 0);
  return GlTexture(id);
}

GlTexture make_view(const GlTexture& parent, GLenum format) {
  GLuint id = 0;
  glGenTextures(1, &id);
  glTextureView(id, GL_TEXTURE_3D, parent.get(), format, 0, 1, 0, 1);
  return GlTexture(id);
}

size_t bytes_3d(glm::ivec3 size, int levels, size_t texel) {
  size_t total = 0;
  for (int l = 0; l < levels; ++l) {
    glm::ivec3 d = glm::max(size >> l, glm::ivec3(1));
    total += static_cast<size_t>(d.x) * d.y * d.z * texel;
  }
  return total;
}

template <class T>
void append(std::vector<uint8_t>& key, const T& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  key.insert(key.end(), p, p + sizeof(T));
}

}  // namespace

VoxelPass::VoxelPass(const ShaderLibrary& shaders)
    : shaders_(shaders),
      voxelize_program_(shaders.build_program({{GL_VERTEX_SHADER, "voxelize.vert"},
                                               {GL_GEOMETRY_SHADER, "voxelize.geom"},
                                               {GL_FRAGMENT_SHADER, "voxelize.frag"}})),
      debug_program_(shaders.build_program({{GL_VERTEX_SHADER, "voxel_debug.vert"},
                                            {GL_GEOMETRY_SHADER, "voxel_debug.geom"},
                                            {GL_FRAGMENT_SHADER, "voxel_debug.frag"}})),
      ubo_(make_buffer(sizeof(interop::VoxelUniforms), nullptr)),
      empty_fbo_(make_framebuffer()),
      trace_sampler_(make_sampler()) {
  glSamplerParameteri(trace_sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
  glSamplerParameteri(trace_sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glSamplerParameteri(trace_sampler_.get(), w, GL_CLAMP_TO_EDGE);
  hw_conservative_ = epoxy_has_gl_extension("GL_NV_conservative_raster");
  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  empty_vao_.reset(vao);
}

GLuint VoxelPass::program(const std::string& file, const std::string& defines) {
  std::string key = file + "|" + defines;
  auto it = programs_.find(key);
  if (it == programs_.end())
    it = programs_.emplace(key, GlProgram(shaders_.build_program({{GL_COMPUTE_SHADER, file}}, defines))).first;
  return it->second.get();
}

VoxelPass::Needs VoxelPass::needs_of(const Settings& s) {
  Needs n;
  if (!s.gi) return n;
  bool voxel_view = s.debug_view == DebugView::VoxelOpacity || s.debug_view == DebugView::VoxelEmittance ||
                    s.debug_view == DebugView::VoxelNormal;
  bool indirect_view = s.debug_view == DebugView::IndirectDiffuse || s.debug_view == DebugView::IndirectSpecular;
  n.radiance = ((s.indirect_diffuse || s.indirect_specular) && s.bounces >= 1) || indirect_view ||
               s.debug_view == DebugView::VoxelEmittance || s.debug_view == DebugView::VoxelNormal;
  n.opacity = !n.radiance && (s.ambient_occlusion || s.debug_view == DebugView::AmbientOcclusion || voxel_view);
  n.bounce = n.radiance && s.bounces >= 2;
  n.normals = n.bounce || s.debug_view == DebugView::VoxelNormal;
  n.any = n.radiance || n.opacity;
  return n;
}

void VoxelPass::allocate(const VoxelGridLayout& g, const Settings& s, const Needs& n) {
  bool same = allocated_ && layout_.dims == g.dims && layout_.levels == g.levels &&
              needs_.radiance == n.radiance && needs_.opacity == n.opacity && needs_.bounce == n.bounce &&
              needs_.normals == n.normals &&
              allocated_settings_.emittance_mode == s.emittance_mode &&
              (!n.bounce || allocated_settings_.progressive == s.progressive);
  layout_ = g;
  if (same) return;
  release();
  const glm::ivec3 packed(6 * g.dims.x, g.dims.y, g.dims.z);
  if (n.radiance) {
    // Traced grids are RGBA16F in every emittance mode: their mips hold extinction, which 8 bits
    // cannot carry (docs/gi.md). LDR and CHDR voxelize into an R32UI texture of mip 0.
    int grids = n.bounce ? (s.progressive ? 3 : 2) : 1;
    for (int i = 0; i < grids; ++i) grids_[i] = make_3d(GL_RGBA16F, packed, g.levels);
    memory_["radiance"] = bytes_3d(packed, g.levels, 8);
    if (grids > 1) memory_["radiance_bounce"] = (grids - 1) * bytes_3d(packed, g.levels, 8);
    if (s.emittance_mode != EmittanceMode::Hdr) {
      packed_emittance_ = make_3d(GL_R32UI, packed, 1);
      memory_[s.emittance_mode == EmittanceMode::Ldr ? "emittance_ldr" : "emittance_chdr"] = bytes_3d(packed, 1, 4);
    }
    if (s.emittance_mode == EmittanceMode::Hdr) {
      hdr_bytes_ = static_cast<size_t>(packed.x) * packed.y * packed.z * VCT_HDR_WORDS * 4;
      hdr_sums_ = make_buffer(hdr_bytes_, nullptr);
      memory_["emittance_hdr_sums"] = hdr_bytes_;
    }
    if (n.normals) {
      direct_ = make_3d(GL_RGBA16F, packed, 1);
      memory_["direct"] = bytes_3d(packed, 1, 8);
      normal_ = make_3d(GL_RGBA8, packed, 1);
      normal_view_ = make_view(normal_, GL_R32UI);
      memory_["normal"] = bytes_3d(packed, 1, 4);
      albedo_ = make_3d(GL_RGBA8, packed, 1);
      albedo_view_ = make_view(albedo_, GL_R32UI);
      memory_["albedo"] = bytes_3d(packed, 1, 4);
    }
  }
  if (n.radiance || n.opacity) {
    // Summed surface coverage per face (fixed point), turned into opacity by the fix-up.
    coverage_ = make_3d(GL_R32UI, packed, 1);
    memory_["coverage"] = bytes_3d(packed, 1, 4);
  }
  if (n.opacity) {
    opacity_ = make_3d(GL_R16F, packed, g.levels);
    // Sample it as (0, 0, 0, opacity), like the radiance grid's alpha.
    const GLint swizzle[4] = {GL_ZERO, GL_ZERO, GL_ZERO, GL_RED};
    glTextureParameteriv(opacity_.get(), GL_TEXTURE_SWIZZLE_RGBA, swizzle);
    memory_["opacity"] = bytes_3d(packed, g.levels, 2);
  }
  check_gl("voxel grid allocation");  // GL_OUT_OF_MEMORY surfaces here
  needs_ = n;
  allocated_settings_ = s;
  allocated_ = true;
  key_.clear();
}

void VoxelPass::upload_uniforms(const Settings& s, int pass_value) {
  interop::VoxelUniforms u{};
  u.dims = glm::ivec4(layout_.dims, layout_.levels);
  u.origin_voxel = glm::vec4(layout_.origin, layout_.voxel_size);
  glm::vec3 e = layout_.extent();
  float longest = std::max(e.x, std::max(e.y, e.z));
  u.extent = glm::vec4(e, 1.0f / longest);
  int flags = VCT_GI_ON;
  if (s.indirect_diffuse) flags |= VCT_GI_DIFFUSE;
  if (s.indirect_specular) flags |= VCT_GI_SPECULAR;
  if (s.ambient_occlusion) flags |= VCT_GI_AO;
  if (needs_.radiance) flags |= VCT_GI_RADIANCE;
  if (needs_.normals) flags |= VCT_GI_NORMALS;
  RasterMode raster = s.raster_mode;
  if (raster == RasterMode::Hardware && !hw_conservative_) raster = RasterMode::Software;
  u.modes = glm::ivec4(static_cast<int>(s.emittance_mode), static_cast<int>(raster), flags, s.diffuse_cones);
  u.trace = glm::vec4(s.step_scale, s.opacity_threshold, s.mip_bias, s.max_distance * longest);
  u.trace2 = glm::vec4(s.specular_aperture_max, s.ao_distance_scale * longest, kHdrScale,
                       static_cast<float>(s.voxel_debug_mip));
  u.pass = glm::ivec4(pass_value, 6, 0, 0);
  uniforms_ = u;
  glNamedBufferSubData(ubo_.get(), 0, sizeof(u), &u);
  glBindBufferBase(GL_UNIFORM_BUFFER, VCT_UBO_VOXEL, ubo_.get());
}

void VoxelPass::release() {
  for (auto& t : grids_) t.reset();
  display_ = chain_ = -1;
  chain_bounces_ = 0;
  display_complete_ = false;
  packed_emittance_.reset(); opacity_.reset(); coverage_.reset();
  direct_.reset(); normal_.reset(); normal_view_.reset(); albedo_.reset(); albedo_view_.reset();
  hdr_sums_.reset();
  memory_.clear();
  allocated_ = false;
  traced_ = 0;
  key_.clear();
}

bool VoxelPass::update(const GpuScene& scene, const ShadowPass& shadows, const Settings& s,
                       uint64_t scene_key, const glm::vec3& world_color, GpuTimers& timers) {
  Needs n = needs_of(s);
  if (!n.any || !scene.has_geometry) {
    release();  // nothing the settings need stays allocated
    needs_ = n;
    return false;
  }
  glm::vec3 lo = s.grid_override ? s.grid_min : scene.bounds_lo;
  glm::vec3 hi = s.grid_override ? s.grid_max : scene.bounds_hi;
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  warning_.clear();
  VoxelGridLayout g = fit_voxel_grid(lo, hi, s.voxel_resolution, max3d, &warning_);
  if (s.raster_mode == RasterMode::Hardware && !hw_conservative_) {
    if (!warning_.empty()) warning_ += "; ";
    warning_ += "hardware conservative rasterization is not available here: using software";
  }
  // The voxel data depends on geometry, materials, lights, the grid and the voxel settings.
  std::vector<uint8_t> key;
  append(key, scene_key);
  key.insert(key.end(), reinterpret_cast<const uint8_t*>(scene.lights.data()),
             reinterpret_cast<const uint8_t*>(scene.lights.data() + scene.lights.size()));
  append(key, g.dims);
  append(key, g.origin);
  append(key, g.voxel_size);
  for (auto v : {static_cast<int>(s.emittance_mode), static_cast<int>(s.raster_mode), s.bounces,
                 s.diffuse_cones, s.shadow_map_size, static_cast<int>(s.shadow_filter),
                 static_cast<int>(n.radiance), static_cast<int>(n.opacity), static_cast<int>(n.bounce),
                 static_cast<int>(n.normals)})
    append(key, v);
  for (auto v : {s.step_scale, s.opacity_threshold, s.mip_bias, s.max_distance, s.shadow_bias_constant,
                 s.shadow_bias_normal})
    append(key, v);
  append(key, world_color);
  world_color_ = world_color;

  // Out of GPU memory: halve the grid until it fits, and say so.
  for (;;) {
    try {
      allocate(g, s, n);
      break;
    } catch (const std::runtime_error& e) {
      release();
      while (glGetError() != GL_NO_ERROR) {
      }
      int longest = std::max(g.dims.x, std::max(g.dims.y, g.dims.z));
      if (longest <= 16 || std::string(e.what()).find("OUT_OF_MEMORY") == std::string::npos) throw;
      g = fit_voxel_grid(lo, hi, longest / 2, max3d, nullptr);
      if (!warning_.empty()) warning_ += "; ";
      warning_ += "out of GPU memory for the voxel grid: using " + std::to_string(longest / 2);
    }
  }
  upload_uniforms(s, 0);
  target_bounces_ = std::max(s.bounces, 1);
  progressive_ = s.progressive;
  bool changed = key != key_;
  if (changed) {
    // Voxelize into a grid that is not on display (progressive) or into grid 0.
    int target = 0;
    if (n.radiance && progressive_ && n.bounce && display_ >= 0) target = free_grid();
    timers.begin("voxelize");
    voxelize(scene, shadows, s, target);
    timers.end("voxelize");
    timers.begin("voxel_fixup");
    fixup(s, target);
    timers.end("voxel_fixup");
    timers.begin("voxel_mips");
    if (n.radiance) build_mips(grids_[target].get(), false);
    if (n.opacity) build_mips(opacity_.get(), true);
    timers.end("voxel_mips");
    key_ = std::move(key);
    if (n.radiance) {
      chain_ = target;
      chain_bounces_ = 1;
      // Until a complete result exists, show the chain as it grows.
      if (display_ < 0 || !display_complete_ || target_bounces_ == 1) {
        display_ = chain_;
        display_complete_ = target_bounces_ == 1;
      }
    }
  }
  // Progressive: voxelization and bounce passes never share a frame (spec 7.1, Figure 5.24).
  if (n.radiance && n.bounce && chain_bounces_ < target_bounces_ && !(progressive_ && changed)) {
    timers.begin("voxel_bounce");
    // Final renders: every bounce now. Progressive: one bounce pass per frame.
    do {
      int to = free_grid();
      bounce(s, grids_[chain_].get(), grids_[to].get());
      build_mips(grids_[to].get(), false);
      chain_ = to;
      ++chain_bounces_;
      if (!display_complete_) display_ = chain_;
    } while (!progressive_ && chain_bounces_ < target_bounces_);
    if (chain_bounces_ >= target_bounces_) {
      display_ = chain_;
      display_complete_ = true;
    }
    timers.end("voxel_bounce");
    changed = true;
  }
  traced_ = n.radiance ? grids_[display_].get() : opacity_.get();
  check_gl("voxel passes");
  return changed;
}

int VoxelPass::free_grid() const {
  for (int i = 0; i < 3; ++i)
    if (grids_[i] && i != display_ && i != chain_) return i;
  // Two grids (final render): the one that is not the chain's head.
  for (int i = 0; i < 3; ++i)
    if (grids_[i] && i != chain_) return i;
  return 0;
}

void VoxelPass::voxelize(const GpuScene& scene, const ShadowPass& shadows, const Settings& s, int target) {
  const GLuint zero = 0;
  if (coverage_) glClearTexImage(coverage_.get(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  if (needs_.radiance) glClearTexImage(grids_[target].get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, &zero);
  if (packed_emittance_) glClearTexImage(packed_emittance_.get(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  if (normal_) glClearTexImage(normal_.get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, &zero);
  if (albedo_) glClearTexImage(albedo_.get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, &zero);
  if (hdr_sums_) glClearNamedBufferData(hdr_sums_.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);

  glBindImageTexture(VCT_IMG_COVERAGE, coverage_.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (packed_emittance_)
    glBindImageTexture(VCT_IMG_EMITTANCE, packed_emittance_.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (normal_view_)
    glBindImageTexture(VCT_IMG_NORMAL, normal_view_.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (albedo_view_)
    glBindImageTexture(VCT_IMG_ALBEDO, albedo_view_.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (hdr_sums_) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_HDR_SUMS, hdr_sums_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_LIGHTS, scene.light_buffer.get());
  shadows.bind_for_sampling();

  const glm::ivec3 d = layout_.dims;
  int side = std::max(d.x, std::max(d.y, d.z));
  glNamedFramebufferParameteri(empty_fbo_.get(), GL_FRAMEBUFFER_DEFAULT_WIDTH, side);
  glNamedFramebufferParameteri(empty_fbo_.get(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, side);
  glBindFramebuffer(GL_FRAMEBUFFER, empty_fbo_.get());
  // One viewport per dominant axis (spec 5.3.6.2): X -> (Y, Z), Y -> (Z, X), Z -> (X, Y).
  glViewportIndexedf(0, 0, 0, static_cast<float>(d.y), static_cast<float>(d.z));
  glViewportIndexedf(1, 0, 0, static_cast<float>(d.z), static_cast<float>(d.x));
  glViewportIndexedf(2, 0, 0, static_cast<float>(d.x), static_cast<float>(d.y));
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  bool hw = s.raster_mode == RasterMode::Hardware && hw_conservative_;
  if (hw) glEnable(GL_CONSERVATIVE_RASTERIZATION_NV);
  glUseProgram(voxelize_program_.get());
  scene.draw_all(true, 0);  // one draw per material
  if (hw) glDisable(GL_CONSERVATIVE_RASTERIZATION_NV);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                  GL_SHADER_STORAGE_BARRIER_BIT);
  glBindSampler(VCT_TEX_SHADOW_COMPARE, 0);
  glBindSampler(VCT_TEX_SHADOW_DEPTH, 0);
}

void VoxelPass::fixup(const Settings& s, int target) {
  glBindImageTexture(VCT_IMG_COVERAGE, coverage_.get(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
  const glm::ivec3 d = layout_.dims;
  if (needs_.opacity) {  // AO-only: coverage -> the opacity grid's mip 0
    glUseProgram(program("voxel_fixup.comp", "#define VCT_FIXUP_OPACITY\n"));
    glBindImageTexture(VCT_IMG_MIP_DST, opacity_.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R16F);
    glDispatchCompute(groups(6 * d.x, 4), groups(d.y, 4), groups(d.z, 4));
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
  }
  if (!needs_.radiance) return;
  const char* define = s.emittance_mode == EmittanceMode::Ldr    ? "#define VCT_FIXUP_LDR\n"
                       : s.emittance_mode == EmittanceMode::Chdr ? "#define VCT_FIXUP_CHDR\n"
                                                                 : "#define VCT_FIXUP_HDR\n";
  glUseProgram(program("voxel_fixup.comp", define));
  glBindImageTexture(VCT_IMG_MIP_DST, grids_[target].get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  if (packed_emittance_)
    glBindImageTexture(VCT_IMG_EMITTANCE, packed_emittance_.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (direct_) glBindImageTexture(VCT_IMG_DIRECT, direct_.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  glDispatchCompute(groups(6 * d.x, 4), groups(d.y, 4), groups(d.z, 4));
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
}

void VoxelPass::build_mips(GLuint texture, bool opacity_only) {
  const char* define = opacity_only ? "#define VCT_MIP_OPACITY\n" : "";
  GLenum fmt = opacity_only ? GL_R16F : GL_RGBA16F;
  GLuint prog = program("voxel_mip.comp", define);
  glUseProgram(prog);
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, texture);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
  for (int level = 0; level + 1 < layout_.levels; ++level) {
    uniforms_.pass.x = level;
    glNamedBufferSubData(ubo_.get(), 0, sizeof(uniforms_), &uniforms_);
    glBindImageTexture(VCT_IMG_MIP_DST, texture, level + 1, GL_TRUE, 0, GL_WRITE_ONLY, fmt);
    glm::ivec3 d1 = glm::max(layout_.dims >> (level + 1), glm::ivec3(1));
    glDispatchCompute(groups(6 * d1.x, 4), groups(d1.y, 4), groups(d1.z, 4));
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
  }
}

void VoxelPass::bounce(const Settings& s, GLuint from, GLuint to) {
  (void)s;
  glUseProgram(program("voxel_bounce.comp", ""));
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, from);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, trace_sampler_.get());
  glBindTextureUnit(VCT_TEX_VOXEL_DIRECT, direct_.get());
  glBindTextureUnit(VCT_TEX_VOXEL_NORMAL, normal_.get());
  glBindTextureUnit(VCT_TEX_VOXEL_ALBEDO, albedo_.get());
  glBindImageTexture(VCT_IMG_MIP_DST, to, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  const glm::ivec3 d = layout_.dims;
  glDispatchCompute(groups(6 * d.x, 4), groups(d.y, 4), groups(d.z, 4));
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
}

void VoxelPass::draw_debug(const Settings& s) {
  int attribute = s.debug_view == DebugView::VoxelOpacity ? 0 : (s.debug_view == DebugView::VoxelEmittance ? 1 : 2);
  int mip = std::clamp(s.voxel_debug_mip, 0, layout_.levels - 1);
  glm::ivec3 d = glm::max(layout_.dims >> mip, glm::ivec3(1));
  uniforms_.trace2.w = static_cast<float>(mip);
  glNamedBufferSubData(ubo_.get(), 0, sizeof(uniforms_), &uniforms_);
  glUseProgram(debug_program_.get());
  glUniform1i(0, attribute);
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, traced_);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
  glBindTextureUnit(VCT_TEX_VOXEL_NORMAL, normal_.get());
  glBindVertexArray(empty_vao_.get());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDrawArrays(GL_POINTS, 0, d.x * d.y * d.z);
  check_gl("voxel visualization");
}

void VoxelPass::bind_for_tracing() const {
  glBindBufferBase(GL_UNIFORM_BUFFER, VCT_UBO_VOXEL, ubo_.get());
  GLuint radiance = needs_.radiance ? traced_ : 0;
  GLuint opacity = needs_.opacity ? traced_ : 0;
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, radiance);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, trace_sampler_.get());
  glBindTextureUnit(VCT_TEX_VOXEL_OPACITY, opacity);
  glBindSampler(VCT_TEX_VOXEL_OPACITY, trace_sampler_.get());
}

glm::ivec3 VoxelPass::read_back(const std::string& what, int mip, std::vector<float>& out) const {
  GLuint tex = what == "opacity" ? opacity_.get() : (what == "direct" ? direct_.get() : traced_);
  if (what == "radiance" && !needs_.radiance) tex = 0;
  if (!tex) throw std::invalid_argument("read_voxels: no '" + what + "' grid with these settings");
  if (mip < 0 || mip >= layout_.levels) throw std::invalid_argument("read_voxels: mip out of range");
  glm::ivec3 d = glm::max(layout_.dims >> mip, glm::ivec3(1));
  out.resize(static_cast<size_t>(6 * d.x) * d.y * d.z * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glGetTextureImage(tex, mip, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(out.size() * sizeof(float)), out.data());
  if (what == "opacity")  // R8 reads back as (r, 0, 0, 1): put the opacity in alpha
    for (size_t i = 0; i < out.size(); i += 4) {
      out[i + 3] = out[i];
      out[i] = 0.0f;
    }
  if (what != "direct")  // extinction form (interop.h) -> coverage: premultiplied rgb, opacity
    for (size_t i = 0; i < out.size(); i += 4) {
      float a = out[i + 3];
      float alpha = a > 0.0f ? 1.0f - std::exp(-static_cast<float>(VCT_SIGMA_MAX) * a) : 0.0f;
      float k = a > 0.0f ? alpha / a : 0.0f;
      out[i] *= k;
      out[i + 1] *= k;
      out[i + 2] *= k;
      out[i + 3] = alpha;
    }
  check_gl("voxel read back");
  return d;
}

std::vector<glm::vec4> VoxelPass::trace_probes(const std::vector<glm::vec4>& origins,
                                               const std::vector<glm::vec4>& dirs, float max_dist,
                                               bool gather) {
  if (!traced_) throw std::invalid_argument("trace_cones: no voxel grid with these settings");
  std::vector<glm::vec4> data;
  for (size_t i = 0; i < origins.size(); ++i) {
    data.push_back(origins[i]);
    data.push_back(dirs[i]);
    data.push_back(glm::vec4(0.0f));
  }
  GlBuffer buf = make_buffer(data.size() * sizeof(glm::vec4), data.data());
  GLuint prog = program("voxel_probe.comp", "");
  glUseProgram(prog);
  bind_for_tracing();
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, traced_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_PROBES, buf.get());
  glUniform1i(0, static_cast<int>(origins.size()));
  glUniform1f(1, max_dist);
  glUniform1i(2, gather ? 1 : 0);
  glUniform3f(3, world_color_.x, world_color_.y, world_color_.z);
  glDispatchCompute(groups(static_cast<int>(origins.size()), 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(buf.get(), 0, static_cast<GLsizeiptr>(data.size() * sizeof(glm::vec4)), data.data());
  std::vector<glm::vec4> out;
  for (size_t i = 0; i < origins.size(); ++i) out.push_back(data[3 * i + 2]);
  check_gl("cone probes");
  return out;
}

}  // namespace vct
