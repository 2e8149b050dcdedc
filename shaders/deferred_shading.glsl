#include "interop.h"
// Deferred shading of one pixel (spec 5.3.5, eq. 5.1-5.3; final gather 5.3.6.9): every light, its
// BRDF, intensity and shadow, plus the cone-traced indirect light. Included by deferred.comp.
#include "interop.h"
#include "shading_math.h"
#include "shadows.glsl"
#include "lighting.glsl"
#include "voxel_common.glsl"


layout(binding = VCT_TEX_GBUFFER_ALBEDO) uniform sampler2D gbuffer_albedo;
layout(binding = VCT_TEX_GBUFFER_NORMAL) uniform sampler2D gbuffer_normal;
layout(binding = VCT_TEX_GBUFFER_MATERIAL) uniform usampler2D gbuffer_material;
layout(binding = VCT_TEX_GBUFFER_DEPTH) uniform sampler2D gbuffer_depth;
layout(binding = VCT_TEX_GBUFFER_PARAMS) uniform sampler2D gbuffer_params;

// A pixel's Phong exponent: its material's, or that of its roughness texel.
float pixel_ns(ivec2 pixel, GpuMaterial m) {
  if ((m.textures.w & VCT_PARAM_ROUGHNESS) != 0)
    return phong_exponent_of_roughness(texelFetch(gbuffer_params, pixel, 0).r);
  return m.ks_ns.a;
}
layout(binding = VCT_TEX_VOXEL_RADIANCE) uniform sampler3D voxel_radiance;
layout(binding = VCT_TEX_VOXEL_OPACITY) uniform sampler3D voxel_opacity;

struct Indirect {
  vec3 diffuse;    // cosine-weighted incoming radiance (sky included), to be scaled by Kd
  vec3 specular;   // radiance along the reflection cone
  float ao;        // 1 - distance-weighted occlusion (spec 5.3.6.12)
  bool valid;
};

// Final gather (spec 5.3.6.9): diffuse cones over the hemisphere (gather_diffuse), one specular
// cone along the reflection, AO from the same traces; all start one voxel off the surface.
Indirect gather_indirect(vec3 p, vec3 n, vec3 v, float ns, bool want_diffuse, bool want_specular) {
  Indirect r = Indirect(vec3(0.0), vec3(0.0), 1.0, false);
  int flags = voxel.modes.z;
  if ((flags & VCT_GI_ON) == 0) return r;
  bool radiance = (flags & VCT_GI_RADIANCE) != 0;
  vec3 origin = p + n * voxel.origin_voxel.w;
  vec3 sky = frame.world_color.rgb;
  if (want_diffuse) {
    Gather g = radiance ? gather_diffuse(voxel_radiance, true, p, n, sky)
                        : gather_diffuse(voxel_opacity, false, p, n, sky);
    r.diffuse = g.radiance;
    r.ao = g.ao;
  }
  if (want_specular && radiance) {
    // Aperture of the Phong lobe: where cos^ns falls to one half, capped by the setting.
    float half_angle = acos(clamp(pow(0.5, 1.0 / max(ns, 1.0)), -1.0, 1.0));
    float aperture = clamp(2.0 * half_angle, 0.005, voxel.trace2.x);
    vec3 d = reflect(-v, n);
    float ratio = 2.0 * tan(0.5 * aperture);
    VCT_SPECULAR_SAMPLES(true);
    ConeResult t = cone_trace(voxel_radiance, origin, d, ratio, voxel.trace.w);
    VCT_SPECULAR_SAMPLES(false);
    r.specular = t.radiance;
    float sky_share = cone_sky_share(t);
    if (sky_share > 0.0) r.specular += sky_share * sky_radiance(sky, d, ratio);
  }
  r.valid = true;
  return r;
}

vec3 light_contribution(GpuLight light, vec3 p, vec3 n, vec3 v, vec3 kd, vec3 ks, float ns, float f0) {
  vec3 l;
  vec3 e = incident_light(light, p, n, frame.counts.y, frame.shadow_params.x, l);
  if (all(equal(e, vec3(0.0)))) return vec3(0.0);
  return phong_brdf(kd, ks, ns, f0, n, l, v) * e;
}

layout(binding = VCT_TEX_INDIRECT_LO) uniform sampler2D indirect_lo;
layout(binding = VCT_TEX_INDIRECT_LO_SPEC) uniform sampler2D indirect_lo_spec;

