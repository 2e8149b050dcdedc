// Shared by the C++ renderer and every GLSL shader: each buffer layout and binding slot exists once.
// Only vec4/mat4/ivec4/uvec4 members, so std140/std430 and the C++ layout are identical.
#ifndef VCT_INTEROP_H
#define VCT_INTEROP_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace vct::interop {
using vec4 = glm::vec4;
using mat4 = glm::mat4;
using ivec4 = glm::ivec4;
using uvec4 = glm::uvec4;
#define VCT_BEGIN_UBO(Name, slot) struct Name {
#define VCT_END_UBO(instance) };
#define VCT_BEGIN_SSBO(Name, slot) struct Name {
#define VCT_END_SSBO(instance) };
#else
#define VCT_BEGIN_UBO(Name, slot) layout(std140, binding = slot) uniform Name {
#define VCT_END_UBO(instance) } instance;
#define VCT_BEGIN_SSBO(Name, slot) layout(std430, binding = slot) readonly buffer Name {
#define VCT_END_SSBO(instance) } instance;
#endif

// ---- binding slots ----
#define VCT_UBO_FRAME 0
#define VCT_UBO_SHADOW_PASS 1
#define VCT_UBO_VOXEL 2
#define VCT_SSBO_LIGHTS 0
#define VCT_SSBO_MATERIALS 1
#define VCT_SSBO_HDR_SUMS 2
#define VCT_SSBO_PROBES 3
#define VCT_SSBO_INSTANCES 4
#define VCT_SSBO_NONFINITE 5     // resolve.comp: count of pixels with a non-finite channel
#define VCT_SSBO_SAMPLES 6       // VCT_COUNT_SAMPLES variants: 3D texture samples per pass
#define VCT_SSBO_OCCUPIED 7      // voxel faces that hold a surface (fix-up appends, bounce pass reads)
#define VCT_SSBO_OCCUPIED_ARGS 8 // its (groups, 1, 1, count): the bounce pass's indirect dispatch
#define VCT_SSBO_EMITTANCE_CLIP 9 // voxelization, re-injection: the brightest radiance over the emittance format's limit (float bits; 0: none)
// uniform location of the instance index in the vertex shaders that draw the scene (instance.glsl)
#define VCT_LOC_INSTANCE 7

#define VCT_TEX_BASE_COLOR 0
#define VCT_TEX_SPECULAR 1
#define VCT_TEX_NORMAL_MAP 2
#define VCT_TEX_GBUFFER_ALBEDO 3
#define VCT_TEX_GBUFFER_NORMAL 4
#define VCT_TEX_GBUFFER_MATERIAL 5
#define VCT_TEX_GBUFFER_DEPTH 6
#define VCT_TEX_SHADOW_COMPARE 7
#define VCT_TEX_SHADOW_DEPTH 8
#define VCT_TEX_VOXEL_RADIANCE 9     // traced: rgb emitted radiance, a opacity (with mips)
#define VCT_TEX_VOXEL_OPACITY 10     // traced in AO-only use (R8, with mips)
#define VCT_TEX_VOXEL_DIRECT 11      // mip 0 of the direct emittance (bounce input)
#define VCT_TEX_VOXEL_NORMAL 12
#define VCT_TEX_VOXEL_ALBEDO 13
#define VCT_TEX_INDIRECT_LO 14       // sub-sampled gather: rgb diffuse, a AO
#define VCT_TEX_INDIRECT_LO_SPEC 15  // sub-sampled gather: rgb specular
#define VCT_TEX_ENVIRONMENT 16       // the world's image as a mip-mapped cube map (environment.glsl)
#define VCT_TEX_PARAMS 17            // a material's roughness (R), metallic (G), alpha (A) texture
#define VCT_TEX_GBUFFER_PARAMS 18    // G-buffer: per-pixel roughness (R), metallic (G)
#define VCT_TEX_ENVIRONMENT_BACKGROUND 19  // the world's image as the camera sees it (a sun taken out of the lighting kept)
#define VCT_TEX_NEAR_FIELD 20       // the gather's near field (near_field.comp): rgb the blocked share's light, a the visibility

