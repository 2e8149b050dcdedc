// Compute programs by file and defines, built on first use and kept: the variants of a pass
// (emittance mode, shadow filter, render passes, vct_bench's sample counting) share one cache.
#pragma once
#include <map>
#include <string>

#include "gl_resources.h"
#include "shader_library.h"

namespace vct {

class ComputePrograms {
 public:
  explicit ComputePrograms(const ShaderLibrary& shaders) : shaders_(shaders) {}
  // The program of `file` (a compute shader) with `defines` after its #version line.
  GLuint get(const std::string& file, const std::string& defines);

 private:
  const ShaderLibrary& shaders_;
  std::map<std::string, GlProgram> programs_;  // by "file|defines"
};

}  // namespace vct