// What the final gather has to trace for this view and these settings.
void indirect_wants(out bool want_diffuse, out bool want_specular) {
  int view = frame.counts.z;
  int flags = voxel.modes.z;
  bool gi = (flags & VCT_GI_ON) != 0;
  bool radiance = (flags & VCT_GI_RADIANCE) != 0;
  // (The AO render pass traces the diffuse cones for their occlusion even where the image uses
  // neither their light nor their AO.)
  want_diffuse = gi && (view == VCT_DEBUG_AO || view == VCT_DEBUG_INDIRECT_DIFFUSE ||
                        ((view == VCT_DEBUG_FULL) && ((flags & (VCT_GI_DIFFUSE | VCT_GI_AO)) != 0)) ||
                        (frame.gi.y & (1 << VCT_PASS_AO)) != 0);
  want_specular = gi && radiance && (view == VCT_DEBUG_INDIRECT_SPECULAR ||
                                     (view == VCT_DEBUG_FULL && (flags & VCT_GI_SPECULAR) != 0));
}

vec3 world_position_at(ivec2 pixel, float depth) {
  vec2 ndc = (vec2(pixel) + 0.5) / frame.shadow_params.zw * 2.0 - 1.0;
  vec4 w = frame.inv_view_proj * vec4(ndc, depth, 1.0);
  return w.xyz / w.w;
}

// The full-resolution pixel a sub-sampled gather sample stands for.
ivec2 indirect_source_pixel(ivec2 lo) {
  int f = frame.gi.x;
  return min(lo * f + f / 2, ivec2(frame.shadow_params.zw) - 1);
}

// Joint bilateral upsampling of the sub-sampled gather (spec 8.1.8): the four nearest samples,
// weighted bilinearly and by how well their surface (plane distance, normal) matches this pixel's.
Indirect upsample_indirect(ivec2 pixel, vec3 p, vec3 n) {
  int f = frame.gi.x;
  ivec2 lo_size = textureSize(indirect_lo, 0);
  vec2 c = (vec2(pixel) - float(f / 2)) / float(f);
  ivec2 base = ivec2(floor(c));
  vec2 t = c - vec2(base);
  float scale = 0.02 * length(p - frame.camera_position.xyz) + 1e-6;
  vec4 sum_a = vec4(0.0);
  vec3 sum_s = vec3(0.0);
  float total = 0.0, best = -1.0;
  vec4 best_a = vec4(0.0, 0.0, 0.0, 1.0);
  vec3 best_s = vec3(0.0);
  for (int k = 0; k < 4; ++k) {
    ivec2 o = ivec2(k & 1, k >> 1);
    ivec2 lo = clamp(base + o, ivec2(0), lo_size - 1);
    ivec2 src = indirect_source_pixel(lo);
    float d = texelFetch(gbuffer_depth, src, 0).r;
    if (d <= 0.0) continue;
    vec3 ni = oct_decode(texelFetch(gbuffer_normal, src, 0).xy);
    vec3 pi = world_position_at(src, d);
    float wb = (o.x == 1 ? t.x : 1.0 - t.x) * (o.y == 1 ? t.y : 1.0 - t.y);
    float wg = exp(-abs(dot(pi - p, n)) / scale) * pow(max(dot(n, ni), 0.0), 8.0);
    vec4 a = texelFetch(indirect_lo, lo, 0);
    vec3 s = texelFetch(indirect_lo_spec, lo, 0).rgb;
    if (wg > best) {
      best = wg;
      best_a = a;
      best_s = s;
    }
    float w = wb * wg;
    sum_a += w * a;
    sum_s += w * s;
    total += w;
  }
  Indirect r = Indirect(best_s, best_s, best_a.a, true);
  r.diffuse = best_a.rgb;
  if (total > 1e-4) {
    r.diffuse = sum_a.rgb / total;
    r.ao = sum_a.a / total;
    r.specular = sum_s / total;
  }
  return r;
}