// (image units 0-7: GL guarantees 8, and NVIDIA exposes 8)
#define VCT_IMG_COVERAGE 0           // r32ui, mip 0: summed surface coverage per face, VCT_COVERAGE_ONE = 1
#define VCT_IMG_EMITTANCE 1          // r32ui: LDR moving average (RGBA8 + count) / CHDR max, mip 0
#define VCT_IMG_NORMAL 2
#define VCT_IMG_ALBEDO 3
#define VCT_IMG_SURFACE 4            // r32ui view of RGBA8: mean surface point in the voxel (re-injection)
#define VCT_IMG_MIP_DST 5
#define VCT_IMG_MATERIAL 6           // r32ui: 1 + the material index (re-injection)
#define VCT_IMG_DIRECT 7
#define VCT_IMG_BOUNCE_TARGET 2    // the fix-up's view of the other radiance grid (it binds no normals)

// ---- enumerations ----
#define VCT_SHADOW_NONE 0
#define VCT_SHADOW_PCF 1
#define VCT_SHADOW_PCSS 2

#define VCT_DEBUG_FULL 0
#define VCT_DEBUG_DIRECT 1
#define VCT_DEBUG_ALBEDO 2
#define VCT_DEBUG_NORMAL 3
#define VCT_DEBUG_DEPTH 4
#define VCT_DEBUG_AO 5
#define VCT_DEBUG_INDIRECT_DIFFUSE 6
#define VCT_DEBUG_INDIRECT_SPECULAR 7
#define VCT_DEBUG_VOXEL_OPACITY 8
#define VCT_DEBUG_VOXEL_EMITTANCE 9
#define VCT_DEBUG_VOXEL_NORMAL 10

// Render passes (docs/native-api.md "Render passes"): FrameUniforms.gi.y holds bit 1 << id of
// each pass asked for; the deferred pass writes each into its own layer of an RGBA32F array (the
// passes asked for, in id order). Combined is the output image itself.
#define VCT_PASS_DEPTH 0
#define VCT_PASS_NORMAL 1
#define VCT_PASS_DIFFUSE_DIRECT 2
#define VCT_PASS_DIFFUSE_INDIRECT 3
#define VCT_PASS_DIFFUSE_COLOR 4
#define VCT_PASS_GLOSSY_DIRECT 5
#define VCT_PASS_GLOSSY_INDIRECT 6
#define VCT_PASS_GLOSSY_COLOR 7
#define VCT_PASS_EMISSION 8
#define VCT_PASS_ENVIRONMENT 9
#define VCT_PASS_AO 10
#define VCT_PASS_COUNT 11
#define VCT_PASS_BACKGROUND_DEPTH 1e10  // Depth where no surface is (Cycles' value)

// GpuMaterial.textures.w: the channels of the material's params texture (Material::kParam*)
#define VCT_PARAM_ROUGHNESS 1
#define VCT_PARAM_METALLIC 2
#define VCT_PARAM_ALPHA 4

#define VCT_EMITTANCE_LDR 0
#define VCT_EMITTANCE_CHDR 1
#define VCT_EMITTANCE_HDR 2
// The largest voxel radiance LDR (RGBA8) and CHDR (pack_chdr) store; brighter light is clamped
// there (the renderer warns: VCT_SSBO_EMITTANCE_CLIP).
#define VCT_LDR_MAX 1.0
#define VCT_CHDR_MAX 127.0

#define VCT_RASTER_OFF 0
#define VCT_RASTER_SOFTWARE 1
#define VCT_RASTER_HARDWARE 2

// voxel flags (VoxelUniforms.modes.z)
#define VCT_GI_DIFFUSE 1
#define VCT_GI_SPECULAR 2
#define VCT_GI_AO 4
#define VCT_GI_RADIANCE 8            // a radiance grid exists (else only opacity)
#define VCT_GI_NORMALS 16            // voxelization writes normals and albedo (bounces)
#define VCT_GI_ON 32
#define VCT_GI_RELIGHT 64            // voxelization keeps what light re-injection needs (surface, material)
#define VCT_GI_NEAR 128              // near-field occlusion from the depth buffer (deferred pass)

// Traced grids store extinction, not coverage (docs/gi.md): alpha = optical depth across one voxel
// of that level / VCT_SIGMA_MAX, rgb = radiance * alpha. A full voxel (coverage 1) has optical
// depth VCT_SIGMA_MAX: it transmits e^-6 = 0.25 % of a ray that crosses it. Not more: filtering
// spreads that depth over the samples beside a wall, and a cone that passes a wall without
// crossing it absorbs a share of it (24, e^-24, made the open Cornell box 4-8 % too bright per
// bounce; docs/accuracy.md "Fifth session"). Mip 0 is written as (radiance, 0 or 1).
#define VCT_SIGMA_MAX 6.0

