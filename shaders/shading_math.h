// Shading math shared by the GLSL shaders and the C++ unit tests: the tests check the very code
// the GPU runs. Written in the common subset of GLSL 4.50 and GLM.
#ifndef VCT_SHADING_MATH_H
#define VCT_SHADING_MATH_H

#ifdef __cplusplus
#include <glm/glm.hpp>
namespace vct::shading {
using namespace glm;
#define VCT_FN inline
#else
#define VCT_FN
#endif

#define VCT_PI 3.14159265358979f

// Octahedral normal encoding (Cigolle et al. 2014, "oct32"; spec 5.3.4). Output in [-1, 1]^2,
// stored in RG16_SNORM.
VCT_FN vec2 sign_not_zero(vec2 v) {
  return vec2(v.x >= 0.0f ? 1.0f : -1.0f, v.y >= 0.0f ? 1.0f : -1.0f);
}

VCT_FN vec2 oct_encode(vec3 n) {
  float l1 = abs(n.x) + abs(n.y) + abs(n.z);
  vec2 p = l1 > 0.0f ? vec2(n.x, n.y) / l1 : vec2(0.0f);
  float z = l1 > 0.0f ? n.z / l1 : 1.0f;
  return z >= 0.0f ? p : (vec2(1.0f) - abs(vec2(p.y, p.x))) * sign_not_zero(p);
}

VCT_FN vec3 oct_decode(vec2 e) {
  vec3 v = vec3(e.x, e.y, 1.0f - abs(e.x) - abs(e.y));
  if (v.z < 0.0f) {
    vec2 w = (vec2(1.0f) - abs(vec2(v.y, v.x))) * sign_not_zero(vec2(v.x, v.y));
    v.x = w.x;
    v.y = w.y;
  }
  return normalize(v);
}

// Schlick's Fresnel approximation (spec eq. 5.2).
VCT_FN float schlick_fresnel(float f0, float cos_theta) {
  float m = 1.0f - clamp(cos_theta, 0.0f, 1.0f);
  float m2 = m * m;
  return f0 + (1.0f - f0) * m2 * m2 * m;
}

// Angular falloff of a spotlight, as Blender/Cycles 3.4 shape a spot: zero outside the cone,
// smoothstep over the blend band inside its edge. cone_cos < -1 means no cone (a square frustum
// bounds the light instead). to_point: unit vector from the light to the shaded point.
VCT_FN float spot_cone_falloff(vec3 to_point, vec3 axis, float cone_cos, float cone_smooth) {
  if (cone_cos < -1.0f) return 1.0f;
  float c = dot(to_point, axis);
  if (c <= cone_cos) return 0.0f;
  float t = c - cone_cos;
  if (cone_smooth > 0.0f && t < cone_smooth) {
    float f = t / cone_smooth;
    return f * f * (3.0f - 2.0f * f);
  }
  return 1.0f;
}

// Cosine emission profile around an axis: 1 for isotropic lights (power 0), the Lambertian lobe of
// an area light or Cycles' extra spot cosine (power 1).
VCT_FN float emission_profile(vec3 to_point, vec3 axis, float power) {
  if (power <= 0.0f) return 1.0f;
  return pow(max(dot(to_point, axis), 0.0f), power);
}

// Fresnel of the specular layer: Schlick with F0 (eq. 5.2); a material without a specular layer
// (F0 = 0: Principled "Specular" 0) reflects nothing, even at grazing angles, as in Cycles.
VCT_FN float specular_fresnel(float f0, float cos_theta) {
  return f0 > 0.0f ? schlick_fresnel(f0, cos_theta) : 0.0f;
}

// BRDF of spec eq. 5.1 with the Lambert and Phong lobes normalised (1/pi, (n+2)/(2 pi)) so that
// radiance matches the reference, Cycles 3.4's Principled BSDF, which adds its specular layer on
// top of the diffuse one: eq. 5.1's (1 - F) weight on the diffuse is left out (measured against
// Cycles it removed up to 85 % of the diffuse at grazing light).
// The specular lobe of phong_brdf per unit of specular colour Ks: Fresnel times the normalised
// Phong lobe (the render passes keep it apart from the diffuse lobe).
VCT_FN float phong_glossy(float ns, float f0, vec3 n, vec3 l, vec3 v) {
  float fresnel = specular_fresnel(f0, dot(n, l));
  vec3 r = reflect(-l, n);
  float lobe = pow(max(dot(r, v), 0.0f), ns) * (ns + 2.0f) / (2.0f * VCT_PI);
  return fresnel * lobe;
}

VCT_FN vec3 phong_brdf(vec3 kd, vec3 ks, float ns, float f0, vec3 n, vec3 l, vec3 v) {
  return kd / VCT_PI + ks * phong_glossy(ns, f0, n, l, v);
}

// Phong exponent of a Blender roughness (as addon/export/material.py's phong_exponent: the
// Phong lobe as wide as the Beckmann lobe of slope alpha = roughness^2, ns = 2 / alpha^2 - 2,
// Walter et al. 2007 eq. 30; alpha^2 floored at 1e-4, ns clamped to 1..10000), for roughness
// textures.
VCT_FN float phong_exponent_of_roughness(float roughness) {
  float r = clamp(roughness, 0.0f, 1.0f);
  float alpha2 = max(r * r * r * r, 1e-4f);
  return clamp(2.0f / alpha2 - 2.0f, 1.0f, 10000.0f);
}

// A material's texture coordinates (its Mapping node as a 2D affine map: rows u_row, v_row),
// and the map's linear part applied to a UV derivative. Shaders sample material textures with
// textureGrad and the derivatives of the mesh UVs (taken first, in uniform control flow) mapped
// by material_duv: implicit derivatives are undefined after the alpha test's discard, which is
// not uniform across a 2x2 quad.
VCT_FN vec2 material_uv(vec3 u_row, vec3 v_row, vec2 uv) {
  return vec2(dot(u_row, vec3(uv, 1.0f)), dot(v_row, vec3(uv, 1.0f)));
}
VCT_FN vec2 material_duv(vec3 u_row, vec3 v_row, vec2 duv) {
  return vec2(dot(vec2(u_row), duv), dot(vec2(v_row), duv));
}

// Interleaved gradient noise (Jimenez 2014), extended to 3D as in spec Listing 3.
VCT_FN float interleaved_gradient_noise(vec2 uv) {
  return fract(52.9829189f * fract(dot(uv, vec2(0.06711056f, 0.00583715f))));
}

VCT_FN float interleaved_gradient_noise3(vec3 p) {
  float ign = interleaved_gradient_noise(vec2(p.x, p.y));
  return interleaved_gradient_noise(vec2(ign, p.z));
}

// View distance from a reversed, zero-to-one perspective depth (near -> 1, far -> 0).
VCT_FN float reversed_depth_to_distance(float depth, float near_plane, float far_plane) {
  return near_plane * far_plane / (depth * (far_plane - near_plane) + near_plane);
}

#ifdef __cplusplus
}  // namespace vct::shading
#endif
#undef VCT_FN
#endif
