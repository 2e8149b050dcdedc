#include "interop.h"
#include "shading_math.h"
#include "environment.glsl"

// vct_bench's texel-rate count (docs/performance.md "Texel rate"), only in the VCT_COUNT_SAMPLES
// variants: the 3D texture samples (textureLod) this invocation issued, diffuse gather (and
// bounce) and specular cone apart, added once at the end of main to the pass's 64-bit counters
// (slot: 0 deferred, 1 sub-sampled gather, 2 bounce; [lo, hi] diffuse then specular).
#ifdef VCT_COUNT_SAMPLES
uint vct_samples_diffuse = 0u, vct_samples_specular = 0u;
bool vct_counting_specular = false;
layout(std430, binding = VCT_SSBO_SAMPLES) buffer VctSampleCounts { uint vct_sample_counts[]; };
void vct_add_count(int i, uint n) {
  if (n == 0u) return;
  uint old = atomicAdd(vct_sample_counts[i], n);
  if (old + n < old) atomicAdd(vct_sample_counts[i + 1], 1u);  // carry into the high word
}
void vct_flush_samples(int slot) {
  vct_add_count(4 * slot, vct_samples_diffuse);
  vct_add_count(4 * slot + 2, vct_samples_specular);
}
#define VCT_COUNT_SAMPLES_ADD(n) \
  if (vct_counting_specular) vct_samples_specular += uint(n); else vct_samples_diffuse += uint(n)
#define VCT_SPECULAR_SAMPLES(on) vct_counting_specular = on
#else
#define VCT_COUNT_SAMPLES_ADD(n)
#define VCT_SPECULAR_SAMPLES(on)
#define vct_flush_samples(slot)
#endif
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

// CHDR: Listing 9's shared-scale colour, reworked so that a voxel face holds the mean of its
// fragments (a moving average by compare-and-swap, as LDR's Listing 7) instead of Listing 9's
// atomic max, which kept the brightest fragment: +20 % of the atrium's injected light, more the
// coarser the voxels (docs/gi.md "CHDR"). One word: R, G, B as 7-bit mantissas m / 127 of the
// scale 2^(e - 24) (bits 0-20), e in bits 21-25, the fragment count in bits 26-31 (0: empty; it
// stops at 63, where the average becomes an exponential one of weight 1/64). The largest channel
// keeps 6-7 significant bits (half a step <= 0.8 %) from 2^-24 up to the format's 2^7: radiance
// clips at 127 as Listing 9's did (the add-on warns of it, export/emittance.py), and dim light
// is no longer rounded to 0 under 1/510.
uint pack_chdr(vec3 c, float count) {
  c = clamp(c, vec3(0.0), vec3(VCT_CHDR_MAX));
  float m = max(c.r, max(c.g, c.b));
  int x = 0;
  if (m > 0.0) frexp(m, x);  // m = f 2^x, f in [0.5, 1)
  int e = clamp(x + 24, 0, 31);
  uvec3 q = uvec3(clamp(c * exp2(float(24 - e)) * 127.0 + 0.5, 0.0, 127.0));
  return q.r | (q.g << 7u) | (q.b << 14u) | (uint(e) << 21u) | (uint(clamp(count, 0.0, 63.0)) << 26u);
}
// (rgb, fragment count); count 0: no surface
vec4 unpack_chdr(uint p) {
  vec3 q = vec3(uvec3(p, p >> 7u, p >> 14u) & 0x7Fu);
  return vec4(q / 127.0 * exp2(float(int((p >> 21u) & 0x1Fu) - 24)), float(p >> 26u));
}

// The content box (interop.h) at mip `level`: the cells that hold any of it, lo and hi inclusive
// (a side within 1/1000 voxel of a cell boundary, float rounding, cuts no cell: the voxelization
// puts what lies on it inside).
ivec3 voxel_content_cell_lo(int level) {
  return ivec3(floor((voxel.content_lo.xyz + 1e-3) / exp2(float(level))));
}
ivec3 voxel_content_cell_hi(int level) {
  return max(ivec3(ceil((voxel.content_hi.xyz - 1e-3) / exp2(float(level)))) - 1, voxel_content_cell_lo(level));
}

// The bounce pass's blocks (VoxelGrids::occupied): 4x4x4 voxel faces of the packed grid, the
// fix-up's and the bounce pass's work groups, numbered x fastest.
uvec3 voxel_block_dims() { return (uvec3(6 * voxel.dims.x, voxel.dims.y, voxel.dims.z) + 3u) / 4u; }
uint voxel_block_count() { uvec3 b = voxel_block_dims(); return b.x * b.y * b.z; }

// How far mip-0 voxel v lies inside the content box along each axis (1: whole).
vec3 voxel_content_overlap(ivec3 v) {
  return clamp(min(vec3(v + 1), voxel.content_hi.xyz) - max(vec3(v), voxel.content_lo.xyz), 0.0, 1.0);
}

