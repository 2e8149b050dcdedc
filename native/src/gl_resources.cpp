#include "gl_resources.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace vct {

void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_sampler(GLuint id) { glDeleteSamplers(1, &id); }
void delete_program(GLuint id) { glDeleteProgram(id); }

GlTexture make_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return GlTexture(id);
}

GlBuffer make_buffer(std::size_t bytes, const void* data, GLbitfield flags) {
  // At least 16 bytes (GL refuses empty buffers, and std140/std430 blocks want a vec4), but
  // never more than `bytes` read from `data`: a one-triangle index buffer is 12 bytes.
  GLuint id = 0;
  glCreateBuffers(1, &id);
  const std::size_t size = std::max<std::size_t>(bytes, 16);
  glNamedBufferStorage(id, static_cast<GLsizeiptr>(size), size == bytes ? data : nullptr,
                       flags | GL_DYNAMIC_STORAGE_BIT);
  if (size != bytes && bytes > 0 && data != nullptr)
    glNamedBufferSubData(id, 0, static_cast<GLsizeiptr>(bytes), data);
  return GlBuffer(id);
}

GlFramebuffer make_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return GlFramebuffer(id);
}

GlSampler make_sampler() {
  GLuint id = 0;
  glCreateSamplers(1, &id);
  return GlSampler(id);
}

void upload_buffer(GlBuffer& buf, std::size_t& capacity, const void* data, std::size_t bytes) {
  if (!buf || capacity < bytes) {
    buf = make_buffer(bytes, data);
    capacity = std::max<std::size_t>(bytes, 16);
    return;
  }
  if (bytes > 0) glNamedBufferSubData(buf.get(), 0, static_cast<GLsizeiptr>(bytes), data);
}

bool software_rasterizer() {
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  std::string name = r ? r : "";
  return name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos;
}

void check_gl(const char* what) {
  GLenum err = glGetError();
  if (err == GL_NO_ERROR) return;
  while (glGetError() != GL_NO_ERROR) {
  }
  std::string name = err == GL_OUT_OF_MEMORY       ? "GL_OUT_OF_MEMORY"
                     : err == GL_INVALID_VALUE     ? "GL_INVALID_VALUE"
                     : err == GL_INVALID_OPERATION ? "GL_INVALID_OPERATION"
                     : err == GL_INVALID_ENUM      ? "GL_INVALID_ENUM"
                                                   : "GL error " + std::to_string(err);
  throw std::runtime_error(std::string("OpenGL error during ") + what + ": " + name);
}

}  // namespace vct
