#include "hud_pass.h"

#include <cstdio>

#include "shader_library.h"

#ifdef VCT_HAVE_IMGUI
#include <imgui.h>
#endif

namespace vct {

#ifdef VCT_HAVE_IMGUI

bool HudPass::available() { return true; }

HudPass::HudPass(const ShaderLibrary& shaders)
    : program_(shaders.build_program({{GL_VERTEX_SHADER, "hud.vert"},
                                      {GL_FRAGMENT_SHADER, "hud.frag"}})) {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  context_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(context_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // never writes imgui.ini into the working directory
  io.LogFilename = nullptr;
  io.BackendRendererName = "vct_hud";
  io.BackendFlags |= ImGuiBackendFlags_RendererHasVtxOffset;
  ImGui::StyleColorsDark();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  font_ = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(font_.get(), 1, GL_RGBA8, w, h);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(font_.get(), 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
  glTextureParameteri(font_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(font_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(font_.get())));

  GLuint vao = 0;
  glCreateVertexArrays(1, &vao);
  vao_.reset(vao);
  const GLuint v = vao_.get();
  glEnableVertexArrayAttrib(v, 0);
  glEnableVertexArrayAttrib(v, 1);
  glEnableVertexArrayAttrib(v, 2);
  glVertexArrayAttribFormat(v, 0, 2, GL_FLOAT, GL_FALSE, offsetof(ImDrawVert, pos));
  glVertexArrayAttribFormat(v, 1, 2, GL_FLOAT, GL_FALSE, offsetof(ImDrawVert, uv));
  glVertexArrayAttribFormat(v, 2, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(ImDrawVert, col));
  for (int a = 0; a < 3; ++a) glVertexArrayAttribBinding(v, a, 0);
  ImGui::SetCurrentContext(previous);
  check_gl("HUD setup");
}

HudPass::~HudPass() {
  if (context_) ImGui::DestroyContext(context_);
}

void HudPass::execute(GLuint fbo, int width, int height, const std::vector<std::string>& lines) {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(context_);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DeltaTime = 1.0f / 30.0f;
  auto build = [&] {
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(8.0f, 8.0f));
    ImGui::SetNextWindowBgAlpha(0.75f);
    const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                   ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoSavedSettings |
                                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;
    ImGui::Begin("VCT profiler", nullptr, flags);
    for (const std::string& line : lines) {
      if (!line.empty() && line[0] == '#') {
        ImGui::Separator();
        ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.2f, 1.0f), "%s", line.c_str() + 1);
      } else {
        ImGui::TextUnformatted(line.c_str());
      }
    }
    ImGui::End();
    ImGui::Render();
  };
  // An auto-sized ImGui window is measured in its first frame and shown from the second.
  if (!warmed_up_) build();
  warmed_up_ = true;
  build();
  const ImDrawData* data = ImGui::GetDrawData();

  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, width, height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glEnable(GL_SCISSOR_TEST);
  glUseProgram(program_.get());
  glProgramUniform2f(program_.get(), 0, io.DisplaySize.x, io.DisplaySize.y);
  glBindVertexArray(vao_.get());
  const GLenum index_type = sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
  for (int n = 0; n < data->CmdListsCount; ++n) {
    const ImDrawList* list = data->CmdLists[n];
    upload_buffer(vbo_, vbo_bytes_, list->VtxBuffer.Data,
                  static_cast<size_t>(list->VtxBuffer.Size) * sizeof(ImDrawVert));
    upload_buffer(ibo_, ibo_bytes_, list->IdxBuffer.Data,
                  static_cast<size_t>(list->IdxBuffer.Size) * sizeof(ImDrawIdx));
    glVertexArrayVertexBuffer(vao_.get(), 0, vbo_.get(), 0, sizeof(ImDrawVert));
    glVertexArrayElementBuffer(vao_.get(), ibo_.get());
    for (const ImDrawCmd& cmd : list->CmdBuffer) {
      if (cmd.UserCallback) continue;  // the HUD installs none
      const ImVec4 c = cmd.ClipRect;
      if (c.z <= c.x || c.w <= c.y) continue;
      // Scissor in GL's bottom-up pixels; ImGui's clip rectangle is top-down.
      glScissor(static_cast<GLint>(c.x), static_cast<GLint>(height - c.w),
                static_cast<GLsizei>(c.z - c.x), static_cast<GLsizei>(c.w - c.y));
      glBindTextureUnit(0, static_cast<GLuint>(reinterpret_cast<intptr_t>(cmd.GetTexID())));
      glDrawElementsBaseVertex(GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount), index_type,
                               reinterpret_cast<void*>(cmd.IdxOffset * sizeof(ImDrawIdx)),
                               static_cast<GLint>(cmd.VtxOffset));
    }
  }
  glBindVertexArray(0);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  ImGui::SetCurrentContext(previous);
  check_gl("HUD");
}

#else  // built without Dear ImGui: the HUD draws nothing

bool HudPass::available() { return false; }
HudPass::HudPass(const ShaderLibrary&) {}
HudPass::~HudPass() = default;
void HudPass::execute(GLuint, int, int, const std::vector<std::string>&) {}

#endif

}  // namespace vct
