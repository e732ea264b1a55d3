// OpenMP's thread count is state of the calling thread: set it for one call, then give the
// caller's back.
#pragma once

#include <omp.h>

namespace cubist {

class ThreadScope {
public:
  explicit ThreadScope(int threads) : previous_(omp_get_max_threads()), active_(threads > 0) {
    if (active_) omp_set_num_threads(threads);
  }
  ~ThreadScope() {
    if (active_) omp_set_num_threads(previous_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

private:
  int previous_;
  bool active_;
};

}  // namespace cubist
