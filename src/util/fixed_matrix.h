// 3-vectors and 3x3 matrices over a scalar that is either `double` or `Lanes` (lanes.h), for the
// branch-free kernels that run on one vertex or on several side by side. Deliberately minimal:
// the kernels spell out their arithmetic, as their GLSL twins will.
#pragma once

#include <Eigen/Core>

#include "util/lanes.h"

namespace cubist {

template <class T>
struct Vec3 {
  T e[3];
};

template <class T>
struct Mat3 {
  T e[3][3];  // e[row][column]
};

// The mask type of comparisons on T: bool for double, LaneMask for Lanes.
template <class T>
using MaskOf = decltype(T{} < T{});

[[gnu::always_inline]] inline bool mask_and(bool a, bool b) { return a && b; }
[[gnu::always_inline]] inline bool mask_or(bool a, bool b) { return a || b; }
[[gnu::always_inline]] inline bool mask_not(bool a) { return !a; }
template <class M>
requires is_lane_mask<M>
[[gnu::always_inline]] inline M mask_and(M a, M b) { return a & b; }
template <class M>
requires is_lane_mask<M>
[[gnu::always_inline]] inline M mask_or(M a, M b) { return a | b; }
template <class M>
requires is_lane_mask<M>
[[gnu::always_inline]] inline M mask_not(M a) { return ~a; }

template <class T>
[[gnu::always_inline]] inline T constant(double x) {
  return broadcast(x, T{});
}

template <class T>
[[gnu::always_inline]] inline Mat3<T> identity3() {
  Mat3<T> I;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) I.e[r][c] = constant<T>(r == c ? 1.0 : 0.0);
  return I;
}

template <class M, class T>
[[gnu::always_inline]] inline Vec3<T> select(M mask, const Vec3<T>& a, const Vec3<T>& b) {
  Vec3<T> out;
  for (int i = 0; i < 3; ++i) out.e[i] = select(mask, a.e[i], b.e[i]);
  return out;
}

template <class M, class T>
[[gnu::always_inline]] inline Mat3<T> select(M mask, const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.e[r][c] = select(mask, a.e[r][c], b.e[r][c]);
  return out;
}

template <class T>
[[gnu::always_inline]] inline Vec3<T> operator*(const Mat3<T>& A, const Vec3<T>& x) {
  Vec3<T> y;
  for (int r = 0; r < 3; ++r) y.e[r] = A.e[r][0] * x.e[0] + A.e[r][1] * x.e[1] + A.e[r][2] * x.e[2];
  return y;
}

template <class T>
[[gnu::always_inline]] inline Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) {
  return {{a.e[0] + b.e[0], a.e[1] + b.e[1], a.e[2] + b.e[2]}};
}

template <class T>
[[gnu::always_inline]] inline Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) {
  return {{a.e[0] - b.e[0], a.e[1] - b.e[1], a.e[2] - b.e[2]}};
}

template <class T>
[[gnu::always_inline]] inline T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.e[0] * b.e[0] + a.e[1] * b.e[1] + a.e[2] * b.e[2];
}

template <class T>
[[gnu::always_inline]] inline T norm(const Vec3<T>& a) {
  return sqrt(dot(a, a));
}

// Conversions for the scalar case, where callers hold Eigen types.
inline Mat3<double> from_eigen(const Eigen::Matrix3d& A) {
  Mat3<double> M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M.e[r][c] = A(r, c);
  return M;
}

inline Eigen::Matrix3d to_eigen(const Mat3<double>& M) {
  Eigen::Matrix3d A;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) A(r, c) = M.e[r][c];
  return A;
}

inline Vec3<double> from_eigen(const Eigen::Vector3d& x) { return {{x(0), x(1), x(2)}}; }
inline Eigen::Vector3d to_eigen(const Vec3<double>& x) { return {x.e[0], x.e[1], x.e[2]}; }

}  // namespace cubist
