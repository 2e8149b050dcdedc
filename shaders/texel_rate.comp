#version 450 core
// The GPU's sustained 3D sample rate (vct_bench --texel-rate, docs/performance.md "Texel rate"):
// every invocation walks a cone-like path through a 3D texture of the voxel grid's size and
// format, one textureLod per step at a fractional, growing lod (trilinear within and between
// mips, as the tracer's sampler filters), neighbouring invocations on neighbouring paths as
// neighbouring pixels' cones are.
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler3D tex;
layout(std430, binding = 0) writeonly buffer Sink { vec4 sink[]; };
layout(location = 0) uniform int steps;      // samples per invocation
layout(location = 1) uniform float max_lod;

void main() {
  vec2 uv = (vec2(gl_GlobalInvocationID.xy) + 0.5) / vec2(gl_NumWorkGroups.xy * gl_WorkGroupSize.xy);
  vec3 p = vec3(uv, 0.05);
  vec3 d = normalize(vec3(uv - 0.5, 1.0));
  vec4 acc = vec4(0.0);
  float dist = 0.004;
  for (int i = 0; i < steps; ++i) {
    float lod = min(log2(1.0 + float(i) * 0.25), max_lod);
    acc += textureLod(tex, fract(p + d * dist), lod);
    dist += 0.004 * exp2(lod);
  }
  if (acc.x == -1.0) sink[gl_LocalInvocationIndex] = acc;  // never true; keeps the samples live
}
