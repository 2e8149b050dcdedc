// GLSL sources (embedded at build time, or read from VCT_SHADER_DIR), #include resolution, and
// compilation whose errors name the shader file and line.
#pragma once
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vct {

struct EmbeddedShader {
  const char* name;
  const char* source;
};
const std::vector<EmbeddedShader>& embedded_shaders();

struct ShaderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ExpandedSource {
  std::string text;                 // with #line directives
  std::vector<std::string> files;   // index = GLSL source-string number used in #line
};

class ShaderLibrary {
 public:
  ShaderLibrary();  // embedded sources, or the files of $VCT_SHADER_DIR when set
  explicit ShaderLibrary(std::map<std::string, std::string> sources);

  // Resolves #include "file" recursively (each file once), inserting #line so that compiler
  // messages map back to files.
  ExpandedSource expand(const std::string& name) const;
  // Rewrites a driver log ("0:12(3): error ..." or "0(12) : error ...") into "file.glsl:12: ...".
  static std::string map_log(const std::string& log, const std::vector<std::string>& files);

  // Compiles and links a program from stage files (GL context required); throws ShaderError.
  // `defines` (e.g. "#define VCT_MIP_RGBA8\n") goes right after each stage's #version line.
  unsigned build_program(const std::vector<std::pair<unsigned, std::string>>& stages,
                         const std::string& defines = "") const;

 private:
  const std::string& source(const std::string& name) const;
  void expand_into(const std::string& name, ExpandedSource& out, std::vector<std::string>& stack,
                   std::vector<std::string>& included) const;
  std::map<std::string, std::string> sources_;
};

}  // namespace vct
