// `cubist preview --timing FILE`: when each control change was sent, solved and shown, and each
// frame drawn, as JSON lines {"t": seconds, "event": ..., "controls": n, "iteration": i}, for
// measuring the preview's interactivity (tools/preview_bench.py). Every thread records into it.
#pragma once

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace cubist::cli {

class PreviewTimeline {
public:
  // sent: controls n left the window; solved: an iteration on controls n was published; shown
  // (or "shown coarse"): positions of controls n became the window's; frame: the window's loop
  // went round; drawn (or "drawn coarse"): it drew; converged: the solver stopped on controls
  // n; script: the script's event of line `iteration` was done.
  void record(const char* event, long controls, int iteration = 0);
  // Throws InputError when the file cannot be written.
  void write(const std::string& path) const;

private:
  struct Entry {
    double t;
    const char* event;
    long controls;
    int iteration;
  };
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

}  // namespace cubist::cli
