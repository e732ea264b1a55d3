// The fixed-size SVD against Eigen's JacobiSVD on the matrices that break naive implementations.
#include <random>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <doctest/doctest.h>

#include "util/svd3.h"

using cubist::svd3::Decomposition;
using Eigen::Matrix3d;

namespace {

Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> gauss;
  Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  return q.normalized().toRotationMatrix();
}

Matrix3d with_singular_values(std::mt19937& rng, double s0, double s1, double s2) {
  return random_rotation(rng) * Eigen::Vector3d(s0, s1, s2).asDiagonal() * random_rotation(rng).transpose();
}

// The rotation maximising tr(R S), from Eigen's SVD with the reflection fix of DESIGN.md.
Matrix3d reference_rotation(const Matrix3d& S) {
  Eigen::JacobiSVD<Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d U = svd.matrixU();
  const Matrix3d V = svd.matrixV();
  if ((V * U.transpose()).determinant() < 0) U.col(2) *= -1.0;
  return V * U.transpose();
}

void check_decomposition(const Matrix3d& A, const Matrix3d& V_guess = Matrix3d::Identity()) {
  const Decomposition d = cubist::svd3::svd(A, V_guess);
  const double scale = std::max(A.cwiseAbs().maxCoeff(), 1e-300);
  CAPTURE(A);
  // U and V are rotations.
  CHECK((d.U.transpose() * d.U - Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((d.V.transpose() * d.V - Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-13);
  CHECK(d.U.determinant() == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(d.V.determinant() == doctest::Approx(1.0).epsilon(1e-12));
  // It reconstructs A.
  const Matrix3d back = d.U * d.sigma.asDiagonal() * d.V.transpose();
  CHECK((back - A).cwiseAbs().maxCoeff() < 1e-13 * scale);
  // Sorted, signed only in the last value, and the same magnitudes as Eigen's.
  const Eigen::Vector3d expected = Eigen::JacobiSVD<Matrix3d>(A).singularValues();
  CHECK(d.sigma(0) >= d.sigma(1) - 1e-14 * scale);
  CHECK(d.sigma(1) >= std::abs(d.sigma(2)) - 1e-14 * scale);
  CHECK(d.sigma(1) >= 0.0);
  for (int i = 0; i < 3; ++i) CHECK(std::abs(std::abs(d.sigma(i)) - expected(i)) < 1e-13 * scale);
  if (A.determinant() < -1e-10 * scale * scale * scale) CHECK(d.sigma(2) < 0.0);
}

void check_rotation_matches_reference(const Matrix3d& S) {
  CAPTURE(S);
  const Matrix3d R = cubist::svd3::closest_rotation(S);
  CHECK((R - reference_rotation(S)).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(R.determinant() == doctest::Approx(1.0).epsilon(1e-12));
}

}  // namespace

TEST_CASE("svd3 on random matrices matches JacobiSVD") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Matrix3d A;
    for (int k = 0; k < 9; ++k) A.data()[k] = uniform(rng);
    check_decomposition(A);
    check_rotation_matches_reference(A);
  }
}

TEST_CASE("svd3 on rank-deficient matrices") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    check_decomposition(with_singular_values(rng, 2.0, 0.0, 0.0));  // rank 1
    check_decomposition(with_singular_values(rng, 3.0, 1.5, 0.0));  // rank 2
    check_rotation_matches_reference(with_singular_values(rng, 3.0, 1.5, 0.0));
  }
  Matrix3d outer = Eigen::Vector3d(1, 2, 3) * Eigen::RowVector3d(-1, 0.5, 2);
  check_decomposition(outer);
}

TEST_CASE("svd3 on repeated singular values") {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    check_decomposition(with_singular_values(rng, 1.0, 1.0, 1.0));
    check_decomposition(with_singular_values(rng, 2.0, 2.0, 0.5));
    check_decomposition(with_singular_values(rng, 2.0, 0.5, 0.5));
  }
  check_decomposition(Matrix3d::Identity());
  check_decomposition(4.0 * Matrix3d::Identity());
}

TEST_CASE("svd3 on reflections gives a rotation and a negative last singular value") {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    const Matrix3d A = with_singular_values(rng, 3.0, 2.0, -1.0);
    check_decomposition(A);
    check_rotation_matches_reference(A);
    const Decomposition d = cubist::svd3::svd(A);
    CHECK(d.sigma(2) == doctest::Approx(-1.0).epsilon(1e-12));
  }
  check_decomposition(Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal().toDenseMatrix());
}

TEST_CASE("svd3 on tiny, huge and zero matrices") {
  std::mt19937 rng(19);
  for (double scale : {1e-150, 1e-30, 1e-8, 1e8, 1e150}) {
    const Matrix3d A = scale * with_singular_values(rng, 1.0, 0.6, 0.2);
    check_decomposition(A);
    check_rotation_matches_reference(A);
  }
  const Decomposition zero = cubist::svd3::svd(Matrix3d::Zero());
  CHECK(zero.sigma.isZero());
  CHECK(zero.U.isIdentity());
  CHECK(cubist::svd3::closest_rotation(Matrix3d::Zero()).isIdentity());
}

TEST_CASE("svd3 warm start gives the same decomposition as a cold start") {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Matrix3d A = with_singular_values(rng, 3.0, 2.0, 0.5 * uniform(rng));
    Matrix3d perturbed = A;
    for (int k = 0; k < 9; ++k) perturbed.data()[k] += 1e-3 * uniform(rng);
    Matrix3d V = Matrix3d::Identity();
    cubist::svd3::closest_rotation(A, V);
    check_decomposition(perturbed, V);                     // from a nearby matrix's V
    check_decomposition(perturbed, random_rotation(rng));  // from an arbitrary rotation
    Matrix3d V_warm = V;
    CHECK((cubist::svd3::closest_rotation(perturbed, V_warm) - cubist::svd3::closest_rotation(perturbed))
              .cwiseAbs()
              .maxCoeff() < 1e-12);
  }
}