// The face that holds the surface closing the content box on the low or high side of axis a
// (at any mip): its normal points into the box (+a on the low side).
int voxel_closing_face(int a, bool low_side) { return low_side ? 2 * a + 1 : 2 * a; }

// One mip of a packed anisotropic texture (Listing 15): the three faces facing the trace's
// origin, each trilinear, coordinates clamped to each face's box shrunk by half a voxel so that
// faces never bleed into each other. Faces are weighted by |d_k| / sum |d| — the share of the
// cube's projected area along d that face k's axis covers (a sheet across the voxel blocks that
// share of the rays crossing it) — not Listing 15's d_k^2 (docs/gi.md).
vec4 voxel_sample_mip(sampler3D tex, vec3 tc, vec3 dir, float lod) {
  ivec3 d = max(voxel.dims.xyz >> int(lod), ivec3(1));
  vec3 h = 0.5 / vec3(d);
  vec3 c = clamp(tc, h, 1.0 - h);
  vec3 w = abs(dir) / max(abs(dir.x) + abs(dir.y) + abs(dir.z), 1e-6);
  vec3 face = vec3(dir.x >= 0.0 ? 0.0 : 1.0, dir.y >= 0.0 ? 2.0 : 3.0, dir.z >= 0.0 ? 4.0 : 5.0);
  vec4 sx = textureLod(tex, vec3((c.x + face.x) / 6.0, c.y, c.z), lod);
  vec4 sy = textureLod(tex, vec3((c.x + face.y) / 6.0, c.y, c.z), lod);
  vec4 sz = textureLod(tex, vec3((c.x + face.z) / 6.0, c.y, c.z), lod);
  VCT_COUNT_SAMPLES_ADD(3);
  // Faces are written only along the surface normal's real components (voxel_faces_of_normal),
  // so a wall facing -y has no x face: renormalise the blend over the faces that hold a surface,
  // else an oblique cone would see only d.y^2 of the wall's opacity and light.
  return w.x * sx + w.y * sy + w.z * sz;
}

// Listing 14: lerp between the two closest mips, in extinction form. The result is per mip-0
// voxel width (level l's optical depth spans 2^l voxels), so that a blend of two levels is a
// blend of densities: rgb = radiance * density, a = density / VCT_SIGMA_MAX.
vec4 voxel_sample(sampler3D tex, vec3 tc, vec3 dir, float lod) {
  float lo = floor(lod);
  vec4 a = voxel_sample_mip(tex, tc, dir, lo) * exp2(-lo);
  if (lo == lod) return a;
  return mix(a, voxel_sample_mip(tex, tc, dir, lo + 1.0) * exp2(-lo - 1.0), lod - lo);
}

// Coverage (Listing 16's opacity, eq. 5.5-5.6's alpha) <-> the extinction form the grids store.
vec4 voxel_to_coverage(vec4 s) {
  float alpha = 1.0 - exp(-VCT_SIGMA_MAX * s.a);
  return s.a > 0.0 ? vec4(s.rgb * (alpha / s.a), alpha) : vec4(0.0);
}
vec4 voxel_to_extinction(vec4 c) {
  // (1 - alpha rounds to 0 in float for alpha near 1: clamp the transmittance, not alpha)
  float a = min(-log(max(1.0 - c.a, exp(-VCT_SIGMA_MAX))) / VCT_SIGMA_MAX, 1.0);
  return c.a > 0.0 ? vec4(c.rgb * (a / c.a), a) : vec4(0.0);
}

struct ConeResult {
  vec3 radiance;     // gathered emitted radiance (front to back)
  float opacity;     // accumulated opacity (1 - transmittance)
  float occlusion;   // distance-weighted occlusion for AO (spec 5.3.6.12)
  bool escaped;      // left the grid with transparency left: the rest sees the sky
  float outside;     // share of the cone that left the scene through its open sides on the way
};

// The share of a cone that sees the sky: what passed out through the scene's open sides, and
// all that was left when the cone itself left the grid.
float cone_sky_share(ConeResult t) { return t.escaped ? 1.0 - t.opacity : t.outside; }

// Distances along dir at which a ray from origin (inside the box [lo, hi]) crosses the box's
// side on each axis; the smallest is where it leaves.
vec3 ray_box_side_dists(vec3 origin, vec3 dir, vec3 lo, vec3 hi) {
  return mix(origin - lo, hi - origin, step(0.0, dir)) / max(abs(dir), vec3(1e-8));
}
float ray_box_exit(vec3 origin, vec3 dir, vec3 lo, vec3 hi) {
  vec3 t = ray_box_side_dists(origin, dir, lo, hi);
  return max(min(t.x, min(t.y, t.z)), 0.0);
}

