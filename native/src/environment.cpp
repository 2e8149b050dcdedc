#include "environment.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vct {
namespace {
constexpr float kPi = 3.14159265358979f;

// GL's cube map face selection (GL 4.5 core, table 8.19): face, and (s, t) in [0, 1] on it.
void dir_to_face(const glm::vec3& d, int& face, float& s, float& t) {
  glm::vec3 a = glm::abs(d);
  float sc, tc, ma;
  if (a.x >= a.y && a.x >= a.z) {
    ma = a.x, face = d.x >= 0.0f ? 0 : 1, sc = d.x >= 0.0f ? -d.z : d.z, tc = -d.y;
  } else if (a.y >= a.z) {
    ma = a.y, face = d.y >= 0.0f ? 2 : 3, sc = d.x, tc = d.y >= 0.0f ? d.z : -d.z;
  } else {
    ma = a.z, face = d.z >= 0.0f ? 4 : 5, sc = d.z >= 0.0f ? d.x : -d.x, tc = -d.y;
  }
  s = 0.5f * (sc / ma + 1.0f);
  t = 0.5f * (tc / ma + 1.0f);
}

glm::vec3 face_to_dir(int face, float s, float t) {
  float sc = 2.0f * s - 1.0f, tc = 2.0f * t - 1.0f;
  switch (face) {
    case 0: return {1.0f, -tc, -sc};
    case 1: return {-1.0f, -tc, sc};
    case 2: return {sc, 1.0f, tc};
    case 3: return {sc, -1.0f, -tc};
    case 4: return {sc, -tc, 1.0f};
    default: return {-sc, -tc, -1.0f};
  }
}

// A texel value as the cube map stores it: finite, >= 0, within half float's range.
float clean(float v) { return std::isfinite(v) ? std::clamp(v, 0.0f, 65504.0f) : (v > 0.0f ? 65504.0f : 0.0f); }

// The alpha channel: the fraction of the texel's radiance the lighting keeps (the rest is a
// light's, the sun taken out of the image); anything but a number in [0, 1) keeps it all.
float lighting_fraction(float a) { return a >= 0.0f && a < 1.0f ? a : 1.0f; }

bool has_light_taken_out(const Texture& e) {
  for (size_t i = 3; i < e.rgba.size(); i += 4)
    if (lighting_fraction(e.rgba[i]) < 1.0f) return true;
  return false;
}

// Bilinear sample of the equirect along a unit direction: wraps in u, clamps in v (the poles).
glm::vec3 equirect_bilinear(const Texture& e, const glm::vec3& d, bool lighting) {
  float u = 0.5f - std::atan2(d.y, d.x) / (2.0f * kPi);
  float v = 0.5f + std::asin(std::clamp(d.z, -1.0f, 1.0f)) / kPi;
  float fx = u * e.width - 0.5f, fy = std::clamp(v * e.height - 0.5f, 0.0f, e.height - 1.0f);
  int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  float ax = fx - x0, ay = fy - y0;
  int y1 = std::min(y0 + 1, e.height - 1);
  auto at = [&](int x, int y) {
    x = ((x % e.width) + e.width) % e.width;
    const float* p = &e.rgba[(static_cast<size_t>(y) * e.width + x) * 4];
    return (lighting ? lighting_fraction(p[3]) : 1.0f) * glm::vec3(clean(p[0]), clean(p[1]), clean(p[2]));
  };
  return glm::mix(glm::mix(at(x0, y0), at(x0 + 1, y0), ax), glm::mix(at(x0, y1), at(x0 + 1, y1), ax), ay);
}
}  // namespace

int environment_face_size(int width) {
  int size = 16;
  while (size * 2 <= width / 4 && size < 1024) size *= 2;
  return size;
}

std::vector<float> equirect_to_cube(const Texture& e, int size, bool lighting) {
  if (e.empty() || e.rgba.size() != static_cast<size_t>(e.width) * e.height * 4)
    throw std::invalid_argument("environment: float RGBA image expected");
  const size_t face_texels = static_cast<size_t>(size) * size;
  std::vector<float> out(6 * face_texels * 4, 0.0f);
  std::vector<float> weight(6 * face_texels, 0.0f);
  for (int y = 0; y < e.height; ++y) {
    float elev = kPi * ((y + 0.5f) / e.height - 0.5f);
    float w = std::cos(elev);  // the texel's solid angle, up to a constant
    for (int x = 0; x < e.width; ++x) {
      float phi = kPi * (1.0f - 2.0f * (x + 0.5f) / e.width);
      glm::vec3 d(std::cos(elev) * std::cos(phi), std::cos(elev) * std::sin(phi), std::sin(elev));
      int face;
      float s, t;
      dir_to_face(d, face, s, t);
      int ix = std::min(static_cast<int>(s * size), size - 1), iy = std::min(static_cast<int>(t * size), size - 1);
      size_t i = face * face_texels + static_cast<size_t>(iy) * size + ix;
      const float* p = &e.rgba[(static_cast<size_t>(y) * e.width + x) * 4];
      const float keep = lighting ? lighting_fraction(p[3]) : 1.0f;
      for (int k = 0; k < 3; ++k) out[i * 4 + k] += w * keep * clean(p[k]);
      weight[i] += w;
    }
  }
  for (int face = 0; face < 6; ++face)
    for (int iy = 0; iy < size; ++iy)
      for (int ix = 0; ix < size; ++ix) {
        size_t i = face * face_texels + static_cast<size_t>(iy) * size + ix;
        glm::vec3 c;
        if (weight[i] > 0.0f) {
          c = glm::vec3(out[i * 4], out[i * 4 + 1], out[i * 4 + 2]) / weight[i];
        } else {
          c = equirect_bilinear(e, glm::normalize(face_to_dir(face, (ix + 0.5f) / size, (iy + 0.5f) / size)),
                                lighting);
        }
        for (int k = 0; k < 3; ++k) out[i * 4 + k] = std::min(c[k], 65504.0f);
        out[i * 4 + 3] = 1.0f;
      }
  return out;
}