// Cones sample the mip this many levels finer than the one whose cells are their diameter
// (cone_lod; docs/gi.md "The cone's mip"). Trilinear filtering of that level spreads what it
// holds over a tent two cells wide on top of the cell's own box: about twice the cone's
// cross-section, so a cone near a floor or an open side absorbs the floor before any of its rays
// reach it (the Cornell boxes' open front: a cone read 0.30 where the voxels' own rays read 0.19).
// A whole level (the tent as wide as the cone) is closer for the boxes and loses the atrium's
// thin-column light; half a level is the measured compromise (docs/accuracy.md "Twelfth session").
#define VCT_CONE_MIP_OFFSET 0.5

// Where a cone reads the light of a closed side of the content box that its cross-section
// crosses: this many times the distance at which the disc first reaches the side's plane
// (cone_trace_from; docs/gi.md "Closed sides").
#define VCT_CLOSED_READ 3.0

// The geometric walk that finds the share of a cone's rays which leave through an open side of
// the content box before they meet a closed one (cone_open_first_share): this many steps, spaced
// evenly in log distance from where the cone's disc first reaches a side to the cone's end
// (docs/gi.md "Open sides: the rays that leave are set aside").
#define VCT_OPEN_STEPS 20

// The bounce passes trace at most this many diffuse cones per voxel face, whatever the final
// gather's set (docs/gi.md "Bounce cones"; the thesis' Table 7.4 uses 9 for both).
#define VCT_BOUNCE_CONES_MAX 9
// Listed blocks of 4x4x4 faces per bounce work group (voxel_bounce.comp compacts their surface
// faces, about a quarter of each, onto its 64 invocations; voxel_fixup.comp sizes the dispatch
// with it). One invocation per cone (GPUs, VCT_BOUNCE_PER_CONE, voxel_stages.cpp): 2 blocks, the
// most invocations in flight that still fill a group (H100: 1 block 0.64, 2 0.64, 4 0.71 ms);
// one per face (llvmpipe): 4.
#ifdef VCT_BOUNCE_PER_CONE
#define VCT_BOUNCE_LIST_BLOCKS 2
#else
#define VCT_BOUNCE_LIST_BLOCKS 4
#endif

#define VCT_COVERAGE_ONE 65536.0

#define VCT_HDR_WORDS 7              // per voxel face: R, G, B as (lo, hi) 64-bit fixed point, count

#define VCT_PCSS_BLOCKER_TAPS 16
#define VCT_PCSS_FILTER_TAPS 16

// One spotlight as the shaders see it (spec 5.3.3, 5.3.5).
struct GpuLight {
  mat4 view_proj;          // world -> shadow clip space (reversed Z, zero-to-one)
  vec4 position_radius;    // xyz: position (distant: unused), w: light size (m; distant: tan of angular radius)
  vec4 direction_fov;      // xyz: shadow-frustum forward axis, w: tan(fov/2) (distant: ortho half extent)
  vec4 intensity;          // rgb: W/sr (distant: W/m^2), w: 1 if it casts a shadow
  vec4 cone;               // x: cos half cone (< -1: none), y: smooth width, z: profile power, w: 1 if distant
  vec4 profile_axis;       // xyz: emission axis: of the cone and of the cosine profile
  vec4 shadow;             // x: shadow layer, y: constant bias (texels), z: normal bias (texels), w: 1/shadow size
  vec4 clip;               // x: near, y: far of the shadow frustum (distant: depth range), z: face (+-(k+1): +-frame axis k; 0: none), w: unused
  vec4 frame_x;            // xyz: the frame shared by the faces of one light (scene.h Light::frame), w: unused
  vec4 frame_y;
  vec4 frame_z;
};

// One material (spec 5.3.5 eq. 5.1-5.2), indexed by the G-buffer's material index.
struct GpuMaterial {
  vec4 kd;                 // rgb diffuse albedo, a: unused
  vec4 ks_ns;              // rgb specular colour, a: Phong exponent
  vec4 emission_f0;        // rgb emitted radiance, a: Schlick F0
  ivec4 textures;          // x: base colour, y: specular, z: normal map present (0/1), w: params channels (VCT_PARAM_*)
  vec4 normal_strength;    // x: normal map strength
  vec4 uv_u;               // xyz: u' = dot(xyz, (u, v, 1)) for every texture (Mapping), w: constant alpha
  vec4 uv_v;               // xyz: v' = dot(xyz, (u, v, 1)), w: alpha threshold (< 0: opaque)
};

