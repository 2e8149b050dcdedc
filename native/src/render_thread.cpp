#include "render_thread.h"

#include <epoxy/gl.h>

namespace vct {

RenderThread::RenderThread() {
  std::promise<void> started;
  std::future<void> ready = started.get_future();
  thread_ = std::thread([this, p = std::move(started)]() mutable { loop(std::move(p)); });
  try {
    ready.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

RenderThread::~RenderThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RenderThread::post(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  cv_.notify_one();
}

void RenderThread::loop(std::promise<void> started) {
  try {
    context_ = EglContext::create();
    context_->make_current();
    description_ = context_->description();
    if (epoxy_gl_version() < 45 || !epoxy_is_desktop_gl()) {
      std::string got = reinterpret_cast<const char*>(glGetString(GL_VERSION));
      context_.reset();
      throw ContextError("VCT needs OpenGL 4.5 core; the context made on " + description_ +
                         " reports " + got);
    }
    started.set_value();
  } catch (...) {
    started.set_exception(std::current_exception());
    return;
  }
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (jobs_.empty()) break;  // stop requested and nothing left
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    job();
  }
  context_.reset();  // GL objects were released by their owners' jobs before stop
}

}  // namespace vct
