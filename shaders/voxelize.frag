#version 450 core
// Voxelization fragment stage (spec 5.3.6.2-5.3.6.5): conservative clip, then for each voxel the
// triangle crosses in this pixel's column, per voxel face (the faces chosen by the normal,
// Listing 4): opacity, diffuse emittance = direct diffuse light
// with PCF visibility plus emission (spec 8.1.4), and for bounces the averaged normal and albedo.
#include "interop.h"
#include "shading_math.h"
// (light is injected with PCF at most: voxel_light.glsl)
#define VCT_SHADOW_FILTER_MAX VCT_SHADOW_PCF
#include "shadows.glsl"
#include "lighting.glsl"
#include "voxel_common.glsl"
#define VCT_NOTE_EMITTANCE_CLIP
#include "voxel_light.glsl"

in vec3 gs_grid;
in vec3 gs_normal;
in vec2 gs_uv;
flat in vec4 gs_aabb;
flat in int gs_axis;
flat in vec2 gs_depth_range;
flat in vec2 gs_tri[3];
flat in vec3 gs_face_normal;
flat in float gs_depth_slope;

layout(binding = VCT_TEX_BASE_COLOR) uniform sampler2D base_color_tex;
layout(binding = VCT_TEX_PARAMS) uniform sampler2D params_tex;
layout(location = 0) uniform uint material_index;

layout(binding = VCT_IMG_COVERAGE, r32ui) uniform coherent uimage3D coverage_img;
layout(binding = VCT_IMG_EMITTANCE, r32ui) uniform coherent uimage3D emittance_img;
layout(binding = VCT_IMG_NORMAL, r32ui) uniform coherent uimage3D normal_img;
layout(binding = VCT_IMG_ALBEDO, r32ui) uniform coherent uimage3D albedo_img;
layout(binding = VCT_IMG_SURFACE, r32ui) uniform coherent uimage3D surface_img;
layout(binding = VCT_IMG_MATERIAL, r32ui) uniform coherent uimage3D material_img;
layout(std430, binding = VCT_SSBO_HDR_SUMS) coherent buffer HdrSums { uint hdr_sums[]; };

// Listing 7: moving average (eq. 5.4) of an RGBA8 value through compare-and-swap; alpha counts.
// (GLSL cannot pass format-qualified images to functions: `target` selects the image.)
#define VCT_AVG_EMITTANCE 0
#define VCT_AVG_NORMAL 1
#define VCT_AVG_ALBEDO 2
#define VCT_AVG_SURFACE 3
uint comp_swap(int target, ivec3 tc, uint expected, uint value) {
  if (target == VCT_AVG_EMITTANCE) return imageAtomicCompSwap(emittance_img, tc, expected, value);
  if (target == VCT_AVG_NORMAL) return imageAtomicCompSwap(normal_img, tc, expected, value);
  if (target == VCT_AVG_SURFACE) return imageAtomicCompSwap(surface_img, tc, expected, value);
  return imageAtomicCompSwap(albedo_img, tc, expected, value);
}

void atomic_average(int target, ivec3 tc, vec3 value) {
  value = clamp(value, 0.0, 1.0) * 255.0;
  uint new_value = pack_unorm4x8u(vec4(value + 0.5, 1.0));
  uint expected = 0u;
  for (int i = 0; i < 255; ++i) {
    uint current = comp_swap(target, tc, expected, new_value);
    if (current == expected || (current >> 24u) == 255u) break;
    vec4 c = unpack_unorm4x8u(current);
    vec4 n;
    n.rgb = (c.rgb * c.a + value) / (c.a + 1.0);
    n.a = c.a + 1.0;
    new_value = pack_unorm4x8u(n + vec4(0.5, 0.5, 0.5, 0.0));  // round, don't truncate
    expected = current;
  }
}