// One drawn instance of a mesh (Scene::instances): object -> world, and its normal matrix.
struct GpuInstance {
  mat4 model;
  mat4 normal;             // upper 3x3: cofactor matrix times sign(det) (= inverse transpose up to scale)
};

VCT_BEGIN_UBO(FrameUniforms, VCT_UBO_FRAME)
  mat4 view_proj;          // world -> clip (reversed Z)
  mat4 inv_view_proj;      // clip -> world, to rebuild positions from depth
  vec4 camera_position;    // xyz: camera position (ortho: a point on the near plane), w: 1 if ortho
  vec4 camera_forward;     // xyz: view direction (ortho rays), w: unused
  vec4 world_color;        // rgb: background radiance, a: film alpha of the background
  ivec4 counts;            // x: light count, y: shadow filter, z: debug view, w: normal mapping on
  vec4 shadow_params;      // x: PCSS light size scale, y: scene scale (m), z: viewport width, w: height
  ivec4 gi;                // x: indirect light sub-sampling factor (1, 2, 4; spec 8.1.8), y: render passes (bits), zw: unused
  mat4 environment_rotation;  // world direction -> the environment image's (upper 3x3)
  vec4 environment;        // x: strength, y: last mip level, z: log2 sqrt(mip 0 texel solid angle), w: 1 if present
VCT_END_UBO(frame)

VCT_BEGIN_UBO(ShadowPassUniforms, VCT_UBO_SHADOW_PASS)
  mat4 view_proj;
  vec4 position_distant;   // xyz: light position, w: 1 if distant
  vec4 direction_texel;    // xyz: light forward, w: texel footprint factor (2 tan(fov/2) / size or 2 extent / size)
  vec4 bias;               // x: constant bias (texels), y: normal-offset bias (texels)
  vec4 clip_plane;         // one-sided lights: geometry behind the emitter casts no shadow
VCT_END_UBO(shadow_pass)

// The voxel grid (spec 5.3.6): 6 faces packed along X (Listing 6), each X*Y*Z voxels.
VCT_BEGIN_UBO(VoxelUniforms, VCT_UBO_VOXEL)
  ivec4 dims;              // xyz: voxels per axis (mip 0), w: mip levels
  vec4 origin_voxel;       // xyz: world position of the grid's min corner, w: voxel size (m)
  vec4 extent;             // xyz: grid size (m), w: 1 / longest extent
  ivec4 modes;             // x: emittance mode, y: raster mode, z: flags (VCT_GI_*), w: diffuse cones
  vec4 trace;              // x: step scale, y: opacity threshold, z: mip bias, w: max distance (m)
  vec4 trace2;             // x: widest specular aperture (rad), y: AO distance (m), z: HDR fixed-point scale, w: debug mip
  ivec4 pass;              // x: mip level being written / bounce index, y: face count, zw: unused
  // The part of the grid that holds the scene (mip-0 voxel units, 0 <= lo <= hi <= dims): cones
  // leave the grid there, and mips read nothing beyond it (docs/gi.md "Content box").
  vec4 content_lo;         // xyz: min corner, w: unused
  vec4 content_hi;         // xyz: max corner, w: unused
VCT_END_UBO(voxel)

#ifdef __cplusplus
static_assert(sizeof(VoxelUniforms) == 9 * 16, "VoxelUniforms layout");
static_assert(sizeof(GpuLight) == 64 + 10 * 16, "GpuLight layout");
static_assert(sizeof(GpuMaterial) == 7 * 16, "GpuMaterial layout");
static_assert(sizeof(GpuInstance) == 2 * 64, "GpuInstance layout");
static_assert(sizeof(FrameUniforms) == 3 * 64 + 7 * 16, "FrameUniforms layout");
}  // namespace vct::interop
#else
VCT_BEGIN_SSBO(LightBuffer, VCT_SSBO_LIGHTS)
  GpuLight items[];
VCT_END_SSBO(lights)
VCT_BEGIN_SSBO(MaterialBuffer, VCT_SSBO_MATERIALS)
  GpuMaterial items[];
VCT_END_SSBO(materials)
VCT_BEGIN_SSBO(InstanceBuffer, VCT_SSBO_INSTANCES)
  GpuInstance items[];
VCT_END_SSBO(instances)
#endif

#endif