// The world's image behind the scene, prefiltered to the pixel's solid angle (so that a sharp
// image does not alias in a small render): the view ray through the pixel and its neighbour.
vec3 background_radiance(vec2 v_ndc) {
  vec3 d0, d1;
  vec2 ndc1 = v_ndc + vec2(2.0 / frame.shadow_params.z, 0.0);
  if (frame.camera_position.w > 0.5) {
    d0 = d1 = frame.camera_forward.xyz;
  } else {
    vec4 a = frame.inv_view_proj * vec4(v_ndc, 0.5, 1.0), b = frame.inv_view_proj * vec4(ndc1, 0.5, 1.0);
    d0 = normalize(a.xyz / a.w - frame.camera_position.xyz);
    d1 = normalize(b.xyz / b.w - frame.camera_position.xyz);
  }
  float angle = max(acos(clamp(dot(d0, d1), -1.0, 1.0)), 1e-6);
  return environment_background_radiance(d0, angle * angle);
}

// Cosine-weighted sky light around n for AO-only GI: the world colour, or the world's image
// prefiltered to the hemisphere.
vec3 sky_irradiance(vec3 n) {
  return environment_present() ? environment_radiance(n, 2.0 * VCT_PI) : frame.world_color.rgb;
}

// Near field (docs/gi.md "Near field"). The gather's cones start one voxel off the surface
// (gather_diffuse_cone) and a voxel holds a surface's light only on the side its normal faces: a
// drape hanging a few decimetres in front of a wall, the wall behind a column's edge, the riser
// under a step are passed by every cone, which sees the light beyond them. The depth buffer holds
// those surfaces at the pixel's resolution. Ground-truth-based ambient occlusion's horizons
// (Jimenez et al. 2016): in slices of the view through p, the highest surface within a voxel of p
// on either side bounds the visible arc of the slice, and the cosine-weighted hemisphere is the
// slices' integral (the projected normal's closed form). The blocked share sees the blocking
// surface: its voxels' light towards p, as a cone would have read it (in a furnace the walls'
// own radiance: the near field removes no energy).
#ifndef VCT_NEAR_SLICES
#define VCT_NEAR_SLICES 4       // slices of the view through p, evenly spaced on screen
#endif
#ifndef VCT_NEAR_STEPS
#define VCT_NEAR_STEPS 8        // depth samples on either side, over a voxel at p's depth
#endif
#define VCT_NEAR_MAX_PIXELS 64.0  // the farthest sample from the pixel, in pixels

layout(binding = VCT_TEX_NEAR_FIELD) uniform sampler2D near_field_tex;  // near_field.comp's output

struct NearField {
  float visibility;  // cosine-weighted share of the hemisphere that nothing within a voxel blocks
  vec3 radiance;     // cosine-weighted light of the blocked share, seen on the blocking surfaces
};

// Where the view ray through the slice's screen point at distance t (pixels) from the pixel centre
// meets the plane through s with normal ns. The ray's homogeneous points at two depths are affine
// in t (a0 near, b0 farther at the centre; dt per pixel, the same for both depths), which saves two
// matrix products per sample.
vec3 slice_ray_on_plane(vec4 a0, vec4 b0, vec4 dt, float t, vec3 s, vec3 ns) {
  vec4 a = a0 + t * dt, b = b0 + t * dt;
  vec3 o = a.xyz / a.w, d = b.xyz / b.w - o;
  float den = dot(d, ns);
  return o + d * (dot(s - o, ns) / (abs(den) > 1e-20 ? den : 1e-20));
}

// One side of a slice's visible arc (h: its horizon angle from the view vector, g the projected
// normal's), the integral of cos(theta - g) |sin theta| from 0 to h (the paper's inner integral).
float slice_arc(float h, float g) {
  return 0.25 * (-cos(2.0 * h - g) + cos(g) + 2.0 * h * sin(g));
}