// CHDR (pack_chdr, voxel_common.glsl): the moving average of eq. 5.4 in the shared-scale word, through
// compare-and-swap; the count lives in the word, so a read and its update see the same mean.
void atomic_average_chdr(ivec3 tc, vec3 value) {
  uint new_value = pack_chdr(value, 1.0);
  uint expected = 0u;
  for (int i = 0; i < 255; ++i) {
    uint current = imageAtomicCompSwap(emittance_img, tc, expected, new_value);
    if (current == expected) break;
    vec4 c = unpack_chdr(current);
    new_value = pack_chdr(mix(c.rgb, value, 1.0 / min(c.a + 1.0, 64.0)), c.a + 1.0);
    expected = current;
  }
}

// HDR: 64-bit fixed-point sums from two 32-bit atomic adds with carry. Integer addition is
// order-independent, so the result is the same every run, whatever the fragment order.
void atomic_add_fixed(uint word, float value) {
  uvec2 f = hdr_fixed(value);
  uint lo = f.x, hi = f.y;
  uint old = atomicAdd(hdr_sums[word], lo);
  if (old + lo < old) hi += 1u;  // carry out of the low word
  if (hi != 0u) atomicAdd(hdr_sums[word + 1u], hi);
}

// Fraction of the pixel covered by the triangle: the exact area of the triangle clipped to the
// pixel square (Sutherland-Hodgman, four planes; at most 7 vertices). The surface's area in
// voxel v, as a share of the voxel's face along the dominant axis; the other axes' faces get it
// scaled by |n_k| / |n_dom| (the patch's projected areas), in write_side.
// `cov_centre`: the centre of the covered part (pixel units), where the surface's textures are
// read: the pixel's centre may lie off the triangle, where its UVs run past the texture's edge.
float pixel_coverage(out vec2 cov_centre) {
  vec2 lo = floor(gl_FragCoord.xy), hi = lo + 1.0;
  cov_centre = lo + 0.5;
  vec2 a = gs_tri[0], b = gs_tri[1], c = gs_tri[2];
  // Fast paths: a triangle inside the pixel (most triangles of a dense mesh) covers its own area;
  // a pixel inside the triangle (most pixels of a large one) is covered whole.
  vec2 tmin = min(a, min(b, c)), tmax = max(a, max(b, c));
  float twice_area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
  if (all(greaterThanEqual(tmin, lo)) && all(lessThanEqual(tmax, hi))) {
    cov_centre = (a + b + c) / 3.0;
    return min(0.5 * abs(twice_area), 1.0);
  }
  float sgn = twice_area >= 0.0 ? 1.0 : -1.0;
  bool whole = true;
  for (int k = 0; k < 4 && whole; ++k) {
    vec2 q = vec2((k & 1) == 0 ? lo.x : hi.x, (k & 2) == 0 ? lo.y : hi.y);
    whole = sgn * ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)) >= 0.0 &&
            sgn * ((c.x - b.x) * (q.y - b.y) - (c.y - b.y) * (q.x - b.x)) >= 0.0 &&
            sgn * ((a.x - c.x) * (q.y - c.y) - (a.y - c.y) * (q.x - c.x)) >= 0.0;
  }
  if (whole) return 1.0;
  vec2 poly[8], next[8];
  poly[0] = a;
  poly[1] = b;
  poly[2] = c;
  int count = 3;
  for (int plane = 0; plane < 4; ++plane) {
    int axis = plane & 1;
    float bound = plane < 2 ? lo[axis] : hi[axis];
    float side = plane < 2 ? 1.0 : -1.0;  // inside: side * (p - bound) >= 0
    int m = 0;
    for (int i = 0; i < count; ++i) {
      vec2 p0 = poly[i], p1 = poly[(i + 1) % count];
      float d0 = side * (p0[axis] - bound), d1 = side * (p1[axis] - bound);
      if (d0 >= 0.0) next[m++] = p0;
      if ((d0 >= 0.0) != (d1 >= 0.0)) next[m++] = mix(p0, p1, d0 / (d0 - d1));
    }
    count = m;
    for (int i = 0; i < count; ++i) poly[i] = next[i];
    if (count < 3) return 0.0;
  }
  float area = 0.0;
  vec2 moment = vec2(0.0);
  for (int i = 0; i < count; ++i) {
    vec2 p0 = poly[i], p1 = poly[(i + 1) % count];
    float w = p0.x * p1.y - p1.x * p0.y;
    area += w;
    moment += (p0 + p1) * w;
  }
  if (abs(area) > 1e-12) cov_centre = clamp(moment / (3.0 * area), lo, hi);
  return clamp(0.5 * abs(area), 0.0, 1.0);
}

