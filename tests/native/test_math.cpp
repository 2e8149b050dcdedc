// Unit tests of the shading math the shaders run (shaders/shading_math.h is compiled here too).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scene.h"
#include "shading_math.h"

using namespace vct;
using namespace vct::shading;

namespace {
// RG16_SNORM quantisation, as the G-buffer stores the encoded normal.
glm::vec2 snorm16(glm::vec2 v) {
  auto q = [](float x) { return std::round(std::clamp(x, -1.0f, 1.0f) * 32767.0f) / 32767.0f; };
  return {q(v.x), q(v.y)};
}
// Angle in double precision via atan2(|a x b|, a.b): acos of a float dot product alone is limited
// to ~0.02 degrees near 1.
float angle_deg(glm::vec3 a, glm::vec3 b) {
  glm::dvec3 x = glm::normalize(glm::dvec3(a)), y = glm::normalize(glm::dvec3(b));
  return static_cast<float>(glm::degrees(std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y))));
}
}  // namespace

TEST(OctahedralNormals, RoundTripThroughSnorm16StaysWithinBound) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  float worst = 0.0f;
  for (int i = 0; i < 200000; ++i) {
    glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    glm::vec3 d = oct_decode(snorm16(oct_encode(n)));
    worst = std::max(worst, angle_deg(n, d));
  }
  // oct32 (2 x 16 bit) has a worst-case error of about 0.005 degrees (Cigolle et al. 2014, Table 1).
  EXPECT_LT(worst, 0.01f) << "worst angular error " << worst << " deg";
}

TEST(OctahedralNormals, AxesAndLowerHemisphereDecodeExactly) {
  const glm::vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                            glm::normalize(glm::vec3(1, 1, -1)), glm::normalize(glm::vec3(-1, 1, -1))};
  for (const auto& a : axes) EXPECT_LT(angle_deg(a, oct_decode(oct_encode(a))), 1e-3f);
}

TEST(OctahedralNormals, DegenerateInputDecodesToUnitVector) {
  glm::vec3 d = oct_decode(oct_encode(glm::vec3(0.0f)));
  EXPECT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
  EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
}

// Reversed-Z (spec 5.3.2): project a view-space point, store its depth as float32, reconstruct.
TEST(ReversedDepth, RoundTripKeepsRelativeDistanceError) {
  const float n = 0.01f, f = 10000.0f;
  glm::mat4 gl = glm::mat4(1.0f);
  gl[0][0] = 1.0f;
  gl[1][1] = 1.0f;
  gl[2][3] = -1.0f;  // w = -z
  gl[3][3] = 0.0f;
  glm::mat4 p = reversed_z_projection(gl, n, f, false);
  float worst = 0.0f;
  for (float t = n; t <= f; t *= 1.01f) {
    glm::vec4 c = p * glm::vec4(0.0f, 0.0f, -t, 1.0f);
    float depth = c.z / c.w;  // float32 storage
    ASSERT_GE(depth, 0.0f);
    ASSERT_LE(depth, 1.0f + 1e-6f);
    float back = reversed_depth_to_distance(depth, n, f);
    worst = std::max(worst, std::abs(back - t) / t);
  }
  // Float reversed Z keeps a near-constant relative error across the range (~1e-6 of float32).
  EXPECT_LT(worst, 1e-5f) << "worst relative error " << worst;
}

TEST(ReversedDepth, NearMapsToOneFarToZero) {
  glm::mat4 gl(1.0f);
  gl[2][3] = -1.0f;
  gl[3][3] = 0.0f;
  glm::mat4 p = reversed_z_projection(gl, 0.5f, 50.0f, false);
  glm::vec4 a = p * glm::vec4(0, 0, -0.5f, 1), b = p * glm::vec4(0, 0, -50.0f, 1);
  EXPECT_NEAR(a.z / a.w, 1.0f, 1e-6f);
  EXPECT_NEAR(b.z / b.w, 0.0f, 1e-6f);
  glm::mat4 o = reversed_z_projection(glm::mat4(1.0f), 1.0f, 9.0f, true);
  EXPECT_NEAR((o * glm::vec4(0, 0, -1.0f, 1)).z, 1.0f, 1e-6f);
  EXPECT_NEAR((o * glm::vec4(0, 0, -9.0f, 1)).z, 0.0f, 1e-6f);
}

TEST(Schlick, MatchesDefinitionAndLimits) {
  EXPECT_FLOAT_EQ(schlick_fresnel(0.04f, 1.0f), 0.04f);
  EXPECT_FLOAT_EQ(schlick_fresnel(0.04f, 0.0f), 1.0f);
  EXPECT_FLOAT_EQ(schlick_fresnel(0.04f, -0.5f), 1.0f);  // clamped: back-facing light
  for (float c = 0.0f; c <= 1.0f; c += 0.01f)
    EXPECT_NEAR(schlick_fresnel(0.2f, c), 0.2f + 0.8f * std::pow(1.0f - c, 5.0f), 1e-6f);
}

