// Fixed-size 3x3 singular value decomposition in the manner of McAdams et al. 2011 ("Computing
// the SVD of 3x3 matrices with minimal branching and elementary floating point operations"):
// Jacobi eigenanalysis of A^T A gives V, the columns of A V are sorted by length, and Givens QR
// of A V gives U and the singular values. No heap, bounded trip counts, selects instead of
// branches, and one step function per step of the paper, to be written again in the same order
// in GLSL for the Vulkan path. T is double (one matrix) or Lanes (several side by side).
//
// Where we differ from the paper, and why:
// - The Jacobi rotations act on the columns of M = A V directly (one-sided, Hestenes): each
//   rotation reads the 2x2 block of M^T M = V^T A^T A V from M's columns, which is the same
//   rotation the paper computes, without forming A^T A (whose rounding squares A's condition).
// - The exact Jacobi angle rather than the paper's approximate one, so few sweeps reach double
//   precision; and sweeps stop once every column pair is orthogonal to `jacobi_tolerance`.
// - V can start from a guess. The local step passes the V of the previous, nearby S, and then one
//   or two sweeps suffice instead of four.
#pragma once

#include "util/fixed_matrix.h"

namespace cubist::svd3 {

inline constexpr int max_jacobi_sweeps = 6;
inline constexpr double jacobi_tolerance = 1e-14;

template <class T>
[[gnu::always_inline]] inline T column_dot(const Mat3<T>& M, int p, int q) {
  return M.e[0][p] * M.e[0][q] + M.e[1][p] * M.e[1][q] + M.e[2][p] * M.e[2][q];
}

// Rotates columns p and q of M (and of V) so that they become orthogonal: the Jacobi rotation of
// the symmetric 2x2 block [a c; c b] of M^T M. Where they already are orthogonal to the
// tolerance the rotation is the identity. The returned mask is false where the pair was already
// orthogonal to sqrt(tolerance): Jacobi converges quadratically, so after this rotation it is
// orthogonal to the tolerance.
template <class T>
[[gnu::always_inline]] inline MaskOf<T> jacobi_rotate(Mat3<T>& M, Mat3<T>& V, int p, int q) {
  const T a = column_dot(M, p, p), b = column_dot(M, q, q), c = column_dot(M, p, q);
  const auto rotate = c * c > (jacobi_tolerance * jacobi_tolerance) * a * b;
  const auto far = c * c > jacobi_tolerance * a * b;
  // The smaller root t = tan(theta) = sign(h) g / k with k = |h| + sqrt(h^2 + g^2), so
  // |theta| <= pi/4; then cos = k / sqrt(k^2 + g^2), and k^2 + g^2 = 2 k sqrt(h^2 + g^2):
  // one division on the dependency chain.
  const T one = constant<T>(1.0);
  const T h = b - a, g = 2.0 * c;
  const T root = sqrt(h * h + g * g);
  const T k = abs(h) + root;
  const T w = 1.0 / sqrt(select(rotate, 2.0 * k * root, one));
  const T cos = select(rotate, k * w, one);
  const T sin = select(rotate, copysign(one, h) * g * w, constant<T>(0.0));
  for (int r = 0; r < 3; ++r) {
    const T mp = M.e[r][p], mq = M.e[r][q];
    M.e[r][p] = cos * mp - sin * mq;
    M.e[r][q] = sin * mp + cos * mq;
    const T vp = V.e[r][p], vq = V.e[r][q];
    V.e[r][p] = cos * vp - sin * vq;
    V.e[r][q] = sin * vp + cos * vq;
  }
  return far;
}

// Cyclic sweeps over the pairs (0,1), (0,2), (1,2) until a sweep found every pair nearly
// orthogonal (in every lane), which leaves them orthogonal to the tolerance. On return the
// columns of M = A V are orthogonal and V is still a rotation.
template <class T>
[[gnu::always_inline]] inline void orthogonalise_columns(Mat3<T>& M, Mat3<T>& V) {
  for (int sweep = 0; sweep < max_jacobi_sweeps; ++sweep) {
    const auto r01 = jacobi_rotate(M, V, 0, 1);
    const auto r02 = jacobi_rotate(M, V, 0, 2);
    const auto r12 = jacobi_rotate(M, V, 1, 2);
    if (!any(mask_or(mask_or(r01, r02), r12))) break;
  }
}

// Swaps columns i and j of M and V where column j of M is longer, negating one of them so V
// stays a rotation.
template <class T>
[[gnu::always_inline]] inline void sort_pair(Mat3<T>& M, Mat3<T>& V, int i, int j) {
  const auto swap = column_dot(M, j, j) > column_dot(M, i, i);
  for (int r = 0; r < 3; ++r) {
    const T mi = M.e[r][i], mj = M.e[r][j], vi = V.e[r][i], vj = V.e[r][j];
    M.e[r][i] = select(swap, mj, mi);
    M.e[r][j] = select(swap, -mi, mj);
    V.e[r][i] = select(swap, vj, vi);
    V.e[r][j] = select(swap, -vi, vj);
  }
}

// Orders the columns of M by decreasing length, so the singular values come out sorted.
template <class T>
[[gnu::always_inline]] inline void sort_singular_values(Mat3<T>& M, Mat3<T>& V) {
  sort_pair(M, V, 0, 1);
  sort_pair(M, V, 0, 2);
  sort_pair(M, V, 1, 2);
}

// One Givens rotation of rows p and q of M that zeroes M(q, col); U <- U G^T keeps U M fixed.
template <class T>
[[gnu::always_inline]] inline void givens_zero(Mat3<T>& M, Mat3<T>& U, int p, int q, int col) {
  const T one = constant<T>(1.0);
  const T a = M.e[p][col], b = M.e[q][col];
  const T r = sqrt(a * a + b * b);  // no overflow: svd() scales A to unit size
  const auto nonzero = r > constant<T>(0.0);
  const T inverse = 1.0 / select(nonzero, r, one);
  const T c = select(nonzero, a * inverse, one), s = select(nonzero, b * inverse, constant<T>(0.0));
  for (int k = 0; k < 3; ++k) {
    const T mp = M.e[p][k], mq = M.e[q][k];
    M.e[p][k] = c * mp + s * mq;
    M.e[q][k] = -s * mp + c * mq;
    const T up = U.e[k][p], uq = U.e[k][q];
    U.e[k][p] = c * up + s * uq;
    U.e[k][q] = -s * up + c * uq;
  }
}

// QR of M by Givens rotations: on return M is upper triangular (diagonal, for the orthogonal
// columns of A V) with M(0,0), M(1,1) >= 0, and U a rotation with U M equal to the input.
template <class T>
[[gnu::always_inline]] inline Mat3<T> qr_givens(Mat3<T>& M) {
  Mat3<T> U = identity3<T>();
  givens_zero(M, U, 0, 1, 0);
  givens_zero(M, U, 0, 2, 0);
  givens_zero(M, U, 1, 2, 1);
  return U;
}

// A = U diag(sigma) V^T with U and V rotations (det +1) and sigma(0) >= sigma(1) >= |sigma(2)|.
// sigma(2) < 0 exactly when det A < 0: this signed form is what a rotation fit wants (see
// closest_rotation). On entry V is a rotation close to the expected V (warm start) or the
// identity; on return it is the V of A. For A = 0: U = I, sigma = 0, V unchanged.
template <class T>
[[gnu::always_inline]] inline Mat3<T> svd(const Mat3<T>& A, Mat3<T>& V, Vec3<T>& sigma) {
  // Scaling to unit largest entry keeps squared column norms far from underflow and overflow
  // (it matters in float); it changes neither U nor V.
  T scale = abs(A.e[0][0]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) scale = max(scale, abs(A.e[r][c]));
  const T inverse = 1.0 / select(scale > constant<T>(0.0), scale, constant<T>(1.0));
  Mat3<T> M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      M.e[r][c] = (A.e[r][0] * inverse) * V.e[0][c] + (A.e[r][1] * inverse) * V.e[1][c] +
                  (A.e[r][2] * inverse) * V.e[2][c];
  orthogonalise_columns(M, V);
  sort_singular_values(M, V);
  const Mat3<T> U = qr_givens(M);
  sigma = {{M.e[0][0] * scale, M.e[1][1] * scale, M.e[2][2] * scale}};
  return U;
}

// The rotation R maximising tr(R S), R = V U^T for S = U Sigma V^T. With the signed
// decomposition above U and V are already rotations, which is the same as negating the column of
// U that belongs to the smallest singular value when det(V U^T) < 0 in an unsigned SVD.
// `V` is the warm start of svd() and receives the new V.
template <class T>
[[gnu::always_inline]] inline Mat3<T> closest_rotation(const Mat3<T>& S, Mat3<T>& V) {
  Vec3<T> sigma;
  const Mat3<T> U = svd(S, V, sigma);
  Mat3<T> R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      R.e[r][c] = V.e[r][0] * U.e[c][0] + V.e[r][1] * U.e[c][1] + V.e[r][2] * U.e[c][2];
  return R;
}

// Eigen-facing forms for one matrix.
struct Decomposition {
  Eigen::Matrix3d U, V;
  Eigen::Vector3d sigma;
};

inline Decomposition svd(const Eigen::Matrix3d& A,
                         const Eigen::Matrix3d& V_guess = Eigen::Matrix3d::Identity()) {
  Mat3<double> V = from_eigen(V_guess);
  Vec3<double> sigma;
  const Mat3<double> U = svd(from_eigen(A), V, sigma);
  return {to_eigen(U), to_eigen(V), to_eigen(sigma)};
}

inline Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& S, Eigen::Matrix3d& V) {
  Mat3<double> basis = from_eigen(V);
  const Eigen::Matrix3d R = to_eigen(closest_rotation(from_eigen(S), basis));
  V = to_eigen(basis);
  return R;
}

inline Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& S) {
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  return closest_rotation(S, V);
}

}  // namespace cubist::svd3
