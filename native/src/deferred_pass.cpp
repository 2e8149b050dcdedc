#include "passes.h"

namespace vct {

DeferredPass::DeferredPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_COMPUTE_SHADER, "deferred.comp"}})),
      point_sampler_(make_sampler()) {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  empty_vao_.reset(id);
  glSamplerParameteri(point_sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glSamplerParameteri(point_sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void DeferredPass::execute(const GpuScene& scene, const GBuffer& g, const ShadowPass& shadows,
                           GLuint target, int width, int height) {
  glUseProgram(program_.get());
  glBindImageTexture(0, target, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glBindTextureUnit(VCT_TEX_GBUFFER_ALBEDO, g.albedo.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_NORMAL, g.normal.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_MATERIAL, g.material.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_DEPTH, g.depth.get());
  for (GLuint unit : {VCT_TEX_GBUFFER_ALBEDO, VCT_TEX_GBUFFER_NORMAL, VCT_TEX_GBUFFER_MATERIAL,
                      VCT_TEX_GBUFFER_DEPTH})
    glBindSampler(unit, point_sampler_.get());
  shadows.bind_for_sampling();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_LIGHTS, scene.light_buffer.get());
  glDispatchCompute(static_cast<GLuint>((width + 7) / 8), static_cast<GLuint>((height + 7) / 8), 1);
  glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  for (GLuint unit = 0; unit <= VCT_TEX_VOXEL_ALBEDO; ++unit) glBindSampler(unit, 0);
  check_gl("deferred pass");
}

}  // namespace vct
