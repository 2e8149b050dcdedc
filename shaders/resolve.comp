#version 450 core
// The image's last pass before read-back (docs/native-api.md "Read-back"): every channel that is
// NaN or +-Inf becomes 0, and the pixels that had one are counted (stats['nonfinite_pixels']).
// The test is on the bits (exponent all ones), so no compiler's fast-math can fold it away. For a
// half-float read-back the values are clamped to the float16 range first (65504 stays finite)
// and written to half_image, which is read back in its own format (no float32 -> float16
// conversion in the driver).
#include "interop.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba32f) uniform image2D image;
layout(binding = 1, rgba16f) uniform writeonly image2D half_image;
layout(std430, binding = VCT_SSBO_NONFINITE) buffer NonFinite { uint nonfinite_pixels; };
layout(location = 0) uniform int half_range;

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(pixel, imageSize(image)))) return;
  vec4 c = imageLoad(image, pixel);
  uvec4 exponent = floatBitsToUint(c) & uvec4(0x7f800000u);
  bvec4 bad = equal(exponent, uvec4(0x7f800000u));
  bool changed = any(bad);
  if (changed) {
    atomicAdd(nonfinite_pixels, 1u);
    c = vec4(bad.x ? 0.0 : c.x, bad.y ? 0.0 : c.y, bad.z ? 0.0 : c.z, bad.w ? 0.0 : c.w);
  }
  if (changed) imageStore(image, pixel, c);
  if (half_range != 0) imageStore(half_image, pixel, clamp(c, vec4(-65504.0), vec4(65504.0)));
}