// Where a cone leaves the scene: the content box rounded out to the cells of mip `level` that
// hold it, and half a cell beyond (within the grid). Those cells reach past the box, and what
// they hold (a wall on the box's side, spread over the cell) is crossed whole only at their far
// side; trilinear filtering spreads it half a cell farther still, and a cone stopped short of
// that misses the filtered edge of what lies on the box's side (the top of a card on the
// scene's top: its reflection in a metal lost 18 %).
float voxel_content_exit(vec3 origin, vec3 dir, int level) {
  float cell = voxel.origin_voxel.w * exp2(float(level));
  vec3 glo = voxel.origin_voxel.xyz, ghi = glo + voxel.extent.xyz;
  vec3 lo = max(glo + (vec3(voxel_content_cell_lo(level)) - 0.5) * cell, glo);
  vec3 hi = min(glo + (vec3(voxel_content_cell_hi(level) + 1) + 0.5) * cell, ghi);
  return ray_box_exit(origin, dir, lo, hi);
}

// Cone tracing (Listing 10) as a quadrature of an emission-absorption volume. The cone is cut
// into segments of length diameter * step scale; each is sampled at its midpoint at the mip whose
// voxels match the cone's diameter there, and absorbs exp(-density * length): an energy-
// consistent estimate whatever the step, the mip bias or the lod clamp (docs/gi.md). The last
// segment is clipped at the grid's border or max_dist, so no surface near the border is skipped
// and nothing jumps as a segment crosses it. The first voxel along the direction is skipped
// (Listing 12). A trace that stops at the opacity threshold fills the rest with what it has seen.
// The mip a cone of this ratio samples at distance `mid`: voxels VCT_CONE_MIP_OFFSET levels finer
// than its diameter (their filtered footprint about the cone's), but never finer than the segment
// it stands for (diameter x step scale: a step of one diameter samples the diameter's level, else
// the samples leave gaps along the cone), moved by the mip bias. A positive bias may coarsen the
// sample only up to voxels the size of the distance travelled: a coarser voxel would contain the
// cone's origin and spread what lies ahead of it over what lies behind (a wall 1.5 voxels away
// absorbed 93 % instead of all).
float cone_lod(float mid, float cone_ratio, float max_lod) {
  float v = voxel.origin_voxel.w;
  float finer = clamp(-log2(voxel.trace.x), 0.0, VCT_CONE_MIP_OFFSET);
  float base_lod = log2(max(mid * cone_ratio * exp2(-finer), v) / v);
  if (voxel.trace.z < 0.0) return clamp(base_lod + voxel.trace.z, 0.0, max_lod);
  return clamp(base_lod + min(voxel.trace.z, max(log2(mid / v) - base_lod, 0.0)), 0.0, max_lod);
}

// The content box in world units.
vec3 voxel_content_world_lo() { return voxel.origin_voxel.xyz + voxel.content_lo.xyz * voxel.origin_voxel.w; }
vec3 voxel_content_world_hi() { return voxel.origin_voxel.xyz + voxel.content_hi.xyz * voxel.origin_voxel.w; }

// The closing face of the content box's low or high side on axis a (voxel_closing_face) at the
// side's point p, at mip `level`, in coverage form: p's cell, kept within the cells of this mip
// that hold the box.
vec4 voxel_closing_sample(sampler3D tex, vec3 p, int a, bool low_side, int level) {
  ivec3 d = max(voxel.dims.xyz >> level, ivec3(1));
  vec3 cell = (p - voxel.origin_voxel.xyz) / (voxel.origin_voxel.w * exp2(float(level)));
  vec3 c = clamp(cell, vec3(voxel_content_cell_lo(level)) + 0.5, vec3(voxel_content_cell_hi(level)) + 0.5);
  c = clamp(c / vec3(d), 0.5 / vec3(d), 1.0 - 0.5 / vec3(d));
  float face = float(voxel_closing_face(a, low_side));
  VCT_COUNT_SAMPLES_ADD(1);
  return voxel_to_coverage(textureLod(tex, vec3((c.x + face) / 6.0, c.y, c.z), float(level)));
}

// How open each side of the content box is near q: 1 - the coverage of its closing face at the
// side point nearest q, at mip `lod` (x, y, z: the low sides in lo, the high ones in hi), and the
// light of the surface that closes it there (light[2a] the low side of axis a, light[2a + 1] the
// high one; the light of what the face holds, whatever its coverage above 1e-4, else 0).
void content_sides_open(sampler3D tex, vec3 q, float lod, out vec3 open_lo, out vec3 open_hi,
                        out vec3 light[6]) {
  vec3 blo = voxel_content_world_lo(), bhi = voxel_content_world_hi();
  for (int i = 0; i < 6; ++i) {
    int a = i >> 1;
    bool low = (i & 1) == 0;
    vec3 p = clamp(q, blo, bhi);
    p[a] = low ? blo[a] : bhi[a];
    vec4 c = voxel_closing_sample(tex, p, a, low, int(lod));
    float open = 1.0 - min(c.a / (1.0 - exp(-VCT_SIGMA_MAX)), 1.0);  // a full wall: 0
    if (open < 1e-3) open = 0.0;  // (a full wall read back a hair under full is closed)
    if (low) open_lo[a] = open; else open_hi[a] = open;
    light[i] = c.a > 1e-4 ? c.rgb / c.a : vec3(0.0);  // the closing surface's own light
  }
}

