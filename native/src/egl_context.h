// The renderer's own headless OpenGL 4.5 core context through EGL, independent of whatever
// context (Blender's GLX one) the calling thread has.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>

namespace vct {

struct ContextError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class EglContext {
 public:
  // Tries, in order: the EGL device selected by VCT_EGL_DEVICE (an index) or every enumerated EGL
  // device (EGL_EXT_device_enumeration + EGL_EXT_platform_device), then EGL_MESA_platform_surfaceless
  // (VCT_EGL_DEVICE=surfaceless tries only that). Throws ContextError naming everything tried.
  static std::unique_ptr<EglContext> create();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void make_current();       // on the calling thread
  void release_current();
  const std::string& description() const { return description_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string description_;
};

}  // namespace vct
