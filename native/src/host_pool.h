// Host memory for read-back images, kept for reuse: a fresh 33 MB vector (1920x1080 RGBA32F) costs
// thousands of page faults and their zeroing on the first write, more than the copy into it. The
// renderer takes a vector of the size it needs; whoever is done with an image (the numpy array's
// capsule, vct_bench) gives it back. Any thread.
#pragma once
#include <cstddef>
#include <mutex>
#include <vector>

namespace vct {

template <class T>
class HostPool {
 public:
  static HostPool& instance() {
    static HostPool* pool = new HostPool;  // never destroyed: arrays may outlive static destructors
    return *pool;
  }
  // A vector of `count` elements, contents undefined (a returned one of that size, else new).
  std::vector<T> take(size_t count) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (size_t i = 0; i < free_.size(); ++i)
        if (free_[i].size() == count) {
          std::vector<T> v = std::move(free_[i]);
          free_.erase(free_.begin() + static_cast<long>(i));
          return v;
        }
    }
    return std::vector<T>(count);
  }
  // Keeps the latest vectors within kKeepBytes in all (a 4K still's 132 MB is not kept; two
  // 1080p viewport frames are).
  void give(std::vector<T>&& v) {
    if (v.empty() || v.size() * sizeof(T) > kKeepBytes) return;
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(v));
    size_t bytes = 0;
    for (const auto& f : free_) bytes += f.size() * sizeof(T);
    while (bytes > kKeepBytes) {
      bytes -= free_.front().size() * sizeof(T);
      free_.erase(free_.begin());
    }
  }

 private:
  static constexpr size_t kKeepBytes = size_t{80} << 20;
  std::mutex mutex_;
  std::vector<std::vector<T>> free_;
};

}  // namespace vct
