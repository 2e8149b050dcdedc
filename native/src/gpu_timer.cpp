#include "gpu_timer.h"

#include <algorithm>

namespace vct {

GpuTimers::~GpuTimers() {
  for (auto& [name, p] : passes_)
    if (p.queries[0]) glDeleteQueries(2, p.queries);
}

void GpuTimers::begin(const std::string& pass) {
  Pass& p = passes_[pass];
  if (!p.queries[0]) glGenQueries(2, p.queries);
  glQueryCounter(p.queries[0], GL_TIMESTAMP);
}

void GpuTimers::end(const std::string& pass) {
  Pass& p = passes_[pass];
  glQueryCounter(p.queries[1], GL_TIMESTAMP);
  p.pending = true;
}

void GpuTimers::resolve() {
  for (auto& [name, p] : passes_) {
    p.in_last_frame = p.pending;
    if (!p.pending) continue;
    GLuint64 t0 = 0, t1 = 0;
    glGetQueryObjectui64v(p.queries[0], GL_QUERY_RESULT, &t0);
    glGetQueryObjectui64v(p.queries[1], GL_QUERY_RESULT, &t1);
    p.pending = false;
    double ms = t1 >= t0 ? static_cast<double>(t1 - t0) * 1e-6 : 0.0;
    p.last = ms;
    p.history[p.next] = ms;
    p.next = (p.next + 1) % static_cast<int>(p.history.size());
    p.count = std::min(p.count + 1, static_cast<int>(p.history.size()));
  }
}

std::map<std::string, double> GpuTimers::median_ms() const {
  std::map<std::string, double> out;
  for (const auto& [name, p] : passes_) {
    if (p.count == 0) continue;
    std::vector<double> v(p.history.begin(), p.history.begin() + p.count);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out[name] = v[v.size() / 2];
  }
  return out;
}

std::map<std::string, double> GpuTimers::last_ms() const {
  std::map<std::string, double> out;
  for (const auto& [name, p] : passes_)
    if (p.in_last_frame) out[name] = p.last;
  return out;
}

}  // namespace vct
