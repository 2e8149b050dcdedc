#include "compute_programs.h"

#include <epoxy/gl.h>

namespace vct {

GLuint ComputePrograms::get(const std::string& file, const std::string& defines) {
  std::string key = file + "|" + defines;
  auto it = programs_.find(key);
  if (it == programs_.end())
    it = programs_.emplace(key, GlProgram(shaders_.build_program({{GL_COMPUTE_SHADER, file}}, defines))).first;
  return it->second.get();
}

}  // namespace vct
