// Per-pass GPU timings from GL_TIMESTAMP query pairs (GL_TIME_ELAPSED is unreliable on Mesa
// llvmpipe), kept as the median of the last 32 readings (spec 5.3.1).
#pragma once
#include <epoxy/gl.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace vct {

class GpuTimers {
 public:
  ~GpuTimers();
  void begin(const std::string& pass);
  void end(const std::string& pass);
  // Waits for this frame's queries and folds them into the history.
  void resolve();
  // Median of the last 32 readings per pass, in milliseconds.
  std::map<std::string, double> median_ms() const;
  // Passes that ran in the latest frame, in milliseconds.
  std::map<std::string, double> last_ms() const;

 private:
  struct Pass {
    GLuint queries[2] = {0, 0};
    bool pending = false;
    std::array<double, 32> history{};
    int count = 0;
    int next = 0;
    double last = 0.0;
    bool in_last_frame = false;  // measured by the latest resolve()
  };
  std::map<std::string, Pass> passes_;
};

}  // namespace vct
