#include "voxel_stages.h"

#include <algorithm>
#include <cstdlib>
#include <string>

namespace vct {
namespace {
GLuint groups(int n, int size) { return static_cast<GLuint>((n + size - 1) / size); }

// "#define <prefix>LDR" (CHDR, HDR): a shader's variant for the emittance mode.
std::string mode_define(const char* prefix, EmittanceMode m) {
  const char* mode = m == EmittanceMode::Ldr ? "LDR" : m == EmittanceMode::Chdr ? "CHDR" : "HDR";
  return std::string("#define ") + prefix + mode + "\n";
}

void dispatch_faces(const VoxelGridLayout& g) {
  glDispatchCompute(groups(6 * g.dims.x, 4), groups(g.dims.y, 4), groups(g.dims.z, 4));
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
}
}  // namespace

// GPUs trace one invocation per cone (two bounce passes on an H100 0.81 -> 0.64 ms at 128 voxels,
// 2.39 -> 2.03 ms at 256, likely for the invocations in flight; docs/performance.md); llvmpipe,
// which runs a work group's invocations as SIMD lanes on one core, one per face (per cone there:
// 635-676 ms against 450-495 ms). VCT_BOUNCE_PER_CONE=0/1 overrides the
// choice; the fix-up and the bounce pass of one renderer read it when they are made, so agree.
std::string bounce_list_define() {
  bool per_cone = !software_rasterizer();
  if (const char* e = std::getenv("VCT_BOUNCE_PER_CONE")) per_cone = std::string(e) != "0";
  return per_cone ? "#define VCT_BOUNCE_PER_CONE\n" : "";
}

VoxelizePass::VoxelizePass(const ShaderLibrary& shaders, ComputePrograms& programs)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "voxelize.vert"},
                                      {GL_GEOMETRY_SHADER, "voxelize.geom"},
                                      {GL_FRAGMENT_SHADER, "voxelize.frag"}})),
      empty_fbo_(make_framebuffer()),
      programs_(programs) {
  hw_conservative_ = epoxy_has_gl_extension("GL_NV_conservative_raster");
  // glClearTexImage is a memset on a software rasteriser, and slow on NVIDIA's 3D textures
  // (voxel_clear.comp)
  compute_clears_ = !software_rasterizer();
  // (VCT_COMPUTE_CLEARS=0/1 overrides it: tests run the compute path on llvmpipe too)
  if (const char* e = std::getenv("VCT_COMPUTE_CLEARS")) compute_clears_ = std::string(e) != "0";
}

