// A few doubles processed side by side, for kernels that run the same branch-free code on several
// independent problems at once (the local step fits the rotations of 2, 4 or 8 vertices per call).
// The per-vertex rotation fit is a chain of square roots and divisions, each waiting on the last;
// chains side by side in one SIMD register cost about what one does. Written with GCC/Clang
// vector extensions. Measured on the project's x86-64 machines (one thread, rockerArm, ns per
// vertex and local step): 377 for one lane, 275 for two (SSE2), 400 for four on SSE2 (4-wide 3x3
// matrices do not fit its 16 registers), 168 for four with AVX2. Eight with AVX-512 (32
// registers), on 2026-12-24's AMD EPYC (whose 512-bit units are 256 bits wide, run twice): a
// local step of 643k vertices on one thread took 181-185 ms against 224-226 with four at 2.2
// ADMM iterations a vertex, 125-127 against 140-145 at 1.0.
//
// The same kernels also run with plain `double`: the overloads below make `select`, `any`,
// `sqrt`, ... mean the obvious thing on scalars, so one source serves both.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace cubist {

using Lanes2 = double __attribute__((vector_size(2 * sizeof(double))));
using Lanes4 = double __attribute__((vector_size(4 * sizeof(double))));
using Lanes8 = double __attribute__((vector_size(8 * sizeof(double))));
// What a comparison of lanes gives: 64-bit integer lanes, `long` under GCC and `long long` under
// clang, so named by the comparison itself.
using LaneMask2 = decltype(Lanes2{} < Lanes2{});
using LaneMask4 = decltype(Lanes4{} < Lanes4{});
using LaneMask8 = decltype(Lanes8{} < Lanes8{});

template <class T>
inline constexpr bool is_lanes = std::is_same_v<T, Lanes2> || std::is_same_v<T, Lanes4> || std::is_same_v<T, Lanes8>;
template <class T>
inline constexpr bool is_lane_mask =
    std::is_same_v<T, LaneMask2> || std::is_same_v<T, LaneMask4> || std::is_same_v<T, LaneMask8>;
template <class T>
inline constexpr int width_of = static_cast<int>(sizeof(T) / sizeof(double));

// Scalars.
[[gnu::always_inline]] inline double select(bool mask, double a, double b) { return mask ? a : b; }
[[gnu::always_inline]] inline bool any(bool mask) { return mask; }
[[gnu::always_inline]] inline double broadcast(double x, double) { return x; }
using std::abs;
using std::copysign;
using std::sqrt;
[[gnu::always_inline]] inline double max(double a, double b) { return a > b ? a : b; }
[[gnu::always_inline]] inline double min(double a, double b) { return a < b ? a : b; }

// Lanes: comparisons give masks of all ones or zeros, `?:` selects per lane.
template <class M, class T>
requires is_lane_mask<M> && is_lanes<T>
[[gnu::always_inline]] inline T select(M mask, T a, T b) { return mask ? a : b; }

template <class M>
requires is_lane_mask<M>
[[gnu::always_inline]] inline bool any(M mask) {
  bool result = false;
  for (int k = 0; k < width_of<M>; ++k) result |= mask[k] != 0;
  return result;
}

template <class T>
requires is_lanes<T>
[[gnu::always_inline]] inline T broadcast(double x, T) { return T{} + x; }

template <class T>
requires is_lanes<T>
[[gnu::always_inline]] inline T sqrt(T x) {
  for (int k = 0; k < width_of<T>; ++k) x[k] = std::sqrt(x[k]);
  return x;
}

template <class T>
requires is_lanes<T>
[[gnu::always_inline]] inline T abs(T x) {
  for (int k = 0; k < width_of<T>; ++k) x[k] = std::abs(x[k]);
  return x;
}

template <class T>
requires is_lanes<T>
[[gnu::always_inline]] inline T copysign(T magnitude, T sign) {
  for (int k = 0; k < width_of<T>; ++k) magnitude[k] = std::copysign(magnitude[k], sign[k]);
  return magnitude;
}

template <class T>
requires is_lanes<T>
[[gnu::always_inline]] inline T max(T a, T b) { return a > b ? a : b; }

template <class T>
requires is_lanes<T>
[[gnu::always_inline]] inline T min(T a, T b) { return a < b ? a : b; }

}  // namespace cubist
