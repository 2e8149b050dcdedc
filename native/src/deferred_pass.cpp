#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "passes.h"

namespace vct {

DeferredPass::DeferredPass(const ShaderLibrary& shaders)
    : programs_(shaders), point_sampler_(make_sampler()) {
  programs_.get("indirect.comp", "");  // built now: a shader error surfaces with the renderer
  programs_.get("near_field.comp", "");
  glSamplerParameteri(point_sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glSamplerParameteri(point_sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void DeferredPass::bind_gbuffer(const GBuffer& g) const {
  glBindTextureUnit(VCT_TEX_GBUFFER_ALBEDO, g.albedo.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_NORMAL, g.normal.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_MATERIAL, g.material.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_DEPTH, g.depth.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_PARAMS, g.params.get());
  for (GLuint unit : {VCT_TEX_GBUFFER_ALBEDO, VCT_TEX_GBUFFER_NORMAL, VCT_TEX_GBUFFER_MATERIAL,
                      VCT_TEX_GBUFFER_DEPTH, VCT_TEX_GBUFFER_PARAMS})
    glBindSampler(unit, point_sampler_.get());
}

void DeferredPass::bind_inputs(const GpuScene& scene, const GBuffer& g, const ShadowPass& shadows) const {
  bind_gbuffer(g);
  shadows.bind_for_sampling();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_LIGHTS, scene.light_buffer.get());
}

// One dispatch per band of rows (uniform 0: the band's first pixel), `between` after each. Bands
// start at 8 rows and are resized after each so that one takes about 50 ms of wall time
// (`between` waits for the GPU in stills): on llvmpipe a 4K gather is ~100 bands and a cancel
// waits for one of them; on a GPU the bands grow to the whole image within a few dispatches.
void DeferredPass::dispatch_bands(int width, int height, const std::function<void()>& between) const {
  using Clock = std::chrono::steady_clock;
  constexpr double kBandSeconds = 0.05;
  int rows = between ? 8 : height;
  for (int y = 0; y < height;) {
    auto t0 = Clock::now();
    int n = std::min(rows, height - y);
    glUniform2i(0, 0, y);
    glDispatchCompute(static_cast<GLuint>((width + 7) / 8), static_cast<GLuint>((n + 7) / 8), 1);
    y += n;
    if (!between || y >= height) break;
    between();
    double s = std::chrono::duration<double>(Clock::now() - t0).count();
    double scale = s > 1e-6 ? kBandSeconds / s : 8.0;
    rows = std::clamp(static_cast<int>(n * std::min(scale, 8.0)), 8, height);
  }
}

void DeferredPass::set_defines(const std::string& defines) {
  if (defines == defines_) return;
  defines_ = defines;
  lo_key_.clear();
  near_key_.clear();
}

void DeferredPass::near_field(const GBuffer& g, bool on, int width, int height, const std::vector<uint8_t>& gather_key,
                              const std::function<void()>& between_bands) {
  if (!on) {
    if (near_) {  // turned off: release it
      near_.reset();
      near_w_ = near_h_ = 0;
      near_bytes_ = 0;
      near_key_.clear();
    }
    return;
  }
  if (width != near_w_ || height != near_h_ || !near_) {
    near_ = make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(near_.get(), 1, GL_RGBA16F, width, height);
    near_w_ = width;
    near_h_ = height;
    near_bytes_ = static_cast<size_t>(width) * height * 8;
    near_key_.clear();
  }
  if (!gather_key.empty() && gather_key == near_key_) return;
  near_key_.clear();  // (until every band is done)
  bind_gbuffer(g);
  glUseProgram(programs_.get("near_field.comp", defines_));
  glBindImageTexture(1, near_.get(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  dispatch_bands(width, height, between_bands);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
  near_key_ = gather_key;
  check_gl("near field pass");
}

void DeferredPass::set_shadow_filter(int filter) {
  shadow_filter_ = std::clamp(filter, static_cast<int>(VCT_SHADOW_NONE), static_cast<int>(VCT_SHADOW_PCSS));
}

GLuint DeferredPass::shading_program(bool passes, int gi_subsample) {
  std::string defines = defines_ + "#define VCT_SHADOW_FILTER_MAX " + std::to_string(shadow_filter_) + "\n";
  if (passes) defines += "#define VCT_PASSES\n";
  // (the frame UBO's gi.x is this frame's gi_subsample: the shader's own test picks the same)
  if (!gather_) defines += "#define VCT_GATHER_OFF\n";
  else defines += gi_subsample > 1 ? "#define VCT_GATHER_UPSAMPLED\n" : "#define VCT_GATHER_FULL_RATE\n";
  return programs_.get("deferred.comp", defines);
}

bool DeferredPass::execute(const GpuScene& scene, const GBuffer& g, const ShadowPass& shadows,
                           GLuint target, int width, int height, int gi_subsample,
                           const std::vector<uint8_t>& gather_key, const std::function<void()>& between_bands,
                           uint32_t passes) {
  bind_inputs(scene, g, shadows);
  bool gathered = false;
  if (gi_subsample > 1) {
    int lw = (width + gi_subsample - 1) / gi_subsample, lh = (height + gi_subsample - 1) / gi_subsample;
    if (lw != lo_w_ || lh != lo_h_ || !lo_diffuse_) {
      lo_diffuse_ = make_texture(GL_TEXTURE_2D);
      glTextureStorage2D(lo_diffuse_.get(), 1, GL_RGBA16F, lw, lh);
      lo_specular_ = make_texture(GL_TEXTURE_2D);
      glTextureStorage2D(lo_specular_.get(), 1, GL_RGBA16F, lw, lh);
      lo_w_ = lw;
      lo_h_ = lh;
      lo_bytes_ = static_cast<size_t>(lw) * lh * 16;
      lo_key_.clear();
    }
    if (gather_key.empty() || gather_key != lo_key_) {
      lo_key_.clear();  // (until every band is done)
      glUseProgram(programs_.get("indirect.comp", defines_));
      glBindImageTexture(1, lo_diffuse_.get(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
      glBindImageTexture(2, lo_specular_.get(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
      dispatch_bands(lw, lh, between_bands);
      glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
      lo_key_ = gather_key;
      gathered = true;
    }
    glBindTextureUnit(VCT_TEX_INDIRECT_LO, lo_diffuse_.get());
    glBindTextureUnit(VCT_TEX_INDIRECT_LO_SPEC, lo_specular_.get());
    glBindSampler(VCT_TEX_INDIRECT_LO, point_sampler_.get());
    glBindSampler(VCT_TEX_INDIRECT_LO_SPEC, point_sampler_.get());
  } else if (lo_diffuse_) {  // sub-sampling turned off: release its textures
    lo_diffuse_.reset();
    lo_specular_.reset();
    lo_w_ = lo_h_ = 0;
    lo_bytes_ = 0;
    lo_key_.clear();
  }
  const int layers = __builtin_popcount(passes);
  if (passes && (width != pass_w_ || height != pass_h_ || layers != pass_layers_ || !pass_array_)) {
    pass_array_ = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(pass_array_.get(), 1, GL_RGBA32F, width, height, layers);
    pass_w_ = width;
    pass_h_ = height;
    pass_layers_ = layers;
    pass_bytes_ = static_cast<size_t>(width) * height * 16 * layers;
    check_gl("render pass allocation");
  } else if (!passes && pass_array_) {  // a render without passes: release them
    pass_array_.reset();
    pass_w_ = pass_h_ = pass_layers_ = 0;
    pass_bytes_ = 0;
  }
  pass_mask_ = passes;
  if (near_) {
    glBindTextureUnit(VCT_TEX_NEAR_FIELD, near_.get());
    glBindSampler(VCT_TEX_NEAR_FIELD, point_sampler_.get());
  }
  glUseProgram(shading_program(passes != 0, gi_subsample));
  glBindImageTexture(0, target, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  if (passes) glBindImageTexture(1, pass_array_.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  dispatch_bands(width, height, between_bands);
  glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  for (GLuint unit = 0; unit <= VCT_TEX_INDIRECT_LO_SPEC; ++unit) glBindSampler(unit, 0);
  glBindSampler(VCT_TEX_NEAR_FIELD, 0);
  check_gl("deferred pass");
  return gathered || gi_subsample <= 1;
}

std::vector<float> DeferredPass::read_pass(int id, int channels) const {
  if (!(pass_mask_ & (1u << id)) || (channels != 1 && channels != 3))
    throw std::logic_error("read_pass: pass " + std::to_string(id) + " was not rendered");
  const int layer = __builtin_popcount(pass_mask_ & ((1u << id) - 1u));
  std::vector<float> out(static_cast<size_t>(pass_w_) * pass_h_ * channels);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glGetTextureSubImage(pass_array_.get(), 0, 0, 0, layer, pass_w_, pass_h_, 1, channels == 1 ? GL_RED : GL_RGB,
                       GL_FLOAT, static_cast<GLsizei>(out.size() * sizeof(float)), out.data());
  check_gl("render pass read back");  // finite already: store_pass (deferred.comp) cleans them
  return out;
}

}  // namespace vct
