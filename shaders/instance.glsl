// The instance being drawn (GpuScene::draw_all sets its index): object-space vertices to world
// space on the GPU, so that a transform edit re-uploads one matrix, not the mesh.
#ifndef VCT_INSTANCE_GLSL
#define VCT_INSTANCE_GLSL
layout(location = VCT_LOC_INSTANCE) uniform uint instance_index;

vec3 instance_position(vec3 p) {
  return (instances.items[instance_index].model * vec4(p, 1.0)).xyz;
}

// Normals by the cofactor matrix (inverse transpose up to a positive scale), renormalised; a
// zero-scale instance's collapsed normal falls back to +Z rather than NaN.
vec3 instance_normal(vec3 n) {
  vec3 w = mat3(instances.items[instance_index].normal) * n;
  float len = length(w);
  return len > 1e-20 ? w / len : vec3(0.0, 0.0, 1.0);
}
#endif