TEST(SpotFalloff, ZeroOutsideConeOneInsideSmoothOverBlend) {
  const glm::vec3 axis(0, 0, -1);
  const float half = glm::radians(30.0f), cone_cos = std::cos(half);
  const float smooth = (1.0f - cone_cos) * 0.2f;  // Blender: spot_blend = 0.2
  auto dir = [&](float deg) {
    float a = glm::radians(deg);
    return glm::vec3(std::sin(a), 0.0f, -std::cos(a));
  };
  EXPECT_FLOAT_EQ(spot_cone_falloff(dir(0.0f), axis, cone_cos, smooth), 1.0f);
  EXPECT_FLOAT_EQ(spot_cone_falloff(dir(31.0f), axis, cone_cos, smooth), 0.0f);
  EXPECT_FLOAT_EQ(spot_cone_falloff(dir(30.0f), axis, cone_cos, smooth), 0.0f);
  float prev = 1.0f;
  for (float deg = 0.0f; deg < 30.0f; deg += 0.25f) {  // monotone towards the edge
    float v = spot_cone_falloff(dir(deg), axis, cone_cos, smooth);
    EXPECT_LE(v, prev + 1e-6f);
    prev = v;
  }
  // Inside the blend band: Cycles' smoothstep of the cosine distance to the edge.
  float c = std::cos(glm::radians(28.0f));
  float t = (c - cone_cos) / smooth;
  EXPECT_NEAR(spot_cone_falloff(dir(28.0f), axis, cone_cos, smooth), t * t * (3 - 2 * t), 1e-5f);
  // No cone: unbounded.
  EXPECT_FLOAT_EQ(spot_cone_falloff(dir(80.0f), axis, -2.0f, 0.0f), 1.0f);
  // Hard edge with no blend.
  EXPECT_FLOAT_EQ(spot_cone_falloff(dir(29.9f), axis, cone_cos, 0.0f), 1.0f);
}

TEST(EmissionProfile, IsotropicOrCosine) {
  glm::vec3 axis(0, 0, -1), d = glm::normalize(glm::vec3(1, 0, -1));
  EXPECT_FLOAT_EQ(emission_profile(d, axis, 0.0f), 1.0f);
  EXPECT_NEAR(emission_profile(d, axis, 1.0f), std::sqrt(0.5f), 1e-6f);
  EXPECT_FLOAT_EQ(emission_profile(-axis, axis, 1.0f), 0.0f);  // behind an area light
}

TEST(PhongBrdf, LambertOnlyWhenNoSpecularAndNormalIncidence) {
  glm::vec3 n(0, 0, 1);
  glm::vec3 f = phong_brdf(glm::vec3(0.8f), glm::vec3(0.0f), 10.0f, 0.0f, n, n, n);
  EXPECT_NEAR(f.x, 0.8f / VCT_PI, 1e-6f);
}

