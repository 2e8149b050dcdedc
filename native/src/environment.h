// The world's image (Scene::environment) on the GPU: a mip-mapped RGBA16F cube map, the sky that
// escaping cones and the camera background see, prefiltered to each cone's aperture by its mip
// level (docs/gi.md "Environment"). Allocated only while the scene has an image; rebuilt only
// when the image changes (a new rotation or strength is a uniform).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "gl_resources.h"
#include "interop.h"
#include "scene.h"

namespace vct {

// CPU side, testable without a GL context: the equirect resampled onto six faces of `size`^2
// texels, RGBA (faces in GL order +X, -X, +Y, -Y, +Z, -Z; each row-major, row t = 0 first).
// Source texels are averaged into the cube texel their direction falls in, weighted by their
// solid angle (cos latitude); a cube texel that no source texel falls in (the source is coarser
// there) takes the bilinear sample at its centre. `lighting`: each texel's radiance scaled by its
// alpha where that is in [0, 1) (the part a light took out of the image: the cones' sky);
// otherwise the whole image (the camera background).
std::vector<float> equirect_to_cube(const Texture& equirect, int size, bool lighting = false);
// Face size for an equirect `width` texels wide: about as many texels per radian at the
// equator (width / 4), a power of two in [16, 1024].
int environment_face_size(int width);

class EnvironmentMap {
 public:
  EnvironmentMap();
  // Follows the scene's image: builds the cube map when it is another image (or another scene),
  // releases it when the scene has none.
  void update(const Scene& scene);
  // Binds the cube map (or nothing) to VCT_TEX_ENVIRONMENT, the camera's to
  // VCT_TEX_ENVIRONMENT_BACKGROUND.
  void bind() const;
  // The frame uniforms' environment fields for this scene.
  void fill(const Scene& scene, interop::FrameUniforms& fu) const;
  bool present() const { return static_cast<bool>(cube_); }
  // What the light the environment gives depends on: which image, its rotation and strength.
  std::vector<uint8_t> key(const Scene& scene) const;
  size_t memory_bytes() const { return bytes_; }
  int face_size() const { return size_; }
  bool rebuilt() const { return rebuilt_; }  // in the last update()

 private:
  GlTexture cube_;        // the lighting: radiance x alpha (VCT_TEX_ENVIRONMENT)
  GlTexture background_;  // the whole image, only where some alpha < 1 (else cube_ serves)
  GlSampler sampler_;
  int size_ = 0, levels_ = 0;
  size_t bytes_ = 0;
  uint64_t scene_id_ = 0, revision_ = 0;
  bool rebuilt_ = false;
};

}  // namespace vct
