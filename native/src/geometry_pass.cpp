#include <cstring>

#include "passes.h"

namespace vct {

void GBuffer::resize(int w, int h) {
  if (w == width && h == height && fbo) return;
  width = w;
  height = h;
  auto make = [&](GLenum format) {
    GlTexture t = make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(t.get(), 1, format, w, h);
    glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
  };
  // Spec Figure 5.10 (material index widened to 16 bits: Blender scenes exceed 256 materials).
  albedo = make(GL_SRGB8_ALPHA8);
  normal = make(GL_RG16_SNORM);
  material = make(GL_R16UI);
  params = make(GL_RG8);  // roughness, metallic of textured materials
  depth = make(GL_DEPTH_COMPONENT32F);
  fbo = make_framebuffer();
  glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT0, albedo.get(), 0);
  glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT1, normal.get(), 0);
  glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT2, material.get(), 0);
  glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT3, params.get(), 0);
  glNamedFramebufferTexture(fbo.get(), GL_DEPTH_ATTACHMENT, depth.get(), 0);
  const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
  glNamedFramebufferDrawBuffers(fbo.get(), 4, bufs);
  if (glCheckNamedFramebufferStatus(fbo.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("G-buffer framebuffer incomplete");
  bytes = static_cast<size_t>(w) * h * (4 + 4 + 2 + 2 + 4);
  ++generation;
  check_gl("G-buffer allocation");
}

GeometryPass::GeometryPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "gbuffer.vert"},
                                      {GL_FRAGMENT_SHADER, "gbuffer.frag"}})),
      opaque_program_(shaders.build_program({{GL_VERTEX_SHADER, "gbuffer.vert"}, {GL_FRAGMENT_SHADER, "gbuffer.frag"}},
                                            "#define VCT_GBUFFER_EARLY_DEPTH\n")) {}

bool GeometryPass::execute(const GpuScene& scene, GBuffer& g, uint64_t scene_key, const glm::mat4& view_proj,
                           bool normal_mapping) {
  std::vector<uint8_t> key(sizeof(scene_key) + sizeof(view_proj) + 2 * sizeof(int));
  const int state[2] = {g.generation, normal_mapping ? 1 : 0};
  std::memcpy(key.data(), &scene_key, sizeof(scene_key));
  std::memcpy(key.data() + sizeof(scene_key), &view_proj, sizeof(view_proj));
  std::memcpy(key.data() + sizeof(scene_key) + sizeof(view_proj), state, sizeof(state));
  if (key == key_) return false;
  key_ = std::move(key);
  glBindFramebuffer(GL_FRAMEBUFFER, g.fbo.get());
  glViewport(0, 0, g.width, g.height);
  glEnable(GL_FRAMEBUFFER_SRGB);  // albedo is stored sRGB-encoded for precision in the darks
  // Only depth is cleared: every reader of the colour targets (deferred_shading.glsl,
  // indirect.comp) looks at the depth first and leaves a background pixel (depth 0) alone, and a
  // drawn pixel has all four targets written. Clearing them cost 0.24 ms at 1280x720 and 0.56 ms
  // at 1920x1080 on an NVIDIA H200 (docs/performance.md, "the G-buffer pass").
  const float far_depth = 0.0f;  // reversed Z
  glClearNamedFramebufferfv(g.fbo.get(), GL_DEPTH, 0, &far_depth);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glUseProgram(program_.get());
  scene.draw_all(true, 0, false, -1, -1, opaque_program_.get(), &view_proj);
  glDisable(GL_FRAMEBUFFER_SRGB);
  check_gl("geometry pass");
  return true;
}

}  // namespace vct