TEST(PhongBrdf, DiffuseIsLambertAndNoSpecularLayerMeansNoFresnel) {
  glm::vec3 n(0, 0, 1), v(0, 0, 1);
  for (float deg : {0.0f, 45.0f, 89.0f}) {
    float a = glm::radians(deg);
    glm::vec3 l(std::sin(a), 0.0f, std::cos(a));
    // F0 = 0 (Principled Specular 0): pure Lambert at any angle, white Ks or not.
    EXPECT_NEAR(phong_brdf(glm::vec3(0.5f), glm::vec3(1.0f), 10.0f, 0.0f, n, l, v).x, 0.5f / VCT_PI, 1e-6f);
  }
  EXPECT_FLOAT_EQ(specular_fresnel(0.0f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(specular_fresnel(0.04f, 0.0f), 1.0f);
  // Mirror direction: diffuse + the normalised lobe's peak (ns + 2) / 2pi * F.
  glm::vec3 l = glm::normalize(glm::vec3(1, 0, 1)), r = glm::normalize(glm::vec3(-1, 0, 1));
  float f = schlick_fresnel(0.04f, glm::dot(n, l));
  EXPECT_NEAR(phong_brdf(glm::vec3(0.5f), glm::vec3(1.0f), 20.0f, 0.04f, n, l, r).x,
              0.5f / VCT_PI + f * 22.0f / (2 * VCT_PI), 1e-4f);
}

TEST(PhongBrdf, NormalisedLobeConservesEnergyAtNormalIncidence) {
  // Integrate f * cos over the hemisphere for a white pure-specular surface (F0 = 1): <= 1.
  glm::vec3 n(0, 0, 1);
  for (float ns : {1.0f, 10.0f, 100.0f}) {
    double sum = 0.0;
    const int steps = 400;
    for (int i = 0; i < steps; ++i)
      for (int j = 0; j < steps; ++j) {
        float theta = (i + 0.5f) / steps * VCT_PI / 2, phi = (j + 0.5f) / steps * 2 * VCT_PI;
        glm::vec3 v(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
        glm::vec3 f = phong_brdf(glm::vec3(0), glm::vec3(1), ns, 1.0f, n, n, v);
        sum += f.x * std::cos(theta) * std::sin(theta) * (VCT_PI / 2 / steps) * (2 * VCT_PI / steps);
      }
    EXPECT_LT(sum, 1.0 + 1e-2) << "ns=" << ns;
    EXPECT_GT(sum, 0.5) << "ns=" << ns;
  }
}

// The shader's roughness -> Phong exponent (roughness textures) against the exporter's formula
// written out: ns = 2 / alpha^2 - 2 with alpha = roughness^2 (Walter et al. 2007 eq. 30), alpha^2
// floored at 1e-4, ns clamped to 1..10000 (addon/export/material.py, phong_exponent).
TEST(PhongExponent, OfRoughnessMatchesTheExporter) {
  for (float r : {0.0f, 0.1f, 0.3f, 0.4f, 0.5f, 0.8f, 1.0f}) {
    double a2 = std::max(std::pow(double(r), 4.0), 1e-4);
    double ns = std::min(std::max(2.0 / a2 - 2.0, 1.0), 10000.0);
    EXPECT_NEAR(phong_exponent_of_roughness(r), ns, 1e-4 * ns) << r;
  }
  EXPECT_EQ(phong_exponent_of_roughness(-1.0f), 10000.0f);
  EXPECT_EQ(phong_exponent_of_roughness(2.0f), 1.0f);
}

TEST(MaterialUv, AffineMapAndItsLinearPartOnDerivatives) {
  glm::vec3 u_row(2.0f, 0.5f, 0.25f), v_row(-1.0f, 3.0f, 0.5f);
  glm::vec2 uv = material_uv(u_row, v_row, glm::vec2(0.2f, 0.4f));
  EXPECT_NEAR(uv.x, 2.0f * 0.2f + 0.5f * 0.4f + 0.25f, 1e-6f);
  EXPECT_NEAR(uv.y, -0.2f + 3.0f * 0.4f + 0.5f, 1e-6f);
  glm::vec2 d = material_duv(u_row, v_row, glm::vec2(0.01f, 0.0f));
  EXPECT_NEAR(d.x, 0.02f, 1e-7f);
  EXPECT_NEAR(d.y, -0.01f, 1e-7f);
}

TEST(LightFrustum, FitsSceneAndKeepsDepthOrder) {
  Light l;
  l.position = glm::vec3(0, 0, 5);
  l.direction = glm::vec3(0, 0, -1);
  l.fov = glm::radians(90.0f);
  LightFrustum fr = light_frustum(l, glm::vec3(-1, -1, 0), glm::vec3(1, 1, 1));
  EXPECT_GT(fr.near_plane, 0.0f);
  EXPECT_LE(fr.near_plane, 4.0f);
  EXPECT_GE(fr.far_plane, 5.0f);
  glm::vec4 a = fr.view_proj * glm::vec4(0, 0, 1, 1), b = fr.view_proj * glm::vec4(0, 0, 0, 1);
  EXPECT_GT(a.z / a.w, b.z / b.w);  // reversed: closer is larger
  // Distant light at any scale keeps the scene inside [0, 1] depth.
  for (float scale : {1e-3f, 1.0f, 1e4f}) {
    Light s;
    s.distant = true;
    s.direction = glm::normalize(glm::vec3(1, 1, -2));
    LightFrustum d = light_frustum(s, glm::vec3(-scale), glm::vec3(scale));
    for (int i = 0; i < 8; ++i) {
      glm::vec3 c(i & 1 ? scale : -scale, i & 2 ? scale : -scale, i & 4 ? scale : -scale);
      glm::vec4 p = d.view_proj * glm::vec4(c, 1);
      EXPECT_GE(p.z, 0.0f);
      EXPECT_LE(p.z, 1.0f);
      EXPECT_LE(std::abs(p.x), 1.0f + 1e-5f);
      EXPECT_LE(std::abs(p.y), 1.0f + 1e-5f);
    }
  }
}

#include "voxel_grid.h"

TEST(VoxelGrid, LongestAxisGetsResolutionOthersPowersOfTwo) {
  std::string warn;
  // An elongated atrium, 2:1:1 -> the spec's 128x64x64.
  VoxelGridLayout g = fit_voxel_grid(glm::vec3(0), glm::vec3(40, 20, 20), 128, 2048, &warn);
  EXPECT_EQ(g.dims, glm::ivec3(128, 64, 64));
  EXPECT_TRUE(warn.empty());
  EXPECT_EQ(g.levels, 7);
  // Covers the box with cubic voxels on the lattice: 2^(k/64) m, the finest that holds 40 m in
  // 128 voxels with the origin rounded to whole voxels (at most 3 % coarser than 40 / 128).
  glm::vec3 e = g.extent();
  EXPECT_GE(e.x, 40.0f);
  EXPECT_GE(e.y, 20.0f);
  EXPECT_GE(g.voxel_size, 40.0f / 128.0f);
  EXPECT_LE(g.voxel_size, 40.0f / 128.0f * 1.03f);
  float k = 64.0f * std::log2(g.voxel_size);
  EXPECT_NEAR(k, std::round(k), 1e-3f);
  for (int a = 0; a < 3; ++a) {
    float o = g.origin[a] / g.voxel_size;
    EXPECT_NEAR(o, std::round(o), 1e-3f) << a;
    EXPECT_LE(g.origin[a], 0.0f);
  }
  // centred: the padding of the short axes (64 voxels for 20 m) is split between their sides
  EXPECT_NEAR(g.origin.y + 0.5f * e.y, 10.0f, g.voxel_size);
  EXPECT_EQ(g.content_lo, glm::vec3(0.0f));
  EXPECT_EQ(g.content_hi, glm::vec3(40, 20, 20));
  // The same bounds give the same grid (no state); moved by a hundredth of a voxel, the same
  // voxels on the same lattice.
  EXPECT_EQ(fit_voxel_grid(glm::vec3(0), glm::vec3(40, 20, 20), 128, 2048, &warn), g);
  VoxelGridLayout m = fit_voxel_grid(glm::vec3(0.003f), glm::vec3(40.003f, 20.003f, 20.003f), 128, 2048, &warn);
  EXPECT_EQ(m, g);
  // Flat scene: a plane still gets a grid.
  VoxelGridLayout f = fit_voxel_grid(glm::vec3(-5, -5, 0), glm::vec3(5, 5, 0), 64, 2048, &warn);
  EXPECT_EQ(f.dims.x, 64);
  EXPECT_EQ(f.dims.z, 1);
  EXPECT_EQ(f.levels, 1);
}

TEST(VoxelGrid, TooLargeForTheGpuIsReducedWithAWarning) {
  std::string warn;
  VoxelGridLayout g = fit_voxel_grid(glm::vec3(0), glm::vec3(1), 512, 2048, &warn);
  EXPECT_LE(6 * g.dims.x, 2048);
  EXPECT_EQ(g.dims.x, 256);
  EXPECT_NE(warn.find("using 256"), std::string::npos) << warn;
  // names the limit that was hit: six faces of 512 side by side, not the grid's own size
  EXPECT_NE(warn.find("3072 texels wide"), std::string::npos) << warn;
  EXPECT_NE(warn.find("allows 2048"), std::string::npos) << warn;
}

TEST(VoxelGrid, ResolutionThatIsNotAPowerOfTwoIsRoundedWithAWarning) {
  std::string warn;
  VoxelGridLayout g = fit_voxel_grid(glm::vec3(0), glm::vec3(1), 200, 16384, &warn);
  EXPECT_EQ(g.dims.x, 128);
  EXPECT_NE(warn.find("200 is rounded down to 128"), std::string::npos) << warn;
  warn.clear();
  fit_voxel_grid(glm::vec3(0), glm::vec3(1), 128, 16384, &warn);
  EXPECT_TRUE(warn.empty()) << warn;
}

TEST(VoxelGrid, ScaleInvariant) {
  std::string warn;
  for (float k : {1e-3f, 1.0f, 1e4f}) {
    VoxelGridLayout g = fit_voxel_grid(glm::vec3(-k), glm::vec3(k, 3 * k, k), 64, 2048, &warn);
    EXPECT_EQ(g.dims, glm::ivec3(32, 64, 32)) << k;
    // the finest ladder step 2^(j/64) m whose lattice grid holds the scene: at most 3 % (the
    // ladder's step and the origin's rounding) above 4 k / 64
    EXPECT_GE(g.voxel_size / k, 4.0f / 64.0f);
    EXPECT_LE(g.voxel_size / k, 4.0f / 64.0f * 1.03f);
    float j = 64.0f * std::log2(g.voxel_size);
    EXPECT_NEAR(j, std::round(j), 1e-3f);
  }
}
