#include "voxel_inspect.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vct {

VoxelDebugPass::VoxelDebugPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "voxel_debug.vert"},
                                      {GL_GEOMETRY_SHADER, "voxel_debug.geom"},
                                      {GL_FRAGMENT_SHADER, "voxel_debug.frag"}})) {
  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  empty_vao_.reset(vao);
}

void VoxelDebugPass::execute(VoxelGi& voxels, const Settings& s) {
  int attribute = s.debug_view == DebugView::VoxelOpacity ? 0 : (s.debug_view == DebugView::VoxelEmittance ? 1 : 2);
  const VoxelGridLayout& g = voxels.layout();
  int mip = std::clamp(s.voxel_debug_mip, 0, g.levels - 1);
  glm::ivec3 d = glm::max(g.dims >> mip, glm::ivec3(1));
  voxels.uniforms().set_debug_mip(mip);
  voxels.uniforms().bind();
  glUseProgram(program_.get());
  glUniform1i(0, attribute);
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, voxels.traced());
  glBindSampler(VCT_TEX_VOXEL_RADIANCE, 0);
  glBindTextureUnit(VCT_TEX_VOXEL_NORMAL, voxels.grids().normal.get());
  glBindVertexArray(empty_vao_.get());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDrawArrays(GL_POINTS, 0, d.x * d.y * d.z);
  check_gl("voxel visualization");
}

glm::ivec3 VoxelProbes::read_back(const VoxelGi& voxels, const std::string& what, int mip,
                                  std::vector<float>& out) const {
  const VoxelGrids& grids = voxels.grids();
  GLuint tex = what == "opacity" ? grids.opacity.get() : (what == "direct" ? grids.direct.get() : voxels.traced());
  if (what == "radiance" && !voxels.needs().radiance) tex = 0;
  if (!tex) throw std::invalid_argument("read_voxels: no '" + what + "' grid with these settings");
  const VoxelGridLayout& g = voxels.layout();
  if (mip < 0 || mip >= g.levels) throw std::invalid_argument("read_voxels: mip out of range");
  glm::ivec3 d = glm::max(g.dims >> mip, glm::ivec3(1));
  out.resize(static_cast<size_t>(6 * d.x) * d.y * d.z * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glGetTextureImage(tex, mip, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(out.size() * sizeof(float)), out.data());
  if (what == "opacity")  // R16F reads back as (r, 0, 0, 1): put the opacity in alpha
    for (size_t i = 0; i < out.size(); i += 4) {
      out[i + 3] = out[i];
      out[i] = 0.0f;
    }
  // extinction form (interop.h) -> coverage: premultiplied rgb, opacity
  for (size_t i = 0; i < out.size(); i += 4) {
    float a = out[i + 3];
    float alpha = a > 0.0f ? 1.0f - std::exp(-static_cast<float>(VCT_SIGMA_MAX) * a) : 0.0f;
    float k = a > 0.0f ? alpha / a : 0.0f;
    out[i] *= k;
    out[i + 1] *= k;
    out[i + 2] *= k;
    out[i + 3] = alpha;
  }
  check_gl("voxel read back");
  return d;
}

std::vector<glm::vec4> VoxelProbes::trace(const VoxelGi& voxels, const std::vector<glm::vec4>& origins,
                                          const std::vector<glm::vec4>& dirs, float max_dist, bool gather) const {
  if (!voxels.traced()) throw std::invalid_argument("trace_cones: no voxel grid with these settings");
  std::vector<glm::vec4> data;
  for (size_t i = 0; i < origins.size(); ++i) {
    data.push_back(origins[i]);
    data.push_back(dirs[i]);
    data.push_back(glm::vec4(0.0f));
  }
  GlBuffer buf = make_buffer(data.size() * sizeof(glm::vec4), data.data());
  glUseProgram(programs_.get("voxel_probe.comp", ""));
  voxels.bind_for_tracing();
  glBindTextureUnit(VCT_TEX_VOXEL_RADIANCE, voxels.traced());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_PROBES, buf.get());
  glUniform1i(0, static_cast<int>(origins.size()));
  glUniform1f(1, max_dist);
  glUniform1i(2, gather ? 1 : 0);
  const glm::vec3& sky = voxels.world_color();
  glUniform3f(3, sky.x, sky.y, sky.z);
  glDispatchCompute(static_cast<GLuint>((origins.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(buf.get(), 0, static_cast<GLsizeiptr>(data.size() * sizeof(glm::vec4)), data.data());
  std::vector<glm::vec4> out;
  for (size_t i = 0; i < origins.size(); ++i) out.push_back(data[3 * i + 2]);
  check_gl("cone probes");
  return out;
}

}  // namespace vct