NearField near_field(ivec2 pixel, vec3 p, vec3 n, vec3 view_v, float depth, bool radiance) {
  NearField r = NearField(1.0, vec3(0.0));
  float radius = voxel.origin_voxel.w;
  ivec2 size = ivec2(frame.shadow_params.zw);
  // What lies within a voxel of p projects about as far as a voxel at p's depth across the view.
  float r_px = min(radius / max(length(world_position_at(pixel + ivec2(1, 0), depth) - p), 1e-20),
                   VCT_NEAR_MAX_PIXELS);
  if (r_px < 1.0) return r;  // a voxel under a pixel: nothing to sample
  vec2 centre = vec2(pixel) + 0.5;
  float vis = 0.0, open = 0.0;
  vec3 light = vec3(0.0);
  for (int k = 0; k < VCT_NEAR_SLICES; ++k) {
    float phi = (float(k) + 0.5) * (VCT_PI / float(VCT_NEAR_SLICES));
    vec2 dir = vec2(cos(phi), sin(phi));
    vec2 ndc0 = centre / frame.shadow_params.zw * 2.0 - 1.0, dndc = dir / frame.shadow_params.zw * 2.0;
    vec4 a0 = frame.inv_view_proj * vec4(ndc0, 1.0, 1.0), b0 = frame.inv_view_proj * vec4(ndc0, 0.5, 1.0);
    vec4 dt = frame.inv_view_proj * vec4(dndc, 0.0, 0.0);  // (per pixel along the slice)
    // the slice: the plane of the view vector and this screen direction
    vec3 sd = slice_ray_on_plane(a0, b0, dt, 1.0, p, view_v) - p;
    sd = normalize(sd - view_v * dot(sd, view_v));
    vec3 axis = normalize(cross(sd, view_v));
    vec3 np = n - axis * dot(n, axis);
    float len = length(np);
    if (!(len > 1e-6)) continue;
    float g = (dot(np, sd) >= 0.0 ? 1.0 : -1.0) * acos(clamp(dot(np, view_v) / len, -1.0, 1.0));
    float h[2];
    vec3 top[2], top_n[2];
    for (int side = 0; side < 2; ++side) {
      float best = -1.0;  // horizon cosine from the view vector (-1: none)
      top[side] = p;
      top_n[side] = n;
      for (int j = 1; j <= VCT_NEAR_STEPS; ++j) {
        float t = (side == 0 ? 1.0 : -1.0) * r_px * float(j) / float(VCT_NEAR_STEPS);
        ivec2 q = ivec2(floor(centre + t * dir));
        if (q == pixel) continue;
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) break;
        float dq = texelFetch(gbuffer_depth, q, 0).r;
        if (dq <= 0.0) continue;  // the background
        // q's surface where the slice crosses it (q's centre lies up to half a pixel off the
        // slice: on a plane seen obliquely, that alone raised the horizon by 15 %)
        vec3 sq = world_position_at(q, dq), nq = oct_decode(texelFetch(gbuffer_normal, q, 0).xy);
        vec3 hit = slice_ray_on_plane(a0, b0, dt, t, sq, nq);
        if (!(distance(hit, sq) <= radius)) continue;  // (a surface seen edge-on: q holds no point of the slice)
        vec3 w = hit - p;
        float dist = length(w);
        if (!(dist > 1e-9) || dist > radius) continue;
        // (faded out over the radius's last quarter: no edge where a surface crosses it)
        float c = mix(-1.0, dot(w, view_v) / dist, clamp(4.0 * (1.0 - dist / radius), 0.0, 1.0));
        if (c > best) {
          best = c;
          top[side] = hit;
          top_n[side] = nq;
        }
      }
      float a = acos(clamp(best, -1.0, 1.0));
      h[side] = side == 0 ? g + min(a - g, 0.5 * VCT_PI) : g + max(-a - g, -0.5 * VCT_PI);
    }
    float full = len * (slice_arc(g + 0.5 * VCT_PI, g) + slice_arc(g - 0.5 * VCT_PI, g));
    float seen = len * (slice_arc(h[0], g) + slice_arc(h[1], g));
    open += full;
    vis += seen;
    for (int side = 0; side < 2 && radiance; ++side) {
      float edge = side == 0 ? g + 0.5 * VCT_PI : g - 0.5 * VCT_PI;
      float blocked = len * (slice_arc(edge, g) - slice_arc(h[side], g));
      if (!(blocked > 1e-5)) continue;
      // The blocking surface's light towards p, from the mip-0 faces that hold it (the light of
      // what they hold whatever its coverage: a blend of faces and voxels dilutes it). Two reads,
      // the better covered counts: along the line of sight, half a voxel into the surface (a
      // step's riser, seen edge-on from the camera); and the face that p's side of the surface
      // faces, half a voxel behind the surface along its normal (a wall beside p, which the line
      // of sight grazes: a furnace's corner read 10 % of its walls' light along it). Where both
      // hold little (under 5-20 %: the back of a one-sided sheet, whose voxels hold its light
      // only on the side its normal faces) the side is dark.
      vec3 d = normalize(top[side] - p);
      vec3 tn = top_n[side] * (dot(p - top[side], top_n[side]) >= 0.0 ? 1.0 : -1.0);  // towards p
      vec3 at_d = top[side] + d * (0.5 * radius), at_n = top[side] - tn * (0.5 * radius);
      vec4 c = voxel_to_coverage(voxel_sample_mip(voxel_radiance, (at_d - voxel.origin_voxel.xyz) / voxel.extent.xyz, d, 0.0));
      vec4 cn = voxel_to_coverage(voxel_sample_mip(voxel_radiance, (at_n - voxel.origin_voxel.xyz) / voxel.extent.xyz, -tn, 0.0));
      if (cn.a > c.a) c = cn;
      if (c.a > 0.05) light += blocked * smoothstep(0.05, 0.2, c.a) * (c.rgb / c.a);
    }
  }
  if (open > 1e-6) {
    r.visibility = clamp(vis / open, 0.0, 1.0);
    r.radiance = light / open;
  }
  return r;
}

