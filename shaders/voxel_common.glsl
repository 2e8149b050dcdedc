#include "interop.h"
#include "shading_math.h"
// The anisotropic voxel grid (spec 5.3.6.3): six faces packed along X (Listing 6). Face 2k+1 holds
// surfaces whose normal points along +axis k, face 2k those along -axis k. A trace travelling along
// +k meets the surfaces facing -k, so it reads face 2k (Listing 15).

vec3 voxel_view_dims(int axis) {
  vec3 d = vec3(voxel.dims.xyz);
  return axis == 0 ? d.yzx : (axis == 1 ? d.zxy : d.xyz);
}

// The faces a surface with normal n is written to: per axis, the face its normal points to
// (Listing 4), but only where the normal has a real component along that axis (|n_k| >= 0.25, and
// always the dominant axis): the spec writes all three, which makes an axis-aligned floor opaque to
// every cone with a horizontal component and collapses AO near floors. -1 marks a skipped face.
ivec3 voxel_faces_of_normal(vec3 n) {
  vec3 a = abs(n);
  float dominant = max(a.x, max(a.y, a.z));
  bvec3 use = bvec3(a.x >= 0.25 || a.x == dominant, a.y >= 0.25 || a.y == dominant,
                    a.z >= 0.25 || a.z == dominant);
  return ivec3(use.x ? (n.x >= 0.0 ? 1 : 0) : -1, use.y ? (n.y >= 0.0 ? 3 : 2) : -1,
               use.z ? (n.z >= 0.0 ? 5 : 4) : -1);
}

ivec3 voxel_texel(ivec3 v, int face) {
  return ivec3(v.x + face * voxel.dims.x, v.y, v.z);
}

int voxel_linear_index(ivec3 tc) {
  return (tc.z * voxel.dims.y + tc.y) * (6 * voxel.dims.x) + tc.x;
}

// One mip of a packed anisotropic texture (Listing 15): the three faces facing the trace's
// origin, each trilinear, weighted by the squared direction; coordinates clamped to each face's
// box shrunk by half a voxel so that faces never bleed into each other.
vec4 voxel_sample_mip(sampler3D tex, vec3 tc, vec3 dir, float lod) {
  ivec3 d = max(voxel.dims.xyz >> int(lod), ivec3(1));
  vec3 h = 0.5 / vec3(d);
  vec3 c = clamp(tc, h, 1.0 - h);
  vec3 w = dir * dir;
  vec3 face = vec3(dir.x >= 0.0 ? 0.0 : 1.0, dir.y >= 0.0 ? 2.0 : 3.0, dir.z >= 0.0 ? 4.0 : 5.0);
  vec4 sx = textureLod(tex, vec3((c.x + face.x) / 6.0, c.y, c.z), lod);
  vec4 sy = textureLod(tex, vec3((c.x + face.y) / 6.0, c.y, c.z), lod);
  vec4 sz = textureLod(tex, vec3((c.x + face.z) / 6.0, c.y, c.z), lod);
  // Faces are written only along the surface normal's real components (voxel_faces_of_normal),
  // so a wall facing -y has no x face: renormalise the blend over the faces that hold a surface,
  // else an oblique cone would see only d.y^2 of the wall's opacity and light.
  float present = w.x * step(1e-4, sx.a) + w.y * step(1e-4, sy.a) + w.z * step(1e-4, sz.a);
  vec4 r = w.x * sx + w.y * sy + w.z * sz;
  return present > 1e-6 ? r / present : vec4(0.0);
}

// Listing 14: lerp between the two closest mips.
vec4 voxel_sample(sampler3D tex, vec3 tc, vec3 dir, float lod) {
  float lo = floor(lod);
  vec4 a = voxel_sample_mip(tex, tc, dir, lo);
  if (lo == lod) return a;
  return mix(a, voxel_sample_mip(tex, tc, dir, lo + 1.0), lod - lo);
}

// Listing 16 (Engel et al. 2004): opacity for a step `factor` times the nominal one.
float correct_opacity(float opacity, float factor) {
  return 1.0 - pow(1.0 - clamp(opacity, 0.0, 1.0), factor);
}

struct ConeResult {
  vec3 radiance;     // gathered emitted radiance (premultiplied, front to back)
  float opacity;     // accumulated opacity
  float occlusion;   // distance-weighted occlusion for AO (spec 5.3.6.12)
  bool escaped;      // left the grid with transparency left: the rest sees the sky
};

