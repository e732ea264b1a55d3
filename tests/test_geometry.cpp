// Geometry operators on meshes whose values are known in closed form.
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <doctest/doctest.h>

#include "solver/admm.h"
#include "geometry/cotmatrix.h"
#include "cubist/error.h"
#include "cubist/lambda_field.h"
#include "cubist/sample_meshes.h"
#include "solver/global_step.h"
#include "geometry/spokes_and_rims.h"
#include "geometry/vertex_geometry.h"

using namespace cubist;

namespace {
TriangleMesh single_triangle(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b,
                             const Eigen::RowVector3d& c) {
  TriangleMesh m;
  m.V.resize(3, 3);
  m.V << a, b, c;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

double signed_volume(const TriangleMesh& m) {
  double volume = 0.0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    volume += Eigen::Vector3d(m.V.row(m.F(f, 0)))
                  .dot(Eigen::Vector3d(m.V.row(m.F(f, 1))).cross(Eigen::Vector3d(m.V.row(m.F(f, 2))))) /
              6.0;
  return volume;
}
}  // namespace

TEST_CASE("shrink is soft thresholding") {
  const Eigen::Vector3d x(0.5, -2.0, 0.1);
  CHECK(shrink(x, 0.2).isApprox(Eigen::Vector3d(0.3, -1.8, 0.0)));
  CHECK(shrink(x, 0.0) == x);
  CHECK(shrink(x, 5.0).isZero());
  CHECK(shrink(Eigen::Vector3d(-0.1, 0.1, 0.0), 0.1).isZero());
}

TEST_CASE("cotangent weights of known triangles") {
  // Right isosceles triangle: the right angle at corner 0 (cot 0), 45 degrees elsewhere (cot 1).
  const TriangleMesh right = single_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  const FaceWeights C = cotangent_weights(right.V, right.F);
  CHECK(C(0, 0) == doctest::Approx(0.0));
  CHECK(C(0, 1) == doctest::Approx(0.5));
  CHECK(C(0, 2) == doctest::Approx(0.5));
  // Equilateral: cot 60 = 1/sqrt(3) everywhere, whatever the size.
  const TriangleMesh equilateral = single_triangle({0, 0, 0}, {2, 0, 0}, {1, std::sqrt(3.0), 0});
  const FaceWeights E = cotangent_weights(equilateral.V, equilateral.F);
  for (int k = 0; k < 3; ++k) CHECK(E(0, k) == doctest::Approx(0.5 / std::sqrt(3.0)));
  // Zero area (collinear, and a repeated corner): no weight, no NaN.
  const TriangleMesh flat = single_triangle({0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  CHECK(cotangent_weights(flat.V, flat.F).isZero());
  const TriangleMesh repeated = single_triangle({0, 0, 0}, {0, 0, 0}, {1, 1, 0});
  CHECK(cotangent_weights(repeated.V, repeated.F).isZero());
}

TEST_CASE("the cotangent Laplacian is symmetric, PSD, kills constants and linear functions") {
  const TriangleMesh m = grid(6);
  const FaceWeights C = cotangent_weights(m.V, m.F);
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C);
  const Eigen::MatrixXd dense = L;
  CHECK((dense - dense.transpose()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((dense * Eigen::VectorXd::Ones(dense.rows())).cwiseAbs().maxCoeff() < 1e-12);
  const Eigen::VectorXd eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dense).eigenvalues();
  CHECK(eigenvalues.minCoeff() > -1e-12);
  CHECK(eigenvalues(1) > 1e-3);  // one connected component: one zero eigenvalue
  // Linear precision: L applied to x + 2y vanishes at interior vertices of a flat mesh.
  const Eigen::VectorXd linear = m.V.col(0) + 2.0 * m.V.col(1);
  const Eigen::VectorXd Lf = dense * linear;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const double x = m.V(i, 0), y = m.V(i, 1);
    if (x > 0 && x < 1 && y > 0 && y < 1) CHECK(std::abs(Lf(i)) < 1e-12);
  }
  // On this grid the diagonal edges face two right angles: weight 0; the axis edges 1/2 per face.
  CHECK(L.coeff(0, 1) == doctest::Approx(-0.5));
  CHECK(L.coeff(0, 8) == doctest::Approx(0.0));
}

TEST_CASE("normals, areas and cubeness on a sphere and a grid") {
  const TriangleMesh sphere = icosphere(3);
  CHECK(signed_volume(sphere) > 4.0);  // outward orientation, close to 4/3 pi
  const Vertices N = area_weighted_vertex_normals(sphere.V, sphere.F);
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    CHECK(N.row(i).norm() == doctest::Approx(1.0));
    CHECK(N.row(i).dot(sphere.V.row(i)) > 0.999);
  }
  const Eigen::VectorXd A = barycentric_areas(sphere.V, sphere.F);
  CHECK(A.sum() == doctest::Approx(face_areas(sphere.V, sphere.F).sum()));
  CHECK(A.sum() == doctest::Approx(4.0 * std::numbers::pi).epsilon(0.01));
  // A flat grid faces +z everywhere: cubeness 1; the sphere's mean |n|_1 is 3/2.
  const TriangleMesh flat = grid(4);
  CHECK(cubeness(flat.V, flat.F) == doctest::Approx(1.0));
  CHECK(cubeness(sphere.V, sphere.F) == doctest::Approx(1.5).epsilon(0.01));
  const Vertices flat_normals = area_weighted_vertex_normals(flat.V, flat.F);
  for (Eigen::Index i = 0; i < flat_normals.rows(); ++i)
    CHECK(flat_normals.row(i).isApprox(Eigen::RowVector3d(0, 0, 1)));
}

TEST_CASE("spokes and rims: merged terms give the same covariance as all 3 edges of each face") {
  const TriangleMesh m = blob(2);
  const FaceWeights C = cotangent_weights(m.V, m.F);
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C);
  const SpokesAndRims sr = spokes_and_rims(m.V, m.F, L);
  Vertices U = m.V;
  U.col(0) *= 1.3;
  U.col(2) += 0.2 * m.V.col(1);
  for (int i : {0, 7, 41}) {
    Eigen::Matrix3d direct = Eigen::Matrix3d::Zero();
    double count = 0;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      if (m.F(f, 0) != i && m.F(f, 1) != i && m.F(f, 2) != i) continue;
      for (int k = 0; k < 3; ++k) {
        const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
        const double w = -L.coeff(a, b);
        direct += w * (m.V.row(b) - m.V.row(a)).transpose() * (U.row(b) - U.row(a));
        ++count;
      }
    }
    Eigen::Matrix3d merged = Eigen::Matrix3d::Zero();
    for (int t = sr.offsets[i]; t < sr.offsets[i + 1]; ++t) {
      const EdgeTerm term = sr.term(i, t);
      merged += term.weight * (sr.rest.row(term.b) - sr.rest.row(term.a)).transpose() *
                (U.row(term.b) - U.row(term.a));
    }
    CHECK((merged - direct).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(sr.offsets[i + 1] - sr.offsets[i] < count);  // spokes were merged
  }
}

