#include "voxel_grids.h"

#include <algorithm>
#include <stdexcept>

namespace vct {
namespace {

constexpr float kHdrScale = 134217728.0f;  // 2^27: 64-bit sums hold 2^20 fragments of 65504

GlTexture make_3d(GLenum format, glm::ivec3 size, int levels) {
  GLuint id = 0;
  glGenTextures(1, &id);  // a generated (not created) name may later become a view's parent
  glBindTexture(GL_TEXTURE_3D, id);
  glTexStorage3D(GL_TEXTURE_3D, levels, format, size.x, size.y, size.z);
  glBindTexture(GL_TEXTURE_3D, 0);
  return GlTexture(id);
}

GlTexture make_view(const GlTexture& parent, GLenum format) {
  GLuint id = 0;
  glGenTextures(1, &id);
  glTextureView(id, GL_TEXTURE_3D, parent.get(), format, 0, 1, 0, 1);
  return GlTexture(id);
}

size_t bytes_3d(glm::ivec3 size, int levels, size_t texel) {
  size_t total = 0;
  for (int l = 0; l < levels; ++l) {
    glm::ivec3 d = glm::max(size >> l, glm::ivec3(1));
    total += static_cast<size_t>(d.x) * d.y * d.z * texel;
  }
  return total;
}

}  // namespace

VoxelNeeds VoxelNeeds::of(const Settings& s) {
  VoxelNeeds n;
  if (!s.gi) return n;
  bool voxel_view = s.debug_view == DebugView::VoxelOpacity || s.debug_view == DebugView::VoxelEmittance ||
                    s.debug_view == DebugView::VoxelNormal;
  bool indirect_view = s.debug_view == DebugView::IndirectDiffuse || s.debug_view == DebugView::IndirectSpecular;
  n.radiance = ((s.indirect_diffuse || s.indirect_specular) && s.bounces >= 1) || indirect_view ||
               s.debug_view == DebugView::VoxelEmittance || s.debug_view == DebugView::VoxelNormal;
  n.opacity = !n.radiance && (s.ambient_occlusion || s.debug_view == DebugView::AmbientOcclusion || voxel_view);
  n.bounce = n.radiance && s.bounces >= 2;
  // Light edits in the viewport re-inject the direct light into the voxels of the last
  // voxelization (VoxelInjectPass) instead of voxelizing again; stills voxelize once.
  n.relight = n.radiance && s.progressive;
  n.normals = n.bounce || n.relight || s.debug_view == DebugView::VoxelNormal;
  n.any = n.radiance || n.opacity;
  return n;
}

bool VoxelGrids::allocate(const VoxelGridLayout& g, const Settings& s, const VoxelNeeds& n) {
  int grids = n.radiance ? (n.bounce ? (s.progressive ? 3 : 2) : 1) : 0;
  bool same = static_cast<bool>(*this) && layout.dims == g.dims && layout.levels == g.levels &&
              needs == n && emittance == s.emittance_mode && grid_count == grids;
  layout = g;
  if (same) return false;
  release();
  const glm::ivec3 packed(6 * g.dims.x, g.dims.y, g.dims.z);
  if (n.radiance) {
    // RGBA16F in every emittance mode: the mips hold extinction, which 8 bits cannot carry
    // (docs/gi.md). LDR and CHDR voxelize into an R32UI texture of mip 0.
    for (int i = 0; i < grids; ++i) radiance[i] = make_3d(GL_RGBA16F, packed, g.levels);
    memory["radiance"] = bytes_3d(packed, g.levels, 8);
    if (grids > 1) memory["radiance_bounce"] = (grids - 1) * bytes_3d(packed, g.levels, 8);
    if (s.emittance_mode != EmittanceMode::Hdr) {
      packed_emittance = make_3d(GL_R32UI, packed, 1);
      memory[s.emittance_mode == EmittanceMode::Ldr ? "emittance_ldr" : "emittance_chdr"] = bytes_3d(packed, 1, 4);
    } else {
      size_t bytes = static_cast<size_t>(packed.x) * packed.y * packed.z * VCT_HDR_WORDS * 4;
      hdr_sums = make_buffer(bytes, nullptr);
      memory["emittance_hdr_sums"] = bytes;
    }
    if (n.normals) {
      direct = make_3d(GL_RGBA16F, packed, 1);
      memory["direct"] = bytes_3d(packed, 1, 8);
      normal = make_3d(GL_RGBA8, packed, 1);
      normal_view = make_view(normal, GL_R32UI);
      memory["normal"] = bytes_3d(packed, 1, 4);
      albedo = make_3d(GL_RGBA8, packed, 1);
      albedo_view = make_view(albedo, GL_R32UI);
      memory["albedo"] = bytes_3d(packed, 1, 4);
    }
    GLint64 max_block = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
    const size_t blocks = static_cast<size_t>((packed.x + 3) / 4) * ((packed.y + 3) / 4) * ((packed.z + 3) / 4);
    // (past the largest storage block the bounce pass runs over every face)
    if (n.bounce && blocks * 8 <= static_cast<size_t>(std::max<GLint64>(max_block, 0))) {
      occupied = make_buffer(blocks * 8, nullptr);
      occupied_bytes = blocks * 8;
      const GLuint args[4] = {0, 1, 1, 0};
      occupied_args = make_buffer(sizeof(args), args, GL_DYNAMIC_STORAGE_BIT);
      memory["occupied_blocks"] = blocks * 8;
    }
    if (n.relight) {
      surface = make_3d(GL_RGBA8, packed, 1);
      surface_view = make_view(surface, GL_R32UI);
      memory["surface"] = bytes_3d(packed, 1, 4);
      material = make_3d(GL_R32UI, packed, 1);
      memory["material"] = bytes_3d(packed, 1, 4);
    }
  }
  if (n.any) {
    coverage = make_3d(GL_R32UI, packed, 1);
    memory["coverage"] = bytes_3d(packed, 1, 4);
  }
  if (n.opacity) {
    opacity = make_3d(GL_R16F, packed, g.levels);
    // Sample it as (0, 0, 0, opacity), like the radiance grid's alpha.
    const GLint swizzle[4] = {GL_ZERO, GL_ZERO, GL_ZERO, GL_RED};
    glTextureParameteriv(opacity.get(), GL_TEXTURE_SWIZZLE_RGBA, swizzle);
    memory["opacity"] = bytes_3d(packed, g.levels, 2);
  }
  check_gl("voxel grid allocation");  // GL_OUT_OF_MEMORY surfaces here
  needs = n;
  emittance = s.emittance_mode;
  grid_count = grids;
  ++generation;
  return true;
}

void VoxelGrids::release() {
  for (auto& t : radiance) t.reset();
  packed_emittance.reset();
  hdr_sums.reset();
  coverage.reset();
  opacity.reset();
  direct.reset();
  normal.reset();
  normal_view.reset();
  albedo.reset();
  albedo_view.reset();
  surface.reset();
  surface_view.reset();
  material.reset();
  occupied.reset();
  occupied_args.reset();
  occupied_bytes = 0;
  empty_faces_zero.fill(false);
  memory.clear();
  needs = VoxelNeeds{};
  grid_count = 0;
  ++generation;
}

std::string allocate_with_fallback(VoxelGrids& grids, VoxelGridLayout g, const glm::vec3& lo,
                                   const glm::vec3& hi, int max_texture_size, const Settings& s,
                                   const VoxelNeeds& n) {
  std::string warning;
  for (;;) {
    try {
      grids.allocate(g, s, n);
      return warning;
    } catch (const std::runtime_error& e) {
      grids.release();
      while (glGetError() != GL_NO_ERROR) {
      }
      int longest = std::max(g.dims.x, std::max(g.dims.y, g.dims.z));
      if (longest <= 16 || std::string(e.what()).find("OUT_OF_MEMORY") == std::string::npos) throw;
      glm::vec3 content_lo = g.content_lo, content_hi = g.content_hi;
      g = fit_voxel_grid(lo, hi, longest / 2, max_texture_size, nullptr);
      set_content(g, content_lo, content_hi);
      if (!warning.empty()) warning += "; ";
      warning += "out of GPU memory for the voxel grid: using " + std::to_string(longest / 2);
    }
  }
}

GlSampler make_voxel_trace_sampler() {
  GlSampler s = make_sampler();
  glSamplerParameteri(s.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
  glSamplerParameteri(s.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glSamplerParameteri(s.get(), w, GL_CLAMP_TO_EDGE);
  return s;
}

VoxelUniformBuffer::VoxelUniformBuffer() : ubo_(make_buffer(sizeof(interop::VoxelUniforms), nullptr)) {}

void VoxelUniformBuffer::set(const Settings& s, const VoxelGrids& grids, bool hw_conservative) {
  const VoxelGridLayout& g = grids.layout;
  interop::VoxelUniforms u{};
  u.dims = glm::ivec4(g.dims, g.levels);
  u.origin_voxel = glm::vec4(g.origin, g.voxel_size);
  glm::vec3 e = g.extent();
  float longest = std::max(e.x, std::max(e.y, e.z));
  u.extent = glm::vec4(e, 1.0f / longest);
  int flags = VCT_GI_ON;
  if (s.indirect_diffuse) flags |= VCT_GI_DIFFUSE;
  if (s.indirect_specular) flags |= VCT_GI_SPECULAR;
  if (s.ambient_occlusion) flags |= VCT_GI_AO;
  // (the near field is computed, near_field.comp, only where a pass reads it: the diffuse gather or AO)
  if (s.near_field_occlusion && (s.indirect_diffuse || s.ambient_occlusion || s.debug_view == DebugView::AmbientOcclusion ||
                                 s.debug_view == DebugView::IndirectDiffuse))
    flags |= VCT_GI_NEAR;
  if (grids.needs.radiance) flags |= VCT_GI_RADIANCE;
  if (grids.needs.normals) flags |= VCT_GI_NORMALS;
  if (grids.needs.relight) flags |= VCT_GI_RELIGHT;
  RasterMode raster = s.raster_mode;
  if (raster == RasterMode::Hardware && !hw_conservative) raster = RasterMode::Software;
  u.modes = glm::ivec4(static_cast<int>(s.emittance_mode), static_cast<int>(raster), flags, s.diffuse_cones);
  u.trace = glm::vec4(s.step_scale, s.opacity_threshold, s.mip_bias, s.max_distance * longest);
  u.trace2 = glm::vec4(s.specular_aperture_max, s.ao_distance_scale * longest, kHdrScale,
                       static_cast<float>(s.voxel_debug_mip));
  u.pass = glm::ivec4(0, 6, 0, 0);
  // (an axis thinner than a voxel, a flat scene's, spans one voxel around its middle)
  glm::vec3 dims(g.dims);
  glm::vec3 clo = glm::clamp((g.content_lo - g.origin) / g.voxel_size, glm::vec3(0.0f), dims);
  glm::vec3 chi = glm::clamp((g.content_hi - g.origin) / g.voxel_size, clo, dims);
  for (int a = 0; a < 3; ++a)
    if (chi[a] - clo[a] < 1.0f) {
      float mid = 0.5f * (clo[a] + chi[a]);
      clo[a] = std::clamp(mid - 0.5f, 0.0f, std::max(dims[a] - 1.0f, 0.0f));
      chi[a] = std::min(clo[a] + 1.0f, dims[a]);
    }
  u.content_lo = glm::vec4(clo, 0.0f);
  u.content_hi = glm::vec4(chi, 0.0f);
  u_ = u;
  upload();
  bind();
}

void VoxelUniformBuffer::set_pass(int value) {
  u_.pass.x = value;
  upload();
}

void VoxelUniformBuffer::set_debug_mip(int mip) {
  u_.trace2.w = static_cast<float>(mip);
  upload();
}

void VoxelUniformBuffer::upload() { glNamedBufferSubData(ubo_.get(), 0, sizeof(u_), &u_); }

void VoxelUniformBuffer::bind() const { glBindBufferBase(GL_UNIFORM_BUFFER, VCT_UBO_VOXEL, ubo_.get()); }

}  // namespace vct