EnvironmentMap::EnvironmentMap() : sampler_(make_sampler()) {
  glSamplerParameteri(sampler_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glSamplerParameteri(sampler_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glSamplerParameteri(sampler_.get(), wrap, GL_CLAMP_TO_EDGE);
  // Filtering across face edges: the mips of a cone's lookup have no seams.
  glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
}

void EnvironmentMap::update(const Scene& scene) {
  rebuilt_ = false;
  const Environment& env = scene.environment;
  if (env.empty()) {
    cube_.reset();
    background_.reset();
    size_ = levels_ = 0;
    bytes_ = 0;
    scene_id_ = revision_ = 0;
    return;
  }
  if (cube_ && scene_id_ == scene.id && revision_ == env.revision) return;
  const int size = environment_face_size(env.image.width);
  levels_ = 1 + static_cast<int>(std::log2(size));
  const size_t cube_bytes = 6 * static_cast<size_t>(size) * size * 8 * 4 / 3;
  auto upload = [&](bool lighting) {
    std::vector<float> texels = equirect_to_cube(env.image, size, lighting);
    GlTexture cube = make_texture(GL_TEXTURE_CUBE_MAP);
    glTextureStorage2D(cube.get(), levels_, GL_RGBA16F, size, size);
    const size_t face_floats = static_cast<size_t>(size) * size * 4;
    for (int face = 0; face < 6; ++face)
      glTextureSubImage3D(cube.get(), 0, 0, 0, face, size, size, 1, GL_RGBA, GL_FLOAT,
                          texels.data() + face * face_floats);
    glGenerateTextureMipmap(cube.get());
    return cube;
  };
  cube_ = upload(true);
  bytes_ = cube_bytes;
  // A light taken out of the image (alpha < 1): the camera still sees the whole image.
  background_.reset();
  if (has_light_taken_out(env.image)) {
    background_ = upload(false);
    bytes_ += cube_bytes;
  }
  size_ = size;
  scene_id_ = scene.id;
  revision_ = env.revision;
  rebuilt_ = true;
  check_gl("environment upload");
}

void EnvironmentMap::bind() const {
  glBindTextureUnit(VCT_TEX_ENVIRONMENT, cube_.get());
  glBindSampler(VCT_TEX_ENVIRONMENT, cube_ ? sampler_.get() : 0);
  glBindTextureUnit(VCT_TEX_ENVIRONMENT_BACKGROUND, background_ ? background_.get() : cube_.get());
  glBindSampler(VCT_TEX_ENVIRONMENT_BACKGROUND, cube_ ? sampler_.get() : 0);
}

void EnvironmentMap::fill(const Scene& scene, interop::FrameUniforms& fu) const {
  fu.environment_rotation = glm::mat4(1.0f);
  fu.environment = glm::vec4(0.0f);
  if (!cube_) return;
  fu.environment_rotation = glm::mat4(scene.environment.rotation);
  const float texel_solid_angle = 4.0f * kPi / (6.0f * size_ * size_);  // mean over the cube
  float strength = scene.environment.strength;
  fu.environment = glm::vec4(std::isfinite(strength) ? std::clamp(strength, 0.0f, 65504.0f) : 0.0f,
                             static_cast<float>(levels_ - 1), 0.5f * std::log2(texel_solid_angle), 1.0f);
}

std::vector<uint8_t> EnvironmentMap::key(const Scene& scene) const {
  std::vector<uint8_t> k;
  auto add = [&k](const auto& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    k.insert(k.end(), p, p + sizeof(v));
  };
  k.push_back(present() ? 1 : 0);
  if (!present()) return k;
  add(scene_id_);
  add(revision_);
  add(scene.environment.rotation);
  add(scene.environment.strength);
  return k;
}

}  // namespace vct
