#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>
#include <tuple>

#include "passes.h"

namespace vct {

ShadowPass::ShadowPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "shadow.vert"},
                                      {GL_FRAGMENT_SHADER, "shadow.frag"}})),
      alpha_program_(shaders.build_program({{GL_VERTEX_SHADER, "shadow.vert"}, {GL_FRAGMENT_SHADER, "shadow.frag"}},
                                           "#define VCT_SHADOW_ALPHA_TEST\n")),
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

bool ShadowPass::allocate(int size, int layers) {
  if (layers == layers_ && size == size_ && (layers == 0 || depth_)) return true;
  depth_.reset();
  bytes_ = 0;
  layers_ = 0;
  size_ = size;
  keys_.clear();
  if (layers == 0) return true;
  while (glGetError() != GL_NO_ERROR) {
  }
  GlTexture depth = make_texture(GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(depth.get(), 1, GL_DEPTH_COMPONENT32F, size, size, layers);
  GLenum err = glGetError();
  if (err == GL_OUT_OF_MEMORY) {
    while (glGetError() != GL_NO_ERROR) {
    }
    return false;
  }
  if (err != GL_NO_ERROR)
    throw std::runtime_error("OpenGL error " + std::to_string(err) + " during shadow map allocation of " +
                             std::to_string(layers) + " layers at " + std::to_string(size) + "^2");
  depth_ = std::move(depth);
  layers_ = layers;
  bytes_ = ShadowBudget::layer_bytes(size) * static_cast<size_t>(layers);
  keys_.assign(static_cast<size_t>(layers), {});  // new maps are always drawn
  return true;
}

bool ShadowPass::execute(const GpuScene& scene, const Settings& settings, uint64_t scene_key) {
  int needed = 0;
  for (const auto& l : scene.lights)
    if (l.shadow.x >= 0.0f) ++needed;
  // Exactly the layers the scene's shadowed lights need, at the chosen size (the renderer has
  // allocated them within the budget already; this is for other callers).
  if (!allocate(settings.shadow_map_size, needed))
    throw std::runtime_error("OpenGL error during shadow map allocation: GL_OUT_OF_MEMORY");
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
    // opaque materials depth only; alpha-tested ones (if any) with the shader that cuts them out
    glUseProgram(program_.get());
    // (instances outside this frustum's sides cast nothing into its map)
    scene.draw_all(false, -1, false, -1, scene.any_alpha_tested ? 0 : -1, 0, &l.view_proj);
    if (scene.any_alpha_tested) {
      glUseProgram(alpha_program_.get());
      scene.draw_all(true, 0, false, -1, 1, 0, &l.view_proj);
    }
  }
  glDisable(GL_CLIP_DISTANCE0);
  check_gl("shadow pass");
  keys_ = std::move(keys);
  return true;
}


bool ShadowBudget::operator==(const ShadowBudget& o) const {
  return std::tie(requested_size, size, requested_frusta, frusta, max_layers, budget_bytes, shadowless) ==
         std::tie(o.requested_size, o.size, o.requested_frusta, o.frusta, o.max_layers, o.budget_bytes,
                  o.shadowless);
}

namespace {
std::string mib_text(size_t bytes) {
  char buf[32];
  if (bytes >= (size_t{1} << 30))
    std::snprintf(buf, sizeof(buf), "%.1f GiB", bytes / 1073741824.0);
  else
    std::snprintf(buf, sizeof(buf), "%.0f MiB", bytes / 1048576.0);
  return buf;
}
}  // namespace