#ifdef VCT_PASSES
// This pixel's render passes, filled by shade_pixel (surfaces; deferred.comp fills the background's).
vec3 pass_values[VCT_PASS_COUNT];
#endif

vec4 shade_pixel(ivec2 pixel, vec2 v_ndc) {
  float depth = texelFetch(gbuffer_depth, pixel, 0).r;
  if (depth <= 0.0) {  // reversed Z: 0 is the far plane, nothing was drawn
    return vec4(environment_present() ? background_radiance(v_ndc) : frame.world_color.rgb, frame.world_color.a);
  }
  vec4 world = frame.inv_view_proj * vec4(v_ndc, depth, 1.0);
  vec3 p = world.xyz / world.w;
  vec3 v = frame.camera_position.w > 0.5 ? -frame.camera_forward.xyz
                                          : normalize(frame.camera_position.xyz - p);
  vec3 n = oct_decode(texelFetch(gbuffer_normal, pixel, 0).xy);
  vec4 albedo_spec = texelFetch(gbuffer_albedo, pixel, 0);
  uint material_index = texelFetch(gbuffer_material, pixel, 0).r;
  GpuMaterial m = materials.items[material_index];
  vec3 kd = albedo_spec.rgb;
  vec3 ks = m.ks_ns.rgb * albedo_spec.a;
  float ns = pixel_ns(pixel, m);
  float f0 = m.emission_f0.a;
  if ((m.textures.w & VCT_PARAM_METALLIC) != 0) {
    // Metallic texel: kd holds the base colour, ks the dielectric specular colour, f0 the
    // dielectric F0 (Principled: diffuse base (1 - metallic), specular mix(ks, base, metallic)).
    float metallic = texelFetch(gbuffer_params, pixel, 0).g;
    ks = mix(ks, kd, metallic);
    f0 = mix(f0, 1.0, metallic);
    kd *= 1.0 - metallic;
  }

  int view = frame.counts.z;
  int flags = voxel.modes.z;
  bool radiance = (flags & VCT_GI_RADIANCE) != 0;
  bool want_diffuse, want_specular;
  indirect_wants(want_diffuse, want_specular);
  Indirect ind = Indirect(vec3(0.0), vec3(0.0), 1.0, false);
  // deferred.comp is built for one way of getting the indirect light (DeferredPass::shading_program:
  // VCT_GATHER_UPSAMPLED when the frame's gather is sub-sampled, VCT_GATHER_FULL_RATE, or
  // VCT_GATHER_OFF without a voxel grid): on llvmpipe, which runs every branch masked, the code
  // of the ways a frame does not take still ran for every pixel (the gather's cost GI-off frames
  // 38 % of their shading, though no pixel took it).
#if defined(VCT_GATHER_UPSAMPLED)
  if (want_diffuse || want_specular) ind = upsample_indirect(pixel, p, n);
#elif defined(VCT_GATHER_FULL_RATE)
  if (want_diffuse || want_specular) ind = gather_indirect(p, n, v, ns, want_diffuse, want_specular);
#endif
  if (want_diffuse && (flags & VCT_GI_NEAR) != 0) {  // (near_field.comp, for every pixel)
    vec4 near = texelFetch(near_field_tex, pixel, 0);
    ind.diffuse = ind.diffuse * near.a + near.rgb;
    ind.ao *= near.a;
  }
  float n_dot_v = max(dot(n, v), 0.0);
  float fresnel_v = specular_fresnel(f0, n_dot_v);
  vec3 diffuse_weight = kd;  // as phong_brdf: the specular layer adds on top (Cycles 3.4)
  // Indirect diffuse: Kd times the cosine-weighted average incoming radiance. Without a radiance
  // grid (AO-only GI) the sky light is attenuated by the traced ambient occlusion instead.
  vec3 indirect_light = vec3(0.0);
  if (radiance && (flags & VCT_GI_DIFFUSE) != 0) indirect_light = ind.diffuse;
  else if (!radiance && (flags & VCT_GI_AO) != 0) indirect_light = sky_irradiance(n) * ind.ao;
  vec3 indirect_diffuse = diffuse_weight * indirect_light;
  vec3 indirect_specular = fresnel_v * ks * ind.specular;
  vec3 color;
  if (view == VCT_DEBUG_AO) {
    color = vec3(ind.ao);
  } else if (view == VCT_DEBUG_INDIRECT_DIFFUSE) {
    color = radiance ? diffuse_weight * ind.diffuse : indirect_diffuse;
  } else if (view == VCT_DEBUG_INDIRECT_SPECULAR) {
    color = fresnel_v * ks * ind.specular;
  } else if (view == VCT_DEBUG_ALBEDO) {
    color = kd;
  } else if (view == VCT_DEBUG_NORMAL) {
    color = n * 0.5 + 0.5;
  } else if (view == VCT_DEBUG_DEPTH) {
    color = vec3(depth);
  } else {
#ifdef VCT_PASSES
    // The full view's terms grouped as Blender's passes (docs/native-api.md "Render passes"):
    // Combined = (DiffDir + DiffInd) DiffCol + (GlossDir + GlossInd) GlossCol + Emit (+ Env).
    // Diffuse: colour Kd, light the irradiance / pi. Glossy: colour F(n.v) Ks, the specular
    // reflectance towards the viewer; direct light the lights' F(n.l) lobe / F(n.v) (F(n.v) is
    // 0 only where F0 = 0, and then so is every F(n.l)), indirect the specular cone's radiance.
    vec3 diffuse_direct = vec3(0.0), glossy_reflected = vec3(0.0);
    for (int i = 0; i < frame.counts.x; ++i) {
      vec3 l;
      vec3 e = incident_light(lights.items[i], p, n, frame.counts.y, frame.shadow_params.x, l);
      if (all(equal(e, vec3(0.0)))) continue;
      diffuse_direct += e * (1.0 / VCT_PI);
      glossy_reflected += e * phong_glossy(ns, f0, n, l, v);
    }
    vec3 glossy_color = fresnel_v * ks;
    vec3 glossy_direct = fresnel_v > 0.0 ? glossy_reflected / fresnel_v : vec3(0.0);
    pass_values[VCT_PASS_DEPTH] = vec3(dot(p - frame.camera_position.xyz, frame.camera_forward.xyz));
    pass_values[VCT_PASS_NORMAL] = n;
    pass_values[VCT_PASS_DIFFUSE_DIRECT] = diffuse_direct;
    pass_values[VCT_PASS_DIFFUSE_INDIRECT] = indirect_light;
    pass_values[VCT_PASS_DIFFUSE_COLOR] = kd;
    pass_values[VCT_PASS_GLOSSY_DIRECT] = glossy_direct;
    pass_values[VCT_PASS_GLOSSY_INDIRECT] = ind.specular;
    pass_values[VCT_PASS_GLOSSY_COLOR] = glossy_color;
    pass_values[VCT_PASS_EMISSION] = m.emission_f0.rgb;
    pass_values[VCT_PASS_ENVIRONMENT] = vec3(0.0);
    pass_values[VCT_PASS_AO] = vec3(ind.ao);
    color = (diffuse_direct + indirect_light) * kd + (glossy_direct + ind.specular) * glossy_color +
            m.emission_f0.rgb;
#else
    color = vec3(0.0);
    for (int i = 0; i < frame.counts.x; ++i)
      color += light_contribution(lights.items[i], p, n, v, kd, ks, ns, f0);
    color += m.emission_f0.rgb;
    if (view == VCT_DEBUG_FULL) color += indirect_diffuse + indirect_specular;
#endif
  }
  // No NaN or Inf leaves the renderer; clamp to the float16 range the viewport uploads.
  if (any(isnan(color))) color = vec3(0.0);
  color = clamp(color, vec3(0.0), vec3(65504.0));
  return vec4(color, 1.0);
}
