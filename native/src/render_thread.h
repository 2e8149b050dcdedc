// A thread the module owns, with the EGL context current on it for its whole life. Every GL call
// runs here: in interactive Blender the UI thread has Blender's GLX context current, and glvnd
// refuses eglMakeCurrent on a thread that already uses another window-system API.
#pragma once
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "egl_context.h"

namespace vct {

class RenderThread {
 public:
  // Starts the thread and creates the context on it; rethrows ContextError on failure.
  RenderThread();
  ~RenderThread();
  RenderThread(const RenderThread&) = delete;
  RenderThread& operator=(const RenderThread&) = delete;

  // Runs f on the render thread and waits for its result; exceptions propagate to the caller.
  template <class F>
  auto run(F&& f) -> decltype(f()) {
    using R = decltype(f());
    auto task = std::make_shared<std::packaged_task<R()>>(std::forward<F>(f));
    std::future<R> result = task->get_future();
    post([task] { (*task)(); });
    return result.get();
  }

  // Queues f on the render thread and returns at once; the future holds its result or exception.
  template <class F>
  auto submit(F&& f) -> std::future<decltype(f())> {
    using R = decltype(f());
    auto task = std::make_shared<std::packaged_task<R()>>(std::forward<F>(f));
    std::future<R> result = task->get_future();
    post([task] { (*task)(); });
    return result;
  }

  const std::string& context_description() const { return description_; }

 private:
  void post(std::function<void()> job);
  void loop(std::promise<void> started);

  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::unique_ptr<EglContext> context_;
  std::string description_;
};

}  // namespace vct
