#include "interop.h"
// World image lighting (docs/gi.md "Environment"): the world's equirect, resampled on the CPU onto
// a cube map whose box-filtered mips are the image prefiltered to wider and wider apertures. A
// cone of solid angle omega reads the level whose texels cover omega (trilinear, explicit LOD:
// no implicit derivatives, so no seam at the equirect's wrap, and the cube has no poles).
// environment_background is the image as the camera sees it: the same cube unless a light (the sun
// from the world image) was taken out of the lighting, whose disc the background still shows.
layout(binding = VCT_TEX_ENVIRONMENT) uniform samplerCube environment_map;
layout(binding = VCT_TEX_ENVIRONMENT_BACKGROUND) uniform samplerCube environment_background;

bool environment_present() { return frame.environment.w > 0.5; }

// Solid angle (sr) of a cone with ratio 2 tan(aperture / 2).
float cone_solid_angle(float cone_ratio) {
  return 2.0 * VCT_PI * (1.0 - inversesqrt(1.0 + 0.25 * cone_ratio * cone_ratio));
}

// The environment's radiance averaged over `solid_angle` around world direction dir. The level's
// texel width w matches the cone's spread rather than its area: a trilinear lookup spreads a box
// of width w by a tent of the same width (variance w^2 / 6), a cone of half-angle theta has
// variance theta^2 / 4 per axis, so w = sqrt(1.5) theta = sqrt(1.5 / pi) sqrt(omega): 0.53 levels
// finer than the texel of equal solid angle (which blurred a sharp horizon 6 % into the ring
// cones of the upper hemisphere, 50 % into the 5-cone set's lower one; docs/gi.md "Environment").
#define VCT_ENV_LOD_BIAS -0.533
float environment_lod(float solid_angle) {
  return clamp(0.5 * log2(max(solid_angle, 1e-12)) - frame.environment.z + VCT_ENV_LOD_BIAS, 0.0,
               frame.environment.y);
}
vec3 environment_radiance(vec3 dir, float solid_angle) {
  vec3 d = mat3(frame.environment_rotation) * dir;
  return frame.environment.x * textureLod(environment_map, d, environment_lod(solid_angle)).rgb;
}
// The same for the camera background (the whole image).
vec3 environment_background_radiance(vec3 dir, float solid_angle) {
  vec3 d = mat3(frame.environment_rotation) * dir;
  return frame.environment.x * textureLod(environment_background, d, environment_lod(solid_angle)).rgb;
}

// What a cone leaving the scene along dir sees: the environment prefiltered to the cone's
// aperture, or the uniform world colour `sky` when the world has no image.
vec3 sky_radiance(vec3 sky, vec3 dir, float cone_ratio) {
  return environment_present() ? environment_radiance(dir, cone_solid_angle(cone_ratio)) : sky;
}
