// Profiler HUD (spec U2, U6): Dear ImGui draws a text panel into the output image before read-back.
// ImGui only builds vertex lists; this pass renders them with its own small GL program
// (shaders/hud.*), so no ImGui backend (and no second GL loader) is involved.
#pragma once
#include <string>
#include <vector>

#include "gl_resources.h"

struct ImGuiContext;

namespace vct {

class ShaderLibrary;

class HudPass {
 public:
  explicit HudPass(const ShaderLibrary& shaders);
  ~HudPass();
  HudPass(const HudPass&) = delete;
  HudPass& operator=(const HudPass&) = delete;

  // Draws `lines` (one text line each; a line starting with '#' is a heading) into `fbo`'s
  // colour attachment of `width` x `height`, top left. Leaves blend and scissor disabled.
  void execute(GLuint fbo, int width, int height, const std::vector<std::string>& lines);
  static bool available();

 private:
  ImGuiContext* context_ = nullptr;
  GlProgram program_;
  GlTexture font_;
  GlVertexArray vao_;
  GlBuffer vbo_, ibo_;
  size_t vbo_bytes_ = 0, ibo_bytes_ = 0;
  bool warmed_up_ = false;
};

}  // namespace vct
