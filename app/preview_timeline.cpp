#include "preview_timeline.h"

#include <cstdio>

#include "io/atomic_file.h"

namespace cubist::cli {

void PreviewTimeline::record(const char* event, long controls, int iteration) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::lock_guard lock(mutex_);
  entries_.push_back({t, event, controls, iteration});
}

void PreviewTimeline::write(const std::string& path) const {
  std::string text;
  {
    std::lock_guard lock(mutex_);
    for (const Entry& e : entries_) {
      char line[160];
      std::snprintf(line, sizeof line, "{\"t\": %.6f, \"event\": \"%s\", \"controls\": %ld, \"iteration\": %d}\n", e.t,
                    e.event, e.controls, e.iteration);
      text.append(line);
    }
  }
  write_file_atomically(path, text);
}

}  // namespace cubist::cli