// A cone's cross-section (a disc of radius r around q, normal to the cone; `spread` = sqrt(1 -
// dir^2), its half-widths along x, y, z per unit radius) beyond the sides of the content box:
// per side, the disc's segment beyond it, as a share of the disc (sl: the low sides, sh: the high
// ones). False where the disc lies inside the box (most segments). The rays of that segment have
// met the side: they left the scene where it is open (a Cornell box's front, a courtyard's sky),
// and met the surface that closes it where it is closed (the floor under a cone aimed along it);
// the samples, clamped to the grid, would give them the walls inside instead (docs/gi.md "Open
// sides" and "Closed sides").
bool cone_footprint_beyond(vec3 q, vec3 spread, float r, out vec3 sl, out vec3 sh) {
  vec3 ext = max(r * spread, vec3(1e-6));  // the disc's half-widths
  vec3 out_lo = voxel_content_world_lo() - (q - ext);  // > 0: beyond the side
  vec3 out_hi = (q + ext) - voxel_content_world_hi();
  sl = vec3(0.0);
  sh = vec3(0.0);
  if (all(lessThanEqual(max(out_lo, out_hi), vec3(0.0)))) return false;
  // The disc's segment beyond a side that it crosses over a share u of its width: (acos(1 - 2u)
  // - (1 - 2u) sqrt(4u (1 - u))) / pi, here as smoothstep(u) + 0.419 u (1 - u) (1 - 2u) (within
  // 0.007 of it; acos made the H100's deferred pass 1.98 -> 2.66 ms, this 2.25 ms).
  vec3 ul = clamp(out_lo / (2.0 * ext), 0.0, 1.0), uh = clamp(out_hi / (2.0 * ext), 0.0, 1.0);
  sl = ul * ul * (3.0 - 2.0 * ul) + 0.419 * ul * (1.0 - ul) * (1.0 - 2.0 * ul);
  sh = uh * uh * (3.0 - 2.0 * uh) + 0.419 * uh * (1.0 - uh) * (1.0 - 2.0 * uh);
  return true;
}

#ifndef VCT_SURFACE_CLEARANCE
#define VCT_SURFACE_CLEARANCE 1.5
#endif
// The part of a sample's density that the surfaces closing the content box's sides ahead of the
// cone put there: their coverage (closed_lo / closed_hi, as the cone's exit read has it) times the
// trilinear weight of the side's cell at the sample's mip, for each face the sample blends
// (voxel_sample_mip's weights). A cone's rays bound for an open side never meet those surfaces,
// though a coarse sample's filter reaches them (cone_trace_from).
float voxel_closing_density_mip(vec3 tc, vec3 dir, float level, vec3 closed_lo, vec3 closed_hi) {
  int l = int(level);
  ivec3 d = max(voxel.dims.xyz >> l, ivec3(1));
  vec3 c = clamp(tc, 0.5 / vec3(d), 1.0 - 0.5 / vec3(d));
  vec3 w = abs(dir) / max(abs(dir.x) + abs(dir.y) + abs(dir.z), 1e-6);
  float sum = 0.0;
  for (int a = 0; a < 3; ++a) {
    bool high = dir[a] >= 0.0;
    float closed = high ? closed_hi[a] : closed_lo[a];
    if (closed <= 0.0) continue;
    float x = c[a] * float(d[a]) - 0.5;  // in texel centres
    float side_cell = float(high ? voxel_content_cell_hi(l)[a] : voxel_content_cell_lo(l)[a]);
    float weight = clamp(1.0 - (high ? side_cell - x : x - side_cell), 0.0, 1.0);
    // (a full wall's coverage, 1 - exp(-VCT_SIGMA_MAX), is density 1)
    float coverage = closed * (1.0 - exp(-VCT_SIGMA_MAX));
    sum += w[a] * weight * min(-log(1.0 - coverage) / VCT_SIGMA_MAX, 1.0);
  }
  return sum;
}

// The same blended across two mips as voxel_sample blends them (per mip-0 voxel width).
float voxel_closing_density(vec3 tc, vec3 dir, float lod, vec3 closed_lo, vec3 closed_hi) {
  float lo = floor(lod);
  float a = voxel_closing_density_mip(tc, dir, lo, closed_lo, closed_hi) * exp2(-lo);
  if (lo == lod) return a;
  return mix(a, voxel_closing_density_mip(tc, dir, lo + 1.0, closed_lo, closed_hi) * exp2(-lo - 1.0), lod - lo);
}

