// Fixed-size 3x3 singular value decomposition, after McAdams et al. 2011 ("Computing the SVD of
// 3x3 matrices with minimal branching and elementary floating point operations"): Jacobi
// eigenanalysis of A^T A gives V, the columns of A V are sorted by length, and Givens QR of A V
// gives U and the singular values. Fixed trip counts and no heap: the same step functions, in the
// same order, are meant to be written again in GLSL for the Vulkan path.
//
// Unlike the paper we use the exact Jacobi angle (a few more square roots) rather than its
// approximate one, so that the fixed sweep count also reaches double precision, and accumulate V
// as a matrix rather than a quaternion.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Core>

namespace cubist::svd3 {

// Cyclic Jacobi sweeps over the pairs (0,1), (0,2), (1,2). Exact rotations converge
// quadratically; four sweeps take random matrices to rounding level in double (see test_svd).
inline constexpr int jacobi_sweeps = 4;

// One Jacobi rotation J in the (p, q) plane with (J^T B J)(p, q) = 0; B <- J^T B J, V <- V J.
inline void jacobi_conjugate(Eigen::Matrix3d& B, Eigen::Matrix3d& V, int p, int q) {
  const double bpq = B(p, q);
  if (bpq == 0.0) return;
  const double tau = (B(q, q) - B(p, p)) / (2.0 * bpq);
  const double t = (tau >= 0.0 ? 1.0 : -1.0) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
  const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
  for (int r = 0; r < 3; ++r) {  // B <- B J (columns p, q)
    const double bp = B(r, p), bq = B(r, q);
    B(r, p) = c * bp - s * bq;
    B(r, q) = s * bp + c * bq;
  }
  for (int col = 0; col < 3; ++col) {  // B <- J^T B (rows p, q)
    const double bp = B(p, col), bq = B(q, col);
    B(p, col) = c * bp - s * bq;
    B(q, col) = s * bp + c * bq;
  }
  B(p, q) = B(q, p) = 0.0;  // exact by construction; drop the rounding residue
  for (int r = 0; r < 3; ++r) {  // V <- V J
    const double vp = V(r, p), vq = V(r, q);
    V(r, p) = c * vp - s * vq;
    V(r, q) = s * vp + c * vq;
  }
}

// V (a rotation) whose columns are the eigenvectors of the symmetric B.
inline Eigen::Matrix3d symmetric_eigenvectors(Eigen::Matrix3d B) {
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  for (int sweep = 0; sweep < jacobi_sweeps; ++sweep) {
    jacobi_conjugate(B, V, 0, 1);
    jacobi_conjugate(B, V, 0, 2);
    jacobi_conjugate(B, V, 1, 2);
  }
  return V;
}

// Swaps columns i and j of AV and V if column j of AV is longer, negating one of them so V stays
// a rotation.
inline void sort_pair(Eigen::Matrix3d& AV, Eigen::Matrix3d& V, int i, int j) {
  if (AV.col(j).squaredNorm() <= AV.col(i).squaredNorm()) return;
  for (int r = 0; r < 3; ++r) {
    std::swap(AV(r, i), AV(r, j));
    std::swap(V(r, i), V(r, j));
    AV(r, j) = -AV(r, j);
    V(r, j) = -V(r, j);
  }
}

// Orders the columns of AV by decreasing length, so the singular values come out sorted.
inline void sort_singular_values(Eigen::Matrix3d& AV, Eigen::Matrix3d& V) {
  sort_pair(AV, V, 0, 1);
  sort_pair(AV, V, 0, 2);
  sort_pair(AV, V, 1, 2);
}

// One Givens rotation of rows p and q of M that zeroes M(q, col); U <- U G^T keeps U M fixed.
inline void givens_zero(Eigen::Matrix3d& M, Eigen::Matrix3d& U, int p, int q, int col) {
  const double a = M(p, col), b = M(q, col);
  const double r = std::hypot(a, b);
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
// columns of A V) and U a rotation with U M equal to the input.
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

inline Decomposition svd(const Eigen::Matrix3d& A) {
  // Scaling to unit largest entry keeps A^T A far from underflow and overflow (it matters in
  // float); it changes neither U nor V.
  const double scale = A.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(),
                              Eigen::Vector3d::Zero()};
  const Eigen::Matrix3d As = A / scale;
  Eigen::Matrix3d V = symmetric_eigenvectors(As.transpose() * As);
  Eigen::Matrix3d AV = As * V;
  sort_singular_values(AV, V);
  const Eigen::Matrix3d U = qr_givens(AV);
  return {U, V, Eigen::Vector3d(AV(0, 0), AV(1, 1), AV(2, 2)) * scale};
}

// The rotation R maximising tr(R S), R = V U^T for S = U Sigma V^T. With the signed
// decomposition above U and V are already rotations, which is the same as negating the column of
// U that belongs to the smallest singular value when det(V U^T) < 0 in an unsigned SVD.
inline Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& S) {
  const Decomposition d = svd(S);
  return d.V * d.U.transpose();
}

}  // namespace cubist::svd3