TEST_CASE("one pinned vertex per connected component, and every isolated vertex") {
  TriangleMesh two = icosphere(1);
  const Eigen::Index n = two.V.rows();
  TriangleMesh both;
  both.V.resize(2 * n + 1, 3);
  both.V << two.V, (two.V.rowwise() + Eigen::RowVector3d(3, 0, 0)), Eigen::RowVector3d(9, 9, 9);
  both.F.resize(2 * two.F.rows(), 3);
  both.F << two.F, (two.F.array() + static_cast<int>(n)).matrix();
  const FaceWeights C = cotangent_weights(both.V, both.F);
  const std::vector<int> pinned = pinned_vertices(static_cast<int>(both.V.rows()), both.F, C);
  REQUIRE(pinned.size() == 3);
  CHECK(pinned[0] == both.F(0, 0));
  CHECK(pinned[1] == both.F(two.F.rows(), 0));
  CHECK(pinned[2] == 2 * n);  // the unreferenced vertex
  // A user pin in the second sphere replaces that sphere's default pin only.
  const int user = static_cast<int>(n) + 5;
  const std::vector<int> with_user = pinned_vertices(static_cast<int>(both.V.rows()), both.F, C, {user});
  REQUIRE(with_user.size() == 3);
  CHECK(with_user[0] == user);
  CHECK(with_user[1] == both.F(0, 0));
  CHECK(with_user[2] == 2 * n);
}

TEST_CASE("lambda regions: inside, falloff, outside") {
  const LambdaRegion sphere = parse_lambda_region("sphere:0,0,0,1,0.5,2");
  CHECK(region_weight(sphere.region, {0.5, 0, 0}) == 1.0);
  CHECK(region_weight(sphere.region, {2.0, 0, 0}) == doctest::Approx(0.5));  // halfway through the falloff
  CHECK(region_weight(sphere.region, {3.5, 0, 0}) == 0.0);
  const LambdaRegion box = parse_lambda_region("box:1,1,1,-1,-1,-1,0");
  CHECK(region_weight(box.region, {0.9, -0.9, 0.2}) == 1.0);
  CHECK(region_weight(box.region, {1.1, 0, 0}) == 0.0);  // sharp edge without falloff
  Vertices V(2, 3);
  V << 0, 0, 0, 5, 5, 5;
  Eigen::VectorXd lambda = Eigen::VectorXd::Constant(2, 0.2);
  apply_regions(V, {box}, lambda);
  CHECK(lambda(0) == 0.0);
  CHECK(lambda(1) == 0.2);
  CHECK_THROWS_AS(parse_lambda_region("box:0,0,0,1,1,0,0.3"), InputError);  // flat
  CHECK_THROWS_AS(parse_lambda_region("sphere:0,0,0,1"), InputError);
}

TEST_CASE("the cotangent Laplacian, assembled column by column, equals setFromTriplets' bit for bit") {
  TriangleMesh m = blob(3);
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << 4, 4, 9;  // a face with a repeated corner: weight 0 on a self-edge
  const FaceWeights C = cotangent_weights(m.V, m.F);
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C);
  std::vector<Eigen::Triplet<double>> entries;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, (k + 1) % 3), b = m.F(f, (k + 2) % 3);
      entries.emplace_back(a, b, -C(f, k));
      entries.emplace_back(b, a, -C(f, k));
      entries.emplace_back(a, a, C(f, k));
      entries.emplace_back(b, b, C(f, k));
    }
  Eigen::SparseMatrix<double> expected(m.V.rows(), m.V.rows());
  expected.setFromTriplets(entries.begin(), entries.end());
  REQUIRE(L.nonZeros() == expected.nonZeros());
  CHECK(Eigen::MatrixXd(L - expected).cwiseAbs().maxCoeff() == 0.0);
  for (Eigen::Index k = 0; k < L.nonZeros(); ++k) {
    CHECK(L.innerIndexPtr()[k] == expected.innerIndexPtr()[k]);
    CHECK(L.valuePtr()[k] == expected.valuePtr()[k]);
  }
}