// The share of a cone's rays that leave through an open side of the content box before they
// meet a closed one, from its geometry alone: the disc's segments beyond the sides
// (cone_footprint_beyond) from t0 (where the disc first reaches a side) to t1 (the cone's end),
// at VCT_OPEN_STEPS distances spaced evenly in log distance. A ray beyond two sides crossed the
// first of them: each step's new rays (the growth of the union of the segments, 1 - prod(1 -
// s_i), exact for a square disc) are shared among the sides in proportion to each side's own
// growth, and counted for the open ones as far as they are open.
float cone_open_first_share(vec3 origin, vec3 dir, vec3 spread, float cone_ratio, float t0, float t1,
                            vec3 open_lo, vec3 open_hi) {
  t0 = max(t0, 0.25 * voxel.origin_voxel.w);  // (an origin on a side's plane: t0 = 0)
  if (!(t1 > t0)) return 0.0;
  float gone[6] = float[6](0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  float gone_all = 0.0, share = 0.0;
  float step_ratio = exp2(log2(t1 / t0) / float(VCT_OPEN_STEPS));
  float t = t0;
  for (int k = 0; k < VCT_OPEN_STEPS && gone_all < 0.995; ++k) {
    t *= step_ratio;
    vec3 sl, sh;
    if (!cone_footprint_beyond(origin + dir * t, spread, 0.5 * t * cone_ratio, sl, sh)) continue;
    float s[6] = float[6](sl.x, sh.x, sl.y, sh.y, sl.z, sh.z);
    float keep = 1.0, grow = 0.0, grow_open = 0.0;
    for (int i = 0; i < 6; ++i) {
      keep *= 1.0 - s[i];
      float g = max(s[i] - gone[i], 0.0);
      grow += g;
      grow_open += g * ((i & 1) == 0 ? open_lo[i >> 1] : open_hi[i >> 1]);
      gone[i] = max(gone[i], s[i]);
    }
    float all_beyond = 1.0 - keep;
    if (all_beyond > gone_all && grow > 0.0) share += (all_beyond - gone_all) * grow_open / grow;
    gone_all = max(gone_all, all_beyond);
  }
  return share;
}

// The disc's segments beyond the content box's sides (cone_footprint_beyond's sl, sh) split by how
// open each side is: o the open share, c the closed one, cl / ch the closed segments per side;
// where the sides' segments overlap (a corner) o and c are scaled to the disc.
void content_sides_split(vec3 sl, vec3 sh, vec3 open_lo, vec3 open_hi, out vec3 cl, out vec3 ch,
                         out float o, out float c) {
  o = dot(open_lo, sl) + dot(open_hi, sh);
  cl = (1.0 - open_lo) * sl;
  ch = (1.0 - open_hi) * sh;
  float c_all = dot(cl + ch, vec3(1.0));
  float scale = min(1.0, 1.0 / max(o + c_all, 1e-6));
  o *= scale;
  c = c_all * scale;
}

// The closed sides' new share d of the disc (segments cl, ch) meets them at distance `at`: it is
// taken from the cone's closed share (share_closed of the cross-section, t_closed of the
// transmittance) and absorbed with the light of the surfaces that close them, weighted by
// their segments.
void cone_meet_closed(float d, vec3 cl, vec3 ch, vec3 side_light[6], float at, float ao_range,
                      inout float share_closed, inout float t_closed, inout ConeResult r) {
  if (d <= 0.0 || share_closed <= 1e-6) return;
  float take = min(d, share_closed), absorbed = t_closed * take / share_closed;
  vec3 light = (cl.x * side_light[0] + cl.y * side_light[2] + cl.z * side_light[4] +
                ch.x * side_light[1] + ch.y * side_light[3] + ch.z * side_light[5]) / max(dot(cl + ch, vec3(1.0)), 1e-6);
  r.radiance += absorbed * light;
  r.occlusion += absorbed / (1.0 + at / ao_range);
  r.opacity += absorbed;
  t_closed -= absorbed;
  share_closed -= take;
}

ConeResult cone_trace_from(sampler3D tex, vec3 origin, vec3 surface_n, vec3 dir, float cone_ratio,
                           float max_dist) {
  float v = voxel.origin_voxel.w;
  float max_lod = float(voxel.dims.w - 1);
  float ao_range = max(voxel.trace2.y, 1e-6);
  vec3 inv_extent = 1.0 / voxel.extent.xyz;
  ConeResult r = ConeResult(vec3(0.0), 0.0, 0.0, false, 0.0);
  vec3 vc0 = (origin - voxel.origin_voxel.xyz) / v;
  if (any(lessThan(vc0, voxel.content_lo.xyz)) || any(greaterThan(vc0, voxel.content_hi.xyz))) {
    r.escaped = true;
    return r;
  }
  float exit_dist = voxel_content_exit(origin, dir, 0);
  float end = min(exit_dist, max_dist);
  float dist = v / max(max(abs(dir.x), abs(dir.y)), max(abs(dir.z), 1e-6));
  // A skip that would leave the scene (the origin is less than a voxel from the box's side, in
  // a room's corner: the wall beside it) starts halfway to the side instead, so the cone still
  // crosses the voxel that holds that wall.
  if (dist >= exit_dist) dist = 0.5 * exit_dist;
  // How open the content box's sides are where this cone leaves it, and the light of what closes
  // them (cone_footprint_beyond), read once here (the light of closed sides once more below):
  // read inside the loop, where llvmpipe runs it on every step, branch or not, it about doubled
  // the deferred pass there (single renders at 960 x 540).
  vec3 open_lo, open_hi, side_light[6];
  content_sides_open(tex, origin + dir * exit_dist, cone_lod(exit_dist, cone_ratio, max_lod), open_lo, open_hi, side_light);
  float gone_open = 0.0, gone_closed = 0.0;  // the disc's shares beyond open / closed sides so far
  vec3 spread = sqrt(max(1.0 - dir * dir, vec3(0.0)));
  // Where the disc first reaches each side's plane (t_side): its edge moves toward the low side of
  // axis a at ratio / 2 spread_a - dir_a per unit of distance. Before the first of them (t_first)
  // no segment lies beyond a side, and the footprint test is skipped (the same images; the
  // H200's deferred pass at 1080p / 256 voxels 2.90 -> 2.66 ms, docs/performance.md).
  // The rays beyond a closed side meet it from t_side on, not where the cone leaves: a cone along
  // a floor leaves over the front edge, far from the floor its lower rays meet at the foot of a
  // wall. The closing face is read again at VCT_CLOSED_READ x t_side, at the cone's mip there:
  // for a cone grazing the plane about the median of the rays that meet it (at 3 t_side the
  // disc's segment beyond is 29 % of the disc, 58 % of the half it tends to). Where that lies at
  // or past the exit, the exit point's read stands.
  float t_first = 1e30;
  {
    vec3 blo = voxel_content_world_lo(), bhi = voxel_content_world_hi();
    for (int i = 0; i < 6; ++i) {
      int a = i >> 1;
      bool low = (i & 1) == 0;
      float toward = 0.5 * cone_ratio * spread[a] + (low ? -dir[a] : dir[a]);
      if (toward <= 1e-6) continue;  // (the disc never reaches this side)
      float t_side = max(low ? origin[a] - blo[a] : bhi[a] - origin[a], 0.0) / toward;
      t_first = min(t_first, t_side);
      if ((low ? open_lo[a] : open_hi[a]) >= 1.0) continue;  // (nothing closes it)
      float tk = VCT_CLOSED_READ * t_side;
      if (tk >= exit_dist) continue;
      vec3 p = clamp(origin + dir * tk, blo, bhi);
      p[a] = low ? blo[a] : bhi[a];
      vec4 c = voxel_closing_sample(tex, p, a, low, int(cone_lod(tk, cone_ratio, max_lod)));
      if (c.a > 1e-4) side_light[i] = c.rgb / c.a;
    }
  }
  // The rays that leave through an open side before they meet a closed one (a Cornell box's
  // front, a courtyard's sky) are set aside (share_open of the cross-section, t_open of the
  // transmittance): the samples absorb them only with what lies inside the scene, not with the
  // surfaces that close the other sides, which a coarse sample's filter reaches first. Traced as
  // one, the cone gave the walls beside an opening the rays bound for it: in a box open on one
  // side 1.12-1.16 x the closed form's light, against 0.95-0.98 x with the opening closed by a
  // black wall (docs/gi.md "Open sides: the rays that leave are set aside"). The others
  // (share_closed, t_closed) are traced as before and meet the closed sides.
  float share_open = 0.0;
  if (t_first < 1e29 && any(greaterThan(max(open_lo, open_hi), vec3(0.0))))
    share_open = cone_open_first_share(origin, dir, spread, cone_ratio, t_first, max_dist, open_lo, open_hi);
  bool sets_aside = share_open > 1e-4;
  if (!sets_aside) share_open = 0.0;
  float share_closed = 1.0 - share_open;
  float t_open = share_open, t_closed = share_closed;
  for (int i = 0; i < 512 && dist < end && r.opacity + r.outside < voxel.trace.y; ++i) {
    // (no longer than the coarsest mip's cells: past the lod clamp a segment would step over
    // the walls its midpoint sample cannot see)
    float seg = clamp(dist * cone_ratio, v, v * exp2(max_lod)) * voxel.trace.x;
    // The content box's side, as the cells of this sample's coarser mip hold it (they only grow
    // along the cone, so the end only moves out).
    exit_dist = max(exit_dist, voxel_content_exit(origin, dir, int(ceil(cone_lod(dist + 0.5 * seg, cone_ratio, max_lod)))));
    end = min(exit_dist, max_dist);
    seg = min(seg, end - dist);
    float mid = dist + 0.5 * seg;
    float lod = cone_lod(mid, cone_ratio, max_lod);
    vec3 q = origin + dir * mid;
    // Samples whose filter footprint would reach the voxel of the sampled lod that holds the
    // surface the cone starts from are lifted off it along its normal: that voxel also holds the
    // surface's back side (the outside of a wall), which faces the cone. Trilinear filtering
    // reaches one voxel from the sample, and the surface's voxel centre lies up to half a voxel
    // above it: 1.5 voxels of clearance.
    float footprint = v * exp2(lod);
    q += surface_n * max(0.0, VCT_SURFACE_CLEARANCE * footprint - (dot(dir, surface_n) * mid + v));
    vec3 tc = (q - voxel.origin_voxel.xyz) * inv_extent;
    vec4 s = voxel_sample(tex, tc, dir, lod);
    float a = 1.0 - exp(-VCT_SIGMA_MAX * s.a * seg / v);
    vec3 e = s.a > 1e-9 ? s.rgb * (a / s.a) : vec3(0.0);
    // (the rays set aside: the sample without the closing surfaces, its light in proportion)
    float a_open = a;
    if (sets_aside)
      a_open = 1.0 - exp(-VCT_SIGMA_MAX * max(s.a - voxel_closing_density(tc, dir, lod, 1.0 - open_lo, 1.0 - open_hi), 0.0) * seg / v);
    vec3 e_open = s.a > 1e-9 ? s.rgb * (a_open / s.a) : vec3(0.0);
    // The rays that have crossed a side since the last segment take their share of the
    // transmittance with them: through an open side it sees the sky (outside), at a closed one
    // the surface that closes it, absorbed there with that surface's light (the floor under a
    // cone aimed along it, which the axis' samples do not see: at the foot of a wall a
    // horizontal cone read 0.05 where the voxels' ray march reads 0.37). No later sample absorbs
    // it again (the same rays stay beyond: scaling each sample's absorption instead would
    // compound it away). Where the sides' segments overlap (a corner) their sum is scaled to the
    // disc.
    vec3 sl, sh;
    if (mid >= t_first && cone_footprint_beyond(origin + dir * mid, spread, 0.5 * mid * cone_ratio, sl, sh)) {
      vec3 cl, ch;
      float o, c;
      content_sides_split(sl, sh, open_lo, open_hi, cl, ch, o, c);
      float d_open = max(o - gone_open, 0.0), d_closed = max(c - gone_closed, 0.0);
      if (d_open + d_closed > 0.0) {
        // (each as far as its own share lasts)
        if (d_open > 0.0 && share_open > 1e-6) {
          float take = min(d_open, share_open), left = t_open * take / share_open;
          r.outside += left;
          t_open -= left;
          share_open -= take;
        }
        cone_meet_closed(d_closed, cl, ch, side_light, mid, ao_range, share_closed, t_closed, r);
        gone_open = max(gone_open, o);
        gone_closed = max(gone_closed, c);
      }
    }
    r.radiance += t_closed * e + t_open * e_open;
    // Obscurance (Zhukov et al. 1998): occluders count less the farther they are.
    r.occlusion += (t_closed * a + t_open * a_open) / (1.0 + mid / ao_range);
    r.opacity += t_closed * a + t_open * a_open;
    t_closed *= 1.0 - a;
    t_open *= 1.0 - a_open;
    dist += seg;
  }
  r.escaped = dist >= exit_dist && exit_dist <= max_dist;
  // (the side the axis leaves through, and how open it is there)
  vec3 exit_sides = ray_box_side_dists(origin, dir, voxel_content_world_lo(), voxel_content_world_hi());
  int exit_axis = exit_sides.x <= exit_sides.y && exit_sides.x <= exit_sides.z ? 0 : (exit_sides.y <= exit_sides.z ? 1 : 2);
  float exit_open = dir[exit_axis] < 0.0 ? open_lo[exit_axis] : open_hi[exit_axis];
  if (r.escaped && sets_aside && exit_open > 0.5) {
    // Left through an open side, the axis leaves rays inside that meet a closed side farther on
    // (the wall beside the opening): the disc goes on beyond the exit, without samples, while its
    // segments beyond the closed sides grow. (Through a closed side, the closing read below
    // takes them, as before.)
    float t = max(max(dist, t_first), 0.25 * v);
    for (int k = 0; k < VCT_OPEN_STEPS && share_closed > 1e-3 && t < max_dist; ++k) {
      t = min(1.25 * t, max_dist);
      vec3 sl, sh;
      if (!cone_footprint_beyond(origin + dir * t, spread, 0.5 * t * cone_ratio, sl, sh)) continue;
      vec3 cl, ch;
      float o, c;
      content_sides_split(sl, sh, open_lo, open_hi, cl, ch, o, c);
      if (c <= gone_closed) continue;
      cone_meet_closed(c - gone_closed, cl, ch, side_light, t, ao_range, share_closed, t_closed, r);
      gone_closed = c;
    }
  }
  if (r.escaped || (dist < end && r.opacity > 0.0)) {
    // What is left of the rays set aside has left (or, the trace stopped early, is bound to)
    r.outside += t_open;
    t_open = 0.0;
  }
  if (r.escaped && r.opacity < 1.0) {
    // Leaving the scene through a side of the content box that a surface closes (a room's wall
    // on the grid's border): the rays left meet that surface. The segments cross only the part
    // of its coarse cell that lies inside the grid, and with VCT_SIGMA_MAX not infinite that
    // would let a share through. The closing face's coverage (and light) where the cone
    // leaves, at the mip it samples there, takes the rest; where nothing closes the side (an
    // open front, a courtyard under the sky) it is 0 and the cone sees the sky.
    int a = exit_axis;
    float t_side = max(exit_sides[a], 0.0);
    int level = int(floor(cone_lod(t_side, cone_ratio, max_lod)));
    vec4 closing = voxel_closing_sample(tex, origin + dir * t_side, a, dir[a] < 0.0, level);
    float t = t_closed;
    r.radiance += t * closing.rgb;
    r.occlusion += t * closing.a / (1.0 + t_side / ao_range);
    r.opacity += t * closing.a;
  }
  if (dist < end && r.opacity > 0.0) {
    // Stopped before the grid's border and max_dist (opacity threshold, or out of steps): the
    // unseen rest is assumed to look like what was seen.
    float rest = 1.0 - r.opacity - r.outside;
    r.radiance *= (1.0 - r.outside) / r.opacity;
    r.occlusion += rest / (1.0 + dist / ao_range);
    r.opacity = 1.0 - r.outside;
  }
  return r;
}

// A cone from a point in free space (probes, tests).
ConeResult cone_trace(sampler3D tex, vec3 origin, vec3 dir, float cone_ratio, float max_dist) {
  return cone_trace_from(tex, origin, vec3(0.0), dir, cone_ratio, max_dist);
}

// Diffuse cone sets over the hemisphere (1, 5, 9, 16 cones): directions in the tangent frame
// (z = normal), cosine weights normalised to 1, and the aperture that tiles the hemisphere.
int cone_set_size(int n) { return n >= 16 ? 16 : (n >= 9 ? 9 : (n >= 5 ? 5 : 1)); }

float cone_set_ratio(int n) {
  // 2 tan(aperture / 2): 1 cone 120 deg, 5 cones 70 deg, 9 cones 55 deg, 16 cones 45 deg. The 16
  // cones were 40 deg (their solid angles summing to the hemisphere's) until 2026-12-24: at 45 they
  // overlap as the 9 do, the ideal cones' quadrature error falls 7 %, the lit floor's worst probe
  // 0.071 -> 0.043 L, and the atrium's 16 cones are no longer worse than its 9 (docs/gi.md
  // "Cone sets").
  return n >= 16 ? 0.8284 : (n >= 9 ? 1.0411 : (n >= 5 ? 1.4004 : 3.4641));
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

struct Gather {
  vec3 radiance;   // cosine-weighted average incoming radiance (sky included)
  float ao;        // 1 - cosine-weighted occlusion
};

// Diffuse gather (spec 5.3.6.9-10) at a surface point p with normal n, shared by the final gather,
// the bounce pass and the probes: the cone set over the hemisphere around n, from one voxel off
// the surface along n (so a surface never occludes itself at grazing cone angles). `radiance`
// false: an opacity-only grid, only AO is meaningful. Escaping cones see `sky`, or the world's
// image prefiltered to their aperture (sky_radiance).
// Cone i of that gather, weighted (the gather is the sum over i of these).
Gather gather_diffuse_cone(sampler3D tex, bool radiance, vec3 p, vec3 n, vec3 sky, int cones, int i) {
  int count = cone_set_size(cones);
  float ratio = cone_set_ratio(count);
  vec4 c = cone_set_cone(count, i);
  vec3 dir = normalize(tangent_frame(n) * c.xyz);
  ConeResult t = cone_trace_from(tex, p + n * voxel.origin_voxel.w, n, dir, ratio, voxel.trace.w);
  vec3 l = radiance ? t.radiance : vec3(0.0);
  float sky_share = cone_sky_share(t);  // sky light through what is left
  if (sky_share > 0.0) l += sky_share * sky_radiance(sky, dir, ratio);
  return Gather(c.w * l, c.w * (1.0 - t.occlusion));
}

Gather gather_diffuse_cones(sampler3D tex, bool radiance, vec3 p, vec3 n, vec3 sky, int cones) {
  Gather g = Gather(vec3(0.0), 0.0);
  for (int i = 0; i < cone_set_size(cones); ++i) {
    Gather c = gather_diffuse_cone(tex, radiance, p, n, sky, cones, i);
    g.radiance += c.radiance;
    g.ao += c.ao;
  }
  return g;
}

// The gather with the settings' diffuse cone set (the final gather, probes).
Gather gather_diffuse(sampler3D tex, bool radiance, vec3 p, vec3 n, vec3 sky) {
  return gather_diffuse_cones(tex, radiance, p, n, sky, voxel.modes.w);
}