// Listing 10, in world units: first sample one mip-0 voxel along the direction (Listing 12) to
// leave the starting voxel; sphere diameter = distance * cone ratio; step = diameter * step scale;
// lod = log2(diameter / first step). The opacity correction is relative to the sample's own
// footprint (step / diameter), so halving the step scale does not double the accumulated opacity.
ConeResult cone_trace(sampler3D tex, vec3 origin, vec3 dir, float cone_ratio, float max_dist) {
  float v = voxel.origin_voxel.w;
  float min_dist = v / max(max(abs(dir.x), abs(dir.y)), max(abs(dir.z), 1e-6));
  float max_lod = float(voxel.dims.w - 1);
  float dist = min_dist;
  float step_len = min_dist;
  float ao_range = max(voxel.trace2.y, 1e-6);
  ConeResult r = ConeResult(vec3(0.0), 0.0, 0.0, false);
  vec3 inv_extent = 1.0 / voxel.extent.xyz;
  for (int i = 0; i < 512; ++i) {
    if (dist > max_dist || r.opacity >= voxel.trace.y) return r;
    vec3 tc = (origin + dir * dist - voxel.origin_voxel.xyz) * inv_extent;
    if (any(lessThan(tc, vec3(0.0))) || any(greaterThan(tc, vec3(1.0)))) {
      r.escaped = true;
      return r;
    }
    float diameter = max(dist * cone_ratio, min_dist);
    float lod = clamp(log2(diameter / min_dist) + voxel.trace.z, 0.0, max_lod);
    vec4 s = voxel_sample(tex, tc, dir, lod);
    float a = correct_opacity(s.a, step_len / diameter);
    vec3 e = s.a > 1e-6 ? s.rgb * (a / s.a) : vec3(0.0);
    r.radiance += (1.0 - r.opacity) * e;
    // Obscurance (Zhukov et al. 1998): occluders count less the farther they are.
    r.occlusion += (1.0 - r.occlusion) * a / (1.0 + dist / ao_range);
    r.opacity += (1.0 - r.opacity) * a;
    float next = diameter * voxel.trace.x;
    dist += next;
    step_len = next;
  }
  return r;
}

// Diffuse cone sets over the hemisphere (1, 5, 9, 16 cones): directions in the tangent frame
// (z = normal), cosine weights normalised to 1, and the aperture that tiles the hemisphere.
int cone_set_size(int n) { return n >= 16 ? 16 : (n >= 9 ? 9 : (n >= 5 ? 5 : 1)); }

float cone_set_ratio(int n) {
  // 2 tan(aperture / 2): 1 cone 120 deg, 5 cones 70 deg, 9 cones 55 deg, 16 cones 40 deg.
  return n >= 16 ? 0.7279 : (n >= 9 ? 1.0411 : (n >= 5 ? 1.4004 : 3.4641));
}

// Polar angle of the rings of each set (the centre cone is at 0).
float cone_ring_theta(int n, int i) {
  if (n == 16) return radians(i <= 5 ? 30.0 : 62.0);
  return radians(n == 5 ? 48.0 : 52.0);
}

// Sum of the cosine weights of a set, to normalise them to 1.
float cone_set_weight_sum(int n) {
  if (n == 16) return 1.0 + 5.0 * cos(radians(30.0)) + 10.0 * cos(radians(62.0));
  return 1.0 + float(n - 1) * cos(cone_ring_theta(n, 1));
}

// Cone i of set n: xyz direction (tangent space), w its weight (cosine weight, each cone
// covering about the same solid angle, normalised over the set).
vec4 cone_set_cone(int n, int i) {
  if (n == 1) return vec4(0.0, 0.0, 1.0, 1.0);
  float theta = 0.0, phi = 0.0;
  if (i > 0) {
    theta = cone_ring_theta(n, i);
    if (n == 16) {
      bool inner = i <= 5;
      phi = inner ? float(i - 1) * (2.0 * VCT_PI / 5.0) : (float(i - 6) + 0.5) * (2.0 * VCT_PI / 10.0);
    } else {
      phi = float(i - 1) * (2.0 * VCT_PI / float(n - 1));
    }
  }
  vec3 d = vec3(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
  return vec4(d, cos(theta) / cone_set_weight_sum(n));
}

mat3 tangent_frame(vec3 n) {
  vec3 t = normalize(abs(n.z) < 0.999 ? cross(n, vec3(0.0, 0.0, 1.0)) : cross(n, vec3(1.0, 0.0, 0.0)));
  return mat3(t, cross(n, t), n);
}