ShadowBudget plan_shadow_maps(const std::vector<interop::GpuLight>& lights,
                              const std::vector<std::string>& names, int requested_size,
                              int max_layers, size_t budget_bytes, const glm::vec3& lo,
                              const glm::vec3& hi) {
  ShadowBudget plan;
  plan.requested_size = plan.size = requested_size;
  plan.max_layers = max_layers;
  plan.budget_bytes = budget_bytes;
  // Frusta grouped into lights (by name and position), each ranked by the irradiance it gives
  // the scene's centre from at least a quarter of the scene's diagonal away (as the add-on's
  // emittance estimate does): the least first to lose its shadow.
  struct Group {
    std::string name;
    double importance = 0.0;
    std::vector<size_t> frusta;
  };
  std::vector<Group> groups;
  std::map<std::tuple<std::string, float, float, float>, size_t> index;
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float min_dist = 0.25f * glm::length(hi - lo);
  for (size_t i = 0; i < lights.size(); ++i) {
    const interop::GpuLight& l = lights[i];
    if (l.shadow.x < 0.0f) continue;
    std::string name = i < names.size() && !names[i].empty() ? names[i] : "";
    glm::vec3 p(l.position_radius);
    auto key = std::make_tuple(name, p.x, p.y, p.z);
    auto [it, fresh] = index.try_emplace(key, groups.size());
    if (fresh) groups.push_back({name.empty() ? "light #" + std::to_string(i) : name, 0.0, {}});
    Group& g = groups[it->second];
    double power = 0.2126 * l.intensity.x + 0.7152 * l.intensity.y + 0.0722 * l.intensity.z;
    if (l.cone.w < 0.5f) {
      double d = std::max(glm::length(p - centre), min_dist);
      power /= std::max(d * d, 1e-12);
    }
    g.importance = std::max(g.importance, power);
    g.frusta.push_back(i);
  }
  plan.lights = groups.size();
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.importance > b.importance; });
  size_t kept = 0;
  for (const Group& g : groups) kept += g.frusta.size();
  plan.requested_frusta = kept;
  size_t kept_groups = groups.size();
  auto drop_last = [&] {
    --kept_groups;
    kept -= groups[kept_groups].frusta.size();
  };
  // The layer limit is absolute: lights go first.
  while (kept > static_cast<size_t>(std::max(max_layers, 0))) drop_last();
  // Memory: smaller maps first, down to 256 (or the requested size if smaller), then lights.
  const int floor_size = std::min(requested_size, 256);
  while (plan.size > floor_size && kept * ShadowBudget::layer_bytes(plan.size) > budget_bytes)
    plan.size = std::max(plan.size / 2, floor_size);
  while (kept > 0 && kept * ShadowBudget::layer_bytes(plan.size) > budget_bytes) drop_last();
  plan.frusta = kept;
  for (size_t g = kept_groups; g < groups.size(); ++g)
    plan.shadowless.insert(plan.shadowless.end(), groups[g].frusta.begin(), groups[g].frusta.end());
  std::sort(plan.shadowless.begin(), plan.shadowless.end());
  for (size_t g = groups.size(); g-- > kept_groups;) plan.shadowless_lights.push_back(groups[g].name);

  // One message: what changed, and which settings choose otherwise.
  if (plan.size == requested_size && plan.shadowless.empty()) return plan;
  const std::string res = std::to_string(requested_size) + "x" + std::to_string(requested_size);
  std::string w = "Shadow maps: " + std::to_string(plan.lights) + (plan.lights == 1 ? " light needs " : " lights need ") +
                  std::to_string(plan.requested_frusta) + " maps (one per frustum; a point light has 6)";
  if (plan.requested_frusta > static_cast<size_t>(max_layers))
    w += ", more than the " + std::to_string(max_layers) + " this GPU allows";
  else
    w += " at " + res + ", " +
         mib_text(plan.requested_frusta * ShadowBudget::layer_bytes(requested_size)) +
         ", more than this GPU can hold (" + mib_text(budget_bytes) + ")";
  if (plan.size != requested_size)
    w += "; using " + std::to_string(plan.size) + "x" + std::to_string(plan.size);
  if (!plan.shadowless_lights.empty()) {
    const size_t n = plan.shadowless_lights.size();
    w += "; " + std::to_string(n) + (n == 1 ? " light casts" : " lights cast") +
         " no shadow, those lighting the scene least: ";
    const size_t shown = std::min<size_t>(n, 5);
    for (size_t i = 0; i < shown; ++i) w += (i ? ", " : "") + plan.shadowless_lights[i];
    if (n > shown) w += " and " + std::to_string(n - shown) + " more";
  }
  w += ". To choose yourself, lower Shadow Map Size (Render Properties > Shadows) or turn off "
       "Shadow on lights that need none (Light Properties).";
  plan.warning = w;
  return plan;
}

void apply_shadow_budget(GpuScene& scene, const ShadowBudget& plan) {
  size_t next = 0, dropped = 0;
  const float texel = 1.0f / static_cast<float>(plan.size);
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    interop::GpuLight& l = scene.lights[i];
    if (l.shadow.x < 0.0f) continue;
    if (dropped < plan.shadowless.size() && plan.shadowless[dropped] == i) {
      ++dropped;
      l.shadow.x = -1.0f;
      l.intensity.w = 0.0f;
      continue;
    }
    l.shadow.x = static_cast<float>(next++);
    l.shadow.w = texel;
  }
  upload_buffer(scene.light_buffer, scene.light_capacity, scene.lights.data(),
                scene.lights.size() * sizeof(interop::GpuLight));
}

}  // namespace vct