void VoxelizePass::clear_attributes(const VoxelGrids& g) {
  // R32UI textures, or the R32UI views of the RGBA8 ones (0: not allocated for these settings)
  const GLuint textures[] = {g.coverage.get(), g.packed_emittance.get(), g.normal_view.get(),
                             g.albedo_view.get(), g.surface_view.get(), g.material.get()};
  const GLuint zero = 0;
  if (compute_clears_) glUseProgram(programs_.get("voxel_clear.comp", ""));
  for (GLuint t : textures) {
    if (!t) continue;
    if (!compute_clears_) {
      glClearTexImage(t, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
      continue;
    }
    glBindImageTexture(VCT_IMG_MIP_DST, t, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R32UI);
    glDispatchCompute(groups(6 * g.layout.dims.x, 8), groups(g.layout.dims.y, 4), groups(g.layout.dims.z, 4));
  }
  if (compute_clears_) glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  if (g.hdr_sums) glClearNamedBufferData(g.hdr_sums.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

void VoxelizePass::execute(const GpuScene& scene, const ShadowPass& shadows, const VoxelGrids& g,
                           const Settings& s) {
  clear_attributes(g);

  glBindImageTexture(VCT_IMG_COVERAGE, g.coverage.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.packed_emittance)
    glBindImageTexture(VCT_IMG_EMITTANCE, g.packed_emittance.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.normal_view)
    glBindImageTexture(VCT_IMG_NORMAL, g.normal_view.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.albedo_view)
    glBindImageTexture(VCT_IMG_ALBEDO, g.albedo_view.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.surface_view)
    glBindImageTexture(VCT_IMG_SURFACE, g.surface_view.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.material) glBindImageTexture(VCT_IMG_MATERIAL, g.material.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.hdr_sums) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_HDR_SUMS, g.hdr_sums.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_LIGHTS, scene.light_buffer.get());
  shadows.bind_for_sampling();

  const glm::ivec3 d = g.layout.dims;
  int side = std::max(d.x, std::max(d.y, d.z));
  glNamedFramebufferParameteri(empty_fbo_.get(), GL_FRAMEBUFFER_DEFAULT_WIDTH, side);
  glNamedFramebufferParameteri(empty_fbo_.get(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, side);
  glBindFramebuffer(GL_FRAMEBUFFER, empty_fbo_.get());
  // One viewport per dominant axis (spec 5.3.6.2): X -> (Y, Z), Y -> (Z, X), Z -> (X, Y).
  glViewportIndexedf(0, 0, 0, static_cast<float>(d.y), static_cast<float>(d.z));
  glViewportIndexedf(1, 0, 0, static_cast<float>(d.z), static_cast<float>(d.x));
  glViewportIndexedf(2, 0, 0, static_cast<float>(d.x), static_cast<float>(d.y));
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  bool hw = s.raster_mode == RasterMode::Hardware && hw_conservative_;
  if (hw) glEnable(GL_CONSERVATIVE_RASTERIZATION_NV);
  glUseProgram(program_.get());
  // One draw per instance and material, of the LOD meshes (location 1: lod_face_normals).
  scene.draw_all(true, 0, true, 1);
  if (hw) glDisable(GL_CONSERVATIVE_RASTERIZATION_NV);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                  GL_SHADER_STORAGE_BARRIER_BIT);
  glBindSampler(VCT_TEX_SHADOW_COMPARE, 0);
  glBindSampler(VCT_TEX_SHADOW_DEPTH, 0);
}

void VoxelInjectPass::execute(const GpuScene& scene, const ShadowPass& shadows, const VoxelGrids& g,
                              const Settings& s) {
  glUseProgram(programs_.get("voxel_inject.comp", mode_define("VCT_INJECT_", s.emittance_mode)));
  glBindImageTexture(VCT_IMG_COVERAGE, g.coverage.get(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
  glBindImageTexture(VCT_IMG_MATERIAL, g.material.get(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
  glBindImageTexture(VCT_IMG_SURFACE, g.surface_view.get(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
  glBindTextureUnit(VCT_TEX_VOXEL_NORMAL, g.normal.get());
  glBindTextureUnit(VCT_TEX_VOXEL_ALBEDO, g.albedo.get());
  if (g.packed_emittance)
    glBindImageTexture(VCT_IMG_EMITTANCE, g.packed_emittance.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R32UI);
  if (g.hdr_sums) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_HDR_SUMS, g.hdr_sums.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_LIGHTS, scene.light_buffer.get());
  shadows.bind_for_sampling();
  dispatch_faces(g.layout);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  glBindSampler(VCT_TEX_SHADOW_COMPARE, 0);
  glBindSampler(VCT_TEX_SHADOW_DEPTH, 0);
}

void VoxelFixupPass::execute(VoxelGrids& g, int target, int zero_grid, const Settings& s) {
  glBindImageTexture(VCT_IMG_COVERAGE, g.coverage.get(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
  if (g.needs.opacity) {  // AO-only: coverage -> the opacity grid's mip 0
    glUseProgram(programs_.get("voxel_fixup.comp", "#define VCT_FIXUP_OPACITY\n"));
    glBindImageTexture(VCT_IMG_MIP_DST, g.opacity.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R16F);
    dispatch_faces(g.layout);
  }
  if (!g.needs.radiance) return;
  glUseProgram(programs_.get("voxel_fixup.comp", mode_define("VCT_FIXUP_", s.emittance_mode)));
  glBindImageTexture(VCT_IMG_MIP_DST, g.radiance[target].get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  if (g.packed_emittance)
    glBindImageTexture(VCT_IMG_EMITTANCE, g.packed_emittance.get(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
  if (g.hdr_sums) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_HDR_SUMS, g.hdr_sums.get());
  if (g.direct) glBindImageTexture(VCT_IMG_DIRECT, g.direct.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  if (g.occupied) {  // the list of surface faces for the bounce pass, rebuilt with the radiance
    const GLuint args[4] = {0, 1, 1, 0};
    glNamedBufferSubData(g.occupied_args.get(), 0, sizeof(args), args);
    const GLsizeiptr half = static_cast<GLsizeiptr>(g.occupied_bytes / 2);
    const GLuint zero = 0;
    glClearNamedBufferSubData(g.occupied.get(), GL_R32UI, half, half, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_OCCUPIED, g.occupied.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_OCCUPIED_ARGS, g.occupied_args.get());
    if (zero_grid < 0 || !g.radiance[zero_grid]) zero_grid = target;  // (then a second write of the same 0s)
    glBindImageTexture(VCT_IMG_BOUNCE_TARGET, g.radiance[zero_grid].get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glUseProgram(programs_.get("voxel_fixup.comp", mode_define("VCT_FIXUP_", s.emittance_mode) +
                                                       "#define VCT_FIXUP_LIST\n" + list_define_));
  }
  dispatch_faces(g.layout);
  g.empty_faces_zero.fill(false);
  g.empty_faces_zero[target] = true;
  if (g.occupied && zero_grid >= 0) g.empty_faces_zero[zero_grid] = true;
  if (g.occupied)
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_TEXTURE_FETCH_BARRIER_BIT);
}

void VoxelMipPass::execute(GLuint texture, bool opacity_only, const VoxelGridLayout& layout,
                           VoxelUniformBuffer& ubo) {
  const char* define = opacity_only ? "#define VCT_MIP_OPACITY\n" : "";
  GLenum fmt = opacity_only ? GL_R16F : GL_RGBA16F;
  glUseProgram(programs_.get("voxel_mip.comp", define));
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, texture);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
  for (int level = 0; level + 1 < layout.levels; ++level) {
    ubo.set_pass(level);
    glBindImageTexture(VCT_IMG_MIP_DST, texture, level + 1, GL_TRUE, 0, GL_WRITE_ONLY, fmt);
    glm::ivec3 d1 = glm::max(layout.dims >> (level + 1), glm::ivec3(1));
    glDispatchCompute(groups(6 * d1.x, 4), groups(d1.y, 4), groups(d1.z, 4));
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
  }
}

VoxelBouncePass::VoxelBouncePass(ComputePrograms& programs)
    : programs_(programs), trace_sampler_(make_voxel_trace_sampler()), list_define_(bounce_list_define()) {}

void VoxelBouncePass::execute(VoxelGrids& g, int from, int to) {
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, g.radiance[from].get());
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, trace_sampler_.get());
  glBindTextureUnit(VCT_TEX_VOXEL_DIRECT, g.direct.get());
  glBindTextureUnit(VCT_TEX_VOXEL_NORMAL, g.normal.get());
  glBindTextureUnit(VCT_TEX_VOXEL_ALBEDO, g.albedo.get());
  // One work group per block of 4x4x4 faces that holds a surface (the fix-up's list, an
  // indirect dispatch), not one per block of the grid, most of which are empty (an invocation
  // per empty face that returns at once left most lanes of a warp idle: 0.17-0.20 of the texel
  // rate on an H200, docs/performance.md). The faces without a surface hold 0 in both grids
  // since the fix-up, so nothing is cleared here.
  if (!g.occupied) {  // no list (a grid past the largest storage block): every face
    glUseProgram(programs_.get("voxel_bounce.comp", defines_));
    glBindImageTexture(VCT_IMG_MIP_DST, g.radiance[to].get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    dispatch_faces(g.layout);
    glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
    return;
  }
  if (!g.empty_faces_zero[to]) {  // (a grid the fix-up did not reach: the progressive viewport's old display)
    const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    glClearTexImage(g.radiance[to].get(), 0, GL_RGBA, GL_FLOAT, zero);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    g.empty_faces_zero[to] = true;
  }
  glUseProgram(programs_.get("voxel_bounce.comp", defines_ + "#define VCT_BOUNCE_LIST\n" + list_define_));
  glBindImageTexture(VCT_IMG_MIP_DST, g.radiance[to].get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_OCCUPIED, g.occupied.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_OCCUPIED_ARGS, g.occupied_args.get());
  glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, g.occupied_args.get());
  glDispatchComputeIndirect(0);
  glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
}

}  // namespace vct
