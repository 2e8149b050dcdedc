#include "shader_library.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace vct {

ShaderLibrary::ShaderLibrary() {
  const char* dir = std::getenv("VCT_SHADER_DIR");
  if (dir && *dir) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      std::ifstream f(entry.path());
      std::stringstream ss;
      ss << f.rdbuf();
      sources_[entry.path().filename().string()] = ss.str();
    }
  } else {
    for (const auto& s : embedded_shaders()) sources_[s.name] = s.source;
  }
}

ShaderLibrary::ShaderLibrary(std::map<std::string, std::string> sources)
    : sources_(std::move(sources)) {}

const std::string& ShaderLibrary::source(const std::string& name) const {
  auto it = sources_.find(name);
  if (it == sources_.end()) throw ShaderError("shader file not found: " + name);
  return it->second;
}

ExpandedSource ShaderLibrary::expand(const std::string& name) const {
  ExpandedSource out;
  std::vector<std::string> stack, included;
  expand_into(name, out, stack, included);
  return out;
}

void ShaderLibrary::expand_into(const std::string& name, ExpandedSource& out,
                                std::vector<std::string>& stack,
                                std::vector<std::string>& included) const {
  if (std::find(stack.begin(), stack.end(), name) != stack.end())
    throw ShaderError("shader include cycle through " + name);
  if (std::find(included.begin(), included.end(), name) != included.end()) return;
  included.push_back(name);
  stack.push_back(name);
  const std::string& src = source(name);
  const std::string file_index = std::to_string(out.files.size());
  out.files.push_back(name);
  // The root file starts with #version, which must stay first; #line follows it.
  if (file_index != "0") out.text += "#line 1 " + file_index + "\n";
  static const std::regex include_re(R"(^\s*#\s*include\s*"([^"]+)\"\s*$)");
  std::istringstream in(src);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::smatch m;
    bool is_include = std::regex_match(line, m, include_re);
    if (is_include) expand_into(m[1].str(), out, stack, included);
    else out.text += line + "\n";
    if (is_include || (line_no == 1 && line.rfind("#version", 0) == 0))
      out.text += "#line " + std::to_string(line_no + 1) + " " + file_index + "\n";
  }
  stack.pop_back();
}

std::string ShaderLibrary::map_log(const std::string& log, const std::vector<std::string>& files) {
  // Mesa: "0:12(3): error: ..."; NVIDIA: "0(12) : error C0000: ...".
  static const std::regex mesa_re(R"((\d+):(\d+)\((\d+)\))");
  static const std::regex nv_re(R"((\d+)\((\d+)\) :)");
  std::string result;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    auto file_of = [&](const std::string& idx) {
      size_t i = std::stoul(idx);
      return i < files.size() ? files[i] : "source " + idx;
    };
    if (std::regex_search(line, m, mesa_re) && m.position(0) == 0) {
      line = file_of(m[1]) + ":" + m[2].str() + ":" + m[3].str() + ":" + m.suffix().str();
    } else if (std::regex_search(line, m, nv_re) && m.position(0) == 0) {
      line = file_of(m[1]) + ":" + m[2].str() + ":" + m.suffix().str();
    }
    result += line + "\n";
  }
  return result;
}

unsigned ShaderLibrary::build_program(
    const std::vector<std::pair<unsigned, std::string>>& stages, const std::string& defines) const {
  GLuint program = glCreateProgram();
  std::vector<GLuint> shaders;
  auto cleanup = [&] {
    for (GLuint s : shaders) glDeleteShader(s);
  };
  for (const auto& [stage, file] : stages) {
    ExpandedSource src = expand(file);
    if (!defines.empty()) {
      size_t eol = src.text.find('\n');  // after "#version ..."
      src.text.insert(eol + 1, defines);  // the #line that follows keeps line numbers right
    }
    GLuint sh = glCreateShader(stage);
    shaders.push_back(sh);
    const char* text = src.text.c_str();
    glShaderSource(sh, 1, &text, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      GLint len = 0;
      glGetShaderiv(sh, GL_INFO_LOG_LENGTH, &len);
      std::string log(std::max(len, 1), '\0');
      glGetShaderInfoLog(sh, len, nullptr, log.data());
      cleanup();
      glDeleteProgram(program);
      throw ShaderError("shader " + file + " failed to compile:\n" + map_log(log.c_str(), src.files));
    }
    glAttachShader(program, sh);
  }
  glLinkProgram(program);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  cleanup();
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::max(len, 1), '\0');
    glGetProgramInfoLog(program, len, nullptr, log.data());
    glDeleteProgram(program);
    std::string names;
    for (const auto& s : stages) names += s.second + " ";
    throw ShaderError("shader program (" + names + ") failed to link:\n" + log.c_str());
  }
  return program;
}

}  // namespace vct
