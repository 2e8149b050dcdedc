// RAII owners of GL objects. Each lives on the render thread (where the context is current) and is
// destroyed there; moving transfers ownership.
#pragma once
#include <epoxy/gl.h>

#include <cstddef>
#include <utility>

namespace vct {

template <void (*Delete)(GLuint)>
class GlHandle {
 public:
  GlHandle() = default;
  explicit GlHandle(GLuint id) : id_(id) {}
  ~GlHandle() { reset(); }
  GlHandle(GlHandle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  GlHandle& operator=(GlHandle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  GlHandle(const GlHandle&) = delete;
  GlHandle& operator=(const GlHandle&) = delete;
  void reset(GLuint id = 0) {
    if (id_) Delete(id_);
    id_ = id;
  }
  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  GLuint id_ = 0;
};

void delete_texture(GLuint id);
void delete_buffer(GLuint id);
void delete_framebuffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_sampler(GLuint id);
void delete_program(GLuint id);

using GlTexture = GlHandle<delete_texture>;
using GlBuffer = GlHandle<delete_buffer>;
using GlFramebuffer = GlHandle<delete_framebuffer>;
using GlVertexArray = GlHandle<delete_vertex_array>;
using GlSampler = GlHandle<delete_sampler>;
using GlProgram = GlHandle<delete_program>;

GlTexture make_texture(GLenum target);
GlBuffer make_buffer(std::size_t bytes, const void* data, GLbitfield flags = 0);
GlFramebuffer make_framebuffer();
GlSampler make_sampler();

// Uploads `bytes` into buf, growing (re-creating) it only when it is too small.
void upload_buffer(GlBuffer& buf, std::size_t& capacity, const void* data, std::size_t bytes);

// Throws std::runtime_error naming `what` if the GL reported an error (GL_OUT_OF_MEMORY included).
void check_gl(const char* what);

// Whether the current context is Mesa's software rasteriser (llvmpipe, softpipe): its "GPU"
// memory is the machine's and its memsets beat compute passes.
bool software_rasterizer();

}  // namespace vct
