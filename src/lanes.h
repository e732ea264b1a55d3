// A few doubles processed side by side, for kernels that run the same branch-free code on several
// independent problems at once (the local step does two vertices per call). The per-vertex
// rotation fit is a chain of square roots and divisions, each waiting on the last; two chains in
// one SSE2 register cost about what one does. Written with GCC/Clang vector extensions. Measured
// on the project's x86-64 machines (one thread, rockerArm, ns per vertex and local step): 377 for
// one lane, 275 for two, 400 for four (4-wide 3x3 matrices do not fit SSE2's 16 registers).
//
// The same kernels also run with plain `double`: the overloads below make `select`, `any`,
// `sqrt`, ... mean the obvious thing on scalars, so one source serves both.
#pragma once

#include <cmath>
#include <cstdint>

namespace cubist {

inline constexpr int lane_count = 2;
using Lanes = double __attribute__((vector_size(lane_count * sizeof(double))));
using LaneMask = std::int64_t __attribute__((vector_size(lane_count * sizeof(double))));

// Scalars.
[[gnu::always_inline]] inline double select(bool mask, double a, double b) { return mask ? a : b; }
[[gnu::always_inline]] inline bool any(bool mask) { return mask; }
[[gnu::always_inline]] inline double broadcast(double x, double) { return x; }

// Lanes: comparisons give masks of all ones or zeros, `?:` selects per lane.
[[gnu::always_inline]] inline Lanes select(LaneMask mask, Lanes a, Lanes b) { return mask ? a : b; }
[[gnu::always_inline]] inline bool any(LaneMask mask) {
  bool result = false;
  for (int k = 0; k < lane_count; ++k) result |= mask[k] != 0;
  return result;
}
[[gnu::always_inline]] inline Lanes broadcast(double x, Lanes) { return Lanes{} + x; }
[[gnu::always_inline]] inline Lanes sqrt(Lanes x) {
  for (int k = 0; k < lane_count; ++k) x[k] = std::sqrt(x[k]);
  return x;
}
[[gnu::always_inline]] inline Lanes abs(Lanes x) {
  for (int k = 0; k < lane_count; ++k) x[k] = std::abs(x[k]);
  return x;
}
[[gnu::always_inline]] inline Lanes copysign(Lanes magnitude, Lanes sign) {
  for (int k = 0; k < lane_count; ++k) magnitude[k] = std::copysign(magnitude[k], sign[k]);
  return magnitude;
}
[[gnu::always_inline]] inline Lanes max(Lanes a, Lanes b) { return a > b ? a : b; }

// Scalar spellings of the same, so a kernel can call them unqualified for either type.
using std::abs;
using std::copysign;
using std::sqrt;
[[gnu::always_inline]] inline double max(double a, double b) { return a > b ? a : b; }

}  // namespace cubist