// Writes the surface (normal n) into voxel v: coverage (fixed point, summed), emittance, normal
// and albedo of the faces the normal picks (Listing 4). `coverage`: share of the voxel's face
// along the dominant axis that this fragment's patch covers.
void write_side(ivec3 v, vec3 n, float coverage, vec3 radiance, vec3 albedo, int flags) {
  ivec3 faces = voxel_faces_of_normal(n);
  // projected areas from the triangle's own plane (the shading normal may lean elsewhere)
  vec3 a = abs(gs_face_normal);
  float dominant = max(a[gs_axis], 1e-6);
  for (int k = 0; k < 3; ++k) {
    if (faces[k] < 0) continue;
    ivec3 tc = voxel_texel(v, faces[k]);
    float c = min(coverage * a[k] / dominant, 1.0);
    imageAtomicAdd(coverage_img, tc, uint(c * VCT_COVERAGE_ONE + 0.5));
    if ((flags & VCT_GI_RADIANCE) == 0) continue;
    int mode = voxel.modes.x;
    if (mode == VCT_EMITTANCE_LDR) {
      atomic_average(VCT_AVG_EMITTANCE, tc, radiance);
    } else if (mode == VCT_EMITTANCE_CHDR) {
      atomic_average_chdr(tc, radiance);
    } else {
      uint base = uint(voxel_linear_index(tc)) * uint(VCT_HDR_WORDS);
      atomic_add_fixed(base + 0u, radiance.r);
      atomic_add_fixed(base + 2u, radiance.g);
      atomic_add_fixed(base + 4u, radiance.b);
      atomicAdd(hdr_sums[base + 6u], 1u);
    }
    if ((flags & VCT_GI_NORMALS) != 0) {
      atomic_average(VCT_AVG_NORMAL, tc, n * 0.5 + 0.5);
      atomic_average(VCT_AVG_ALBEDO, tc, albedo);
    }
    if ((flags & VCT_GI_RELIGHT) != 0) {
      // what light re-injection needs besides normal and albedo: where the surface lies in the
      // voxel (the point its light was computed at) and whose emission it carries
      atomic_average(VCT_AVG_SURFACE, tc, encode_surface_point(gs_grid - vec3(v)));
      imageAtomicMax(material_img, tc, material_index + 1u);
    }
  }
}

