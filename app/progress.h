// The one-line progress display of `cubist stylize` on a terminal.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cubist/stylizer.h"

namespace cubist::cli {

// A one-line display on a terminal, rewritten at most ten times a second.
class Progress {
  using Clock = std::chrono::steady_clock;

public:
  Progress(bool enabled, const StylizeOptions& options) : enabled_(enabled), options_(options) {}

  void show(const IterationRecord& r, double elapsed_s) {
    if (!enabled_) return;
    if (r.reldV > 0.0) log_reldV_.push_back(std::log(r.reldV));
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    std::printf("\r  iteration %5d  reldV %.3g  energy %.6g  %.1f s  %s   ", r.iteration, r.reldV, r.energy,
                elapsed_s, remaining(r, elapsed_s).c_str());
    std::fflush(stdout);
    shown_ = true;
  }

  void clear() {
    if (shown_) std::printf("\r%*s\r", 90, "");
    std::fflush(stdout);
  }

private:
  // reldV falls about geometrically: extrapolate the last 20 iterations' trend to the
  // tolerance, and bound by the iteration cap and the time budget.
  std::string remaining(const IterationRecord& r, double elapsed_s) const {
    const double per_iteration = elapsed_s / r.iteration;
    double iterations = options_.max_iterations - r.iteration;
    const size_t k = log_reldV_.size();
    if (k < 20) return "estimating time left";
    {
      const double slope = (log_reldV_[k - 1] - log_reldV_[k - 20]) / 19.0;
      if (slope < 0.0)
        iterations = std::min(iterations, (std::log(options_.tolerance) - log_reldV_[k - 1]) / slope);
    }
    double seconds = std::max(0.0, iterations) * per_iteration;
    if (options_.time_budget_s > 0.0) seconds = std::min(seconds, options_.time_budget_s - elapsed_s);
    char text[48];
    std::snprintf(text, sizeof text, "about %.1f s left", std::max(0.0, seconds));
    return text;
  }

  bool enabled_;
  bool shown_ = false;
  StylizeOptions options_;
  std::vector<double> log_reldV_;
  Clock::time_point last_{};
};

}  // namespace cubist::cli
