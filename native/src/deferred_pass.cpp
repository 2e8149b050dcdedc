#include "passes.h"

namespace vct {

DeferredPass::DeferredPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "fullscreen.vert"},
                                      {GL_FRAGMENT_SHADER, "deferred.frag"}})),
      point_sampler_(make_sampler()) {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  empty_vao_.reset(id);
  glSamplerParameteri(point_sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glSamplerParameteri(point_sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void DeferredPass::execute(const GpuScene& scene, const GBuffer& g, const ShadowPass& shadows,
                           GLuint target_fbo, int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, target_fbo);
  glViewport(0, 0, width, height);
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glUseProgram(program_.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_ALBEDO, g.albedo.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_NORMAL, g.normal.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_MATERIAL, g.material.get());
  glBindTextureUnit(VCT_TEX_GBUFFER_DEPTH, g.depth.get());
  for (GLuint unit : {VCT_TEX_GBUFFER_ALBEDO, VCT_TEX_GBUFFER_NORMAL, VCT_TEX_GBUFFER_MATERIAL,
                      VCT_TEX_GBUFFER_DEPTH})
    glBindSampler(unit, point_sampler_.get());
  shadows.bind_for_sampling();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_LIGHTS, scene.light_buffer.get());
  glBindVertexArray(empty_vao_.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  for (GLuint unit = 0; unit <= VCT_TEX_VOXEL_ALBEDO; ++unit) glBindSampler(unit, 0);
  glDepthMask(GL_TRUE);
  check_gl("deferred pass");
}

}  // namespace vct