void main() {
  vec2 mesh_dx = dFdx(gs_uv), mesh_dy = dFdy(gs_uv);  // (see material_duv)
  // Software conservative rasterization, second half: clip to the grown bounding box.
  vec3 vdims = voxel_view_dims(gs_axis);
  if (voxel.modes.y == VCT_RASTER_SOFTWARE) {
    vec2 ndc = gl_FragCoord.xy / vdims.xy * 2.0 - 1.0;
    if (any(lessThan(ndc, gs_aabb.xy)) || any(greaterThan(ndc, gs_aabb.zw))) discard;
  }
  // Every voxel the triangle crosses within this pixel's column along the dominant axis (up to
  // three at 45 degrees), not only the one at the pixel centre's depth: one voxel per fragment
  // leaves diagonal staircases that cones slip through.
  vec3 view_pos = gs_axis == 0 ? gs_grid.yzx : (gs_axis == 1 ? gs_grid.zxy : gs_grid.xyz);
  // (the pixel centre's own depth always counts: conservative expansion may put it outside
  // the triangle's depth range)
  float z0 = min(clamp(view_pos.z - gs_depth_slope, gs_depth_range.x, gs_depth_range.y), view_pos.z);
  float z1 = max(clamp(view_pos.z + gs_depth_slope, gs_depth_range.x, gs_depth_range.y), view_pos.z);
  int k_lo = int(floor(z0)), k_hi = min(int(floor(z1)), k_lo + 2);
  vec2 cov_centre;
  float coverage = pixel_coverage(cov_centre);
  if (coverage <= 0.0) return;
  GpuMaterial m = materials.items[material_index];
  // (UVs are affine across the pixel: an orthographic projection)
  vec2 mesh_uv = gs_uv + mesh_dx * (cov_centre.x - gl_FragCoord.x) + mesh_dy * (cov_centre.y - gl_FragCoord.y);
  vec2 uv = material_uv(m.uv_u.xyz, m.uv_v.xyz, mesh_uv);
  vec2 uv_dx = material_duv(m.uv_u.xyz, m.uv_v.xyz, mesh_dx);
  vec2 uv_dy = material_duv(m.uv_u.xyz, m.uv_v.xyz, mesh_dy);
  vec4 params = vec4(0.0, 0.0, 0.0, 1.0);
  if (m.textures.w != 0) params = textureGrad(params_tex, uv, uv_dx, uv_dy);
  if (m.uv_v.w >= 0.0) {
    // Alpha-tested surfaces: a constant alpha below the threshold is no surface; a texture's
    // alpha, filtered to the voxel's footprint by its mips, is the share of it that is there
    // (exact for the 0/1 alpha of cut-outs; docs/mapping.md).
    if (m.uv_u.w < m.uv_v.w || m.uv_u.w <= 0.0) return;
    if ((m.textures.w & VCT_PARAM_ALPHA) != 0) coverage *= clamp(params.a, 0.0, 1.0);
    if (coverage <= 0.0) return;
  }

  vec3 n = gs_normal;
  float len = length(n);
  n = len > 1e-20 ? n / len : vec3(0.0, 0.0, 1.0);
  int flags = voxel.modes.z;
  vec3 albedo = vec3(0.0), radiance = vec3(0.0);
  if ((flags & VCT_GI_RADIANCE) != 0) {
    albedo = m.kd.rgb;
    if (m.textures.x != 0) albedo *= textureGrad(base_color_tex, uv, uv_dx, uv_dy).rgb;
    // a metallic texel's diffuse albedo is base (1 - metallic), as in the deferred pass
    if ((m.textures.w & VCT_PARAM_METALLIC) != 0) albedo *= 1.0 - clamp(params.g, 0.0, 1.0);
    albedo = clamp(albedo, 0.0, 1.0);
    vec3 p = voxel.origin_voxel.xyz + gs_grid * voxel.origin_voxel.w;
    radiance = side_radiance(p, n, albedo, m);
    note_emittance_clip(radiance);
  }
  // Only the side the normal points to is written. Writing the back side too (Blender surfaces
  // are two-sided) puts a face looking back at every surface's own cones into the coarse voxels
  // that hold the surface: AO next to a floor fell from 1.0 to 0.08 (docs/gi.md).
  // The pixel's patch is shared among the voxels of its depth range, by the depth each holds.
  for (int k = k_lo; k <= k_hi; ++k) {
    vec3 cell = vec3(floor(view_pos.xy), float(k));
    ivec3 v = ivec3(gs_axis == 0 ? cell.zxy : (gs_axis == 1 ? cell.yzx : cell.xyz));
    // geometry on the content box's side (the scene's bounds: walls of a closed room) belongs to
    // the voxels inside it, whichever way rasterization rounds; what lies farther out
    // (conservative expansion, geometry outside the fitted box) is dropped — the traces and the
    // mips read nothing outside the box (docs/gi.md "Content box"). gs_grid is the pixel's
    // centre: a pixel overlapping the box has it within half a voxel.
    if (any(lessThan(gs_grid, voxel.content_lo.xyz - 0.501)) ||
        any(greaterThan(gs_grid, voxel.content_hi.xyz + 0.501))) continue;
    v = clamp(v, voxel_content_cell_lo(0), voxel_content_cell_hi(0));
    float share = z1 - z0 > 1e-4 ? (min(z1, float(k + 1)) - max(z0, float(k))) / (z1 - z0) : 1.0;
    if (share <= 0.0) continue;
    write_side(v, n, coverage * share, radiance, albedo, flags);
  }
}
