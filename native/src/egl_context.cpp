#include "egl_context.h"

#include <epoxy/egl.h>

#include <cstdlib>
#include <sstream>
#include <vector>

namespace vct {
namespace {

const char* egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error";
  }
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  std::string s = std::string(" ") + list + " ";
  return s.find(std::string(" ") + name + " ") != std::string::npos;
}

// Initialises `display` and creates a 4.5 core context on it; returns "" or why it failed.
std::string try_display(EGLDisplay display, EGLContext* out_context) {
  if (display == EGL_NO_DISPLAY) return "no display";
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor))
    return std::string("eglInitialize: ") + egl_error_name(eglGetError());
  if (!eglBindAPI(EGL_OPENGL_API)) {
    eglTerminate(display);
    return std::string("eglBindAPI(OpenGL): ") + egl_error_name(eglGetError());
  }
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  bool have_config = eglChooseConfig(display, config_attribs, &config, 1, &n) && n > 0;
  const char* exts = eglQueryString(display, EGL_EXTENSIONS);
  if (!have_config && !has_extension(exts, "EGL_KHR_no_config_context")) {
    eglTerminate(display);
    return "no OpenGL-capable EGL config";
  }
  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext ctx =
      eglCreateContext(display, have_config ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) {
    std::string why = std::string("no OpenGL 4.5 core context: ") + egl_error_name(eglGetError());
    eglTerminate(display);
    return why;
  }
  if (!has_extension(exts, "EGL_KHR_surfaceless_context")) {
    eglDestroyContext(display, ctx);
    eglTerminate(display);
    return "EGL_KHR_surfaceless_context missing";
  }
  *out_context = ctx;
  return "";
}

}  // namespace

std::unique_ptr<EglContext> EglContext::create() {
  std::ostringstream tried;
  const char* selector = std::getenv("VCT_EGL_DEVICE");
  std::string sel = selector ? selector : "";
  // A device index is digits only: atoi would read "abc" as 0 and "-1" as "every device", and
  // silently render on a device the user did not ask for.
  if (!sel.empty() && sel != "surfaceless" &&
      (sel.size() > 6 || sel.find_first_not_of("0123456789") != std::string::npos)) {
    throw ContextError("VCT_EGL_DEVICE='" + sel +
                       "' is not valid: use an EGL device index (0, 1, ...) or 'surfaceless', "
                       "or unset it to try every device");
  }
  const char* client_exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client_exts) {
    throw ContextError(
        "VCT could not create an OpenGL 4.5 context: EGL has no client extensions (no EGL "
        "implementation found; install libegl1 and libegl-mesa0 or an NVIDIA driver).");
  }
  // Entry points of EXT extensions must come from eglGetProcAddress.
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));

  auto finish = [](EGLDisplay display, EGLContext ctx, std::string desc) {
    std::unique_ptr<EglContext> c(new EglContext());
    c->display_ = display;
    c->context_ = ctx;
    c->description_ = std::move(desc);
    return c;
  };

  if (sel != "surfaceless" && get_platform_display && query_devices &&
      has_extension(client_exts, "EGL_EXT_platform_device")) {
    EGLint count = 0;
    query_devices(0, nullptr, &count);
    std::vector<EGLDeviceEXT> devices(count > 0 ? count : 0);
    if (count > 0) query_devices(count, devices.data(), &count);
    int only = -1;
    if (!sel.empty()) only = std::atoi(sel.c_str());
    for (int i = 0; i < count; ++i) {
      if (only >= 0 && i != only) continue;
      const char* dev_exts =
          query_device_string ? query_device_string(devices[i], EGL_EXTENSIONS) : nullptr;
      std::string name = "EGL device " + std::to_string(i);
      if (query_device_string && has_extension(dev_exts, "EGL_EXT_device_drm")) {
        const char* node = query_device_string(devices[i], EGL_DRM_DEVICE_FILE_EXT);
        if (node) name += std::string(" (") + node + ")";
      } else if (has_extension(dev_exts, "EGL_MESA_device_software")) {
        name += " (Mesa software)";
      }
      EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
      EGLContext ctx = EGL_NO_CONTEXT;
      std::string why = try_display(d, &ctx);
      if (why.empty()) return finish(d, ctx, name);
      tried << "\n  " << name << ": " << why;
    }
    if (only >= 0 && only >= count)
      tried << "\n  VCT_EGL_DEVICE=" << only << ": only " << count << " EGL devices exist";
    if (count == 0) tried << "\n  EGL_EXT_platform_device: no devices enumerated";
  } else if (sel != "surfaceless") {
    tried << "\n  EGL_EXT_platform_device / EGL_EXT_device_enumeration: not available";
  }
  bool device_only = !sel.empty() && sel != "surfaceless";
  if (!device_only) {
    if (get_platform_display && has_extension(client_exts, "EGL_MESA_platform_surfaceless")) {
      EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      EGLContext ctx = EGL_NO_CONTEXT;
      std::string why = try_display(d, &ctx);
      if (why.empty()) return finish(d, ctx, "EGL_MESA_platform_surfaceless");
      tried << "\n  EGL_MESA_platform_surfaceless: " << why;
    } else {
      tried << "\n  EGL_MESA_platform_surfaceless: not available";
    }
  }
  throw ContextError("VCT could not create a headless OpenGL 4.5 core context. Tried:" + tried.str() +
                     "\nOn a machine without a GPU install Mesa (libegl-mesa0, libgl1-mesa-dri); "
                     "VCT_EGL_DEVICE=<index>|surfaceless selects a device.");
}

void EglContext::make_current() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throw ContextError(std::string("eglMakeCurrent failed: ") + egl_error_name(eglGetError()));
}

void EglContext::release_current() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

EglContext::~EglContext() {
  if (context_) {
    release_current();
    eglDestroyContext(display_, context_);
  }
  // The display is not terminated: EGL displays are shared per process and Blender or another
  // renderer in this process may use the same one.
}

}  // namespace vct
