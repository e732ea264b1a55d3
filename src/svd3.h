// Fixed-size 3x3 singular value decomposition in the manner of McAdams et al. 2011 ("Computing
// the SVD of 3x3 matrices with minimal branching and elementary floating point operations"):
// Jacobi eigenanalysis of A^T A gives V, the columns of A V are sorted by length, and Givens QR
// of A V gives U and the singular values. No heap, a bounded trip count, and step functions
// meant to be written again, in the same order, in GLSL for the Vulkan path.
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

#include <cmath>
#include <utility>

#include <Eigen/Core>

namespace cubist::svd3 {

inline constexpr int max_jacobi_sweeps = 6;
inline constexpr double jacobi_tolerance = 1e-14;

// Rotates columns p and q of M (and of V) so that they become orthogonal: the Jacobi rotation of
// the symmetric 2x2 block [a c; c b] of M^T M. Returns false, rotating nothing, when they already
// are orthogonal to the tolerance.
inline bool jacobi_rotate(Eigen::Matrix3d& M, Eigen::Matrix3d& V, int p, int q) {
  const double a = M.col(p).squaredNorm(), b = M.col(q).squaredNorm();
  const double c = M.col(p).dot(M.col(q));
  if (!(c * c > jacobi_tolerance * jacobi_tolerance * a * b)) return false;
  // The smaller root t = tan(theta) = sign(h) g / k with k = |h| + sqrt(h^2 + g^2), so
  // |theta| <= pi/4; then cos = k / sqrt(k^2 + g^2), and k^2 + g^2 = 2 k sqrt(h^2 + g^2).
  // One division on the dependency chain instead of two.
  const double h = b - a, g = 2.0 * c;
  const double root = std::sqrt(h * h + g * g);
  const double k = std::abs(h) + root;
  const double w = 1.0 / std::sqrt(2.0 * k * root);
  const double cos = k * w, sin = std::copysign(1.0, h) * g * w;
  for (int r = 0; r < 3; ++r) {
    const double mp = M(r, p), mq = M(r, q);
    M(r, p) = cos * mp - sin * mq;
    M(r, q) = sin * mp + cos * mq;
    const double vp = V(r, p), vq = V(r, q);
    V(r, p) = cos * vp - sin * vq;
    V(r, q) = sin * vp + cos * vq;
  }
  return true;
}

// Cyclic sweeps over the pairs (0,1), (0,2), (1,2) until a sweep rotates nothing. On return the
// columns of M = A V are orthogonal and V is still a rotation.
inline void orthogonalise_columns(Eigen::Matrix3d& M, Eigen::Matrix3d& V) {
  for (int sweep = 0; sweep < max_jacobi_sweeps; ++sweep) {
    bool rotated = jacobi_rotate(M, V, 0, 1);
    rotated = jacobi_rotate(M, V, 0, 2) || rotated;
    rotated = jacobi_rotate(M, V, 1, 2) || rotated;
    if (!rotated) break;
  }
}

// Swaps columns i and j of M and V if column j of M is longer, negating one of them so V stays
// a rotation.
inline void sort_pair(Eigen::Matrix3d& M, Eigen::Matrix3d& V, int i, int j) {
  if (M.col(j).squaredNorm() <= M.col(i).squaredNorm()) return;
  for (int r = 0; r < 3; ++r) {
    std::swap(M(r, i), M(r, j));
    std::swap(V(r, i), V(r, j));
    M(r, j) = -M(r, j);
    V(r, j) = -V(r, j);
  }
}

// Orders the columns of M by decreasing length, so the singular values come out sorted.
inline void sort_singular_values(Eigen::Matrix3d& M, Eigen::Matrix3d& V) {
  sort_pair(M, V, 0, 1);
  sort_pair(M, V, 0, 2);
  sort_pair(M, V, 1, 2);
}

// One Givens rotation of rows p and q of M that zeroes M(q, col); U <- U G^T keeps U M fixed.
inline void givens_zero(Eigen::Matrix3d& M, Eigen::Matrix3d& U, int p, int q, int col) {
  const double a = M(p, col), b = M(q, col);
  const double r = std::sqrt(a * a + b * b);  // no overflow: svd() scales A to unit size
  if (r == 0.0) return;
  const double c = a / r, s = b / r;
  for (int k = 0; k < 3; ++k) {
    const double mp = M(p, k), mq = M(q, k);
    M(p, k) = c * mp + s * mq;
    M(q, k) = -s * mp + c * mq;
    const double up = U(k, p), uq = U(k, q);
    U(k, p) = c * up + s * uq;
    U(k, q) = -s * up + c * uq;
  }
}

// QR of M by Givens rotations: on return M is upper triangular (diagonal, for the orthogonal
// columns of A V) with M(0,0), M(1,1) >= 0, and U a rotation with U M equal to the input.
inline Eigen::Matrix3d qr_givens(Eigen::Matrix3d& M) {
  Eigen::Matrix3d U = Eigen::Matrix3d::Identity();
  givens_zero(M, U, 0, 1, 0);
  givens_zero(M, U, 0, 2, 0);
  givens_zero(M, U, 1, 2, 1);
  return U;
}

// A = U diag(sigma) V^T with U and V rotations (det +1) and sigma(0) >= sigma(1) >= |sigma(2)|.
// sigma(2) < 0 exactly when det A < 0: this signed form is what a rotation fit wants (see
// closest_rotation).
struct Decomposition {
  Eigen::Matrix3d U, V;
  Eigen::Vector3d sigma;
};

// `V_guess` is a rotation close to the expected V (warm start), or the identity.
inline Decomposition svd(const Eigen::Matrix3d& A,
                         const Eigen::Matrix3d& V_guess = Eigen::Matrix3d::Identity()) {
  // Scaling to unit largest entry keeps squared column norms far from underflow and overflow
  // (it matters in float); it changes neither U nor V.
  const double scale = A.cwiseAbs().maxCoeff();
  if (!(scale > 0.0))
    return {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  Eigen::Matrix3d V = V_guess;
  Eigen::Matrix3d M = (A / scale) * V;
  orthogonalise_columns(M, V);
  sort_singular_values(M, V);
  const Eigen::Matrix3d U = qr_givens(M);
  return {U, V, Eigen::Vector3d(M(0, 0), M(1, 1), M(2, 2)) * scale};
}

// The rotation R maximising tr(R S), R = V U^T for S = U Sigma V^T. With the signed
// decomposition above U and V are already rotations, which is the same as negating the column of
// U that belongs to the smallest singular value when det(V U^T) < 0 in an unsigned SVD.
// `V` is the warm start of svd() and receives the new V.
inline Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& S, Eigen::Matrix3d& V) {
  const Decomposition d = svd(S, V);
  V = d.V;
  return d.V * d.U.transpose();
}

inline Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& S) {
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  return closest_rotation(S, V);
}

}  // namespace cubist::svd3
