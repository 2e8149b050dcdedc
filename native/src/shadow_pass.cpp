#include <algorithm>
#include <cstring>

#include "passes.h"

namespace vct {

ShadowPass::ShadowPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "shadow.vert"},
                                      {GL_FRAGMENT_SHADER, "shadow.frag"}})),
      fbo_(make_framebuffer()),
      ubo_(make_buffer(sizeof(interop::ShadowPassUniforms), nullptr)),
      compare_sampler_(make_sampler()),
      depth_sampler_(make_sampler()) {
  // Hardware PCF: a comparison sampler with bilinear filtering (spec 5.3.3, Figure 5.8a).
  // Reversed depth: a receiver is lit when its depth is >= the stored (closest) depth.
  glSamplerParameteri(compare_sampler_.get(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glSamplerParameteri(compare_sampler_.get(), GL_TEXTURE_COMPARE_FUNC, GL_GEQUAL);
  glSamplerParameteri(compare_sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glSamplerParameteri(compare_sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLuint s : {compare_sampler_.get(), depth_sampler_.get()}) {
    glSamplerParameteri(s, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glSamplerParameteri(s, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  glSamplerParameteri(depth_sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glSamplerParameteri(depth_sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void ShadowPass::bind_for_sampling() const {
  glBindTextureUnit(VCT_TEX_SHADOW_COMPARE, depth_.get());
  glBindSampler(VCT_TEX_SHADOW_COMPARE, compare_sampler_.get());
  glBindTextureUnit(VCT_TEX_SHADOW_DEPTH, depth_.get());
  glBindSampler(VCT_TEX_SHADOW_DEPTH, depth_sampler_.get());
}

bool ShadowPass::execute(const GpuScene& scene, const Settings& settings, uint64_t scene_key) {
  int needed = 0;
  for (const auto& l : scene.lights)
    if (l.shadow.x >= 0.0f) ++needed;
  // Allocate exactly the layers the scene's shadowed lights need, at the chosen size.
  if (needed != layers_ || settings.shadow_map_size != size_) {
    depth_.reset();
    bytes_ = 0;
    layers_ = needed;
    size_ = settings.shadow_map_size;
    keys_.assign(static_cast<size_t>(needed), {});  // new maps are always drawn
    if (needed > 0) {
      depth_ = make_texture(GL_TEXTURE_2D_ARRAY);
      glTextureStorage3D(depth_.get(), 1, GL_DEPTH_COMPONENT32F, size_, size_, needed);
      check_gl("shadow map allocation");
      bytes_ = static_cast<size_t>(size_) * size_ * needed * 4;
    }
  }
  if (needed == 0) return false;
  // What each layer's map depends on: the geometry and its light without the light's colour and
  // power (intensity.w, whether it casts a shadow, stays).
  std::vector<std::vector<uint8_t>> keys(static_cast<size_t>(needed));
  for (const auto& l : scene.lights) {
    if (l.shadow.x < 0.0f) continue;
    interop::GpuLight frustum = l;
    frustum.intensity = glm::vec4(0.0f, 0.0f, 0.0f, l.intensity.w);
    auto& key = keys[static_cast<size_t>(l.shadow.x)];
    key.resize(sizeof(scene_key) + sizeof(frustum));
    std::memcpy(key.data(), &scene_key, sizeof(scene_key));
    std::memcpy(key.data() + sizeof(scene_key), &frustum, sizeof(frustum));
  }
  if (keys == keys_) return false;
  glUseProgram(program_.get());
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  glViewport(0, 0, size_, size_);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);  // reversed Z
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);  // Blender surfaces are double-sided
  glClearDepth(0.0);
  glBindBufferBase(GL_UNIFORM_BUFFER, VCT_UBO_SHADOW_PASS, ubo_.get());
  glEnable(GL_CLIP_DISTANCE0);
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const interop::GpuLight& l = scene.lights[i];
    if (l.shadow.x < 0.0f) continue;
    if (keys[static_cast<size_t>(l.shadow.x)] == keys_[static_cast<size_t>(l.shadow.x)]) continue;
    glNamedFramebufferTextureLayer(fbo_.get(), GL_DEPTH_ATTACHMENT, depth_.get(), 0,
                                   static_cast<GLint>(l.shadow.x));
    glClear(GL_DEPTH_BUFFER_BIT);
    interop::ShadowPassUniforms u{};
    u.view_proj = l.view_proj;
    bool distant = l.cone.w > 0.5f;
    u.position_distant = glm::vec4(glm::vec3(l.position_radius), distant ? 1.0f : 0.0f);
    u.direction_texel = glm::vec4(glm::vec3(l.direction_fov), 2.0f * l.direction_fov.w / size_);
    u.bias = glm::vec4(l.shadow.y, l.shadow.z, 0.0f, 0.0f);
    // A light with an emission profile (area, Cycles spot) emits only in front of its plane, so
    // nothing behind that plane can come between it and a receiver: clip it (e.g. the ceiling an
    // area light hangs under would otherwise count as a PCSS blocker).
    if (!distant && l.cone.z > 0.0f) {
      glm::vec3 axis(l.profile_axis);
      u.clip_plane = glm::vec4(axis, -glm::dot(axis, glm::vec3(l.position_radius)));
    } else {
      u.clip_plane = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    }
    glNamedBufferSubData(ubo_.get(), 0, sizeof(u), &u);
    scene.draw_all(false, -1);
  }
  glDisable(GL_CLIP_DISTANCE0);
  check_gl("shadow pass");
  keys_ = std::move(keys);
  return true;
}

}  // namespace vct
