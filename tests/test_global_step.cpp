// The global step's own triangular solves (supernodes, two halves side by side) against Eigen's
// solver on the same reduced system, on both orderings (AMD below 50k free vertices, METIS above).
#include <memory>
#include <random>
#include <thread>

#include <doctest/doctest.h>

#include <Eigen/SparseCholesky>

#include "cotmatrix.h"
#include "cubist/sample_meshes.h"
#include "global_step.h"

using namespace cubist;

namespace {

// U_f from Eigen's SimplicialLDLT of L_ff with L_fp's pull of the targets moved to the right.
Vertices eigen_solution(const Eigen::SparseMatrix<double>& L, const std::vector<int>& pinned,
                        const Vertices& targets, const Vertices& b) {
  const int n = static_cast<int>(L.rows());
  std::vector<int> reduced(n, 0), free_vertices;
  for (int v : pinned) reduced[v] = -1;
  for (int v = 0; v < n; ++v)
    if (reduced[v] == 0) {
      reduced[v] = static_cast<int>(free_vertices.size());
      free_vertices.push_back(v);
    }
  const int nf = static_cast<int>(free_vertices.size());
  std::vector<Eigen::Triplet<double>> entries;
  Vertices rhs(nf, 3);
  for (int k = 0; k < nf; ++k) rhs.row(k) = b.row(free_vertices[k]);
  for (int col = 0; col < n; ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, col); it; ++it) {
      const int r = reduced[it.row()];
      if (r < 0) continue;
      if (reduced[col] >= 0) {
        entries.emplace_back(r, reduced[col], it.value());
      } else {
        const auto slot = std::find(pinned.begin(), pinned.end(), col) - pinned.begin();
        rhs.row(r) -= it.value() * targets.row(slot);
      }
    }
  Eigen::SparseMatrix<double> L_ff(nf, nf);
  L_ff.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(L_ff);
  REQUIRE(ldlt.info() == Eigen::Success);
  const Eigen::MatrixXd x = ldlt.solve(Eigen::MatrixXd(rhs));
  Vertices U(n, 3);
  for (int k = 0; k < nf; ++k) U.row(free_vertices[k]) = x.row(k);
  for (size_t k = 0; k < pinned.size(); ++k) U.row(pinned[k]) = targets.row(static_cast<Eigen::Index>(k));
  return U;
}

void check_against_eigen(const TriangleMesh& m) {
  const FaceWeights C = cotangent_weights(m.V, m.F).cwiseMax(0.0);
  const int n = static_cast<int>(m.V.rows());
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(n, m.F, C);
  const std::vector<int> pinned = {0, n / 3, n / 2};
  Vertices targets(3, 3);
  for (int k = 0; k < 3; ++k) targets.row(k) = m.V.row(pinned[k]) + Eigen::RowVector3d(0.01 * k, 0, -0.02);
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  Vertices b = L * m.V;
  for (Eigen::Index i = 0; i < b.rows(); ++i)
    for (int c = 0; c < 3; ++c) b(i, c) += 1e-2 * gauss(rng) * std::abs(L.coeff(i, i));
  const Vertices expected = eigen_solution(L, pinned, targets, b);
  GlobalSolver solver(L, pinned, targets);
  Vertices U = m.V;
  solver.solve(b, U, m.V);
  const double scale = expected.cwiseAbs().maxCoeff();
  const double difference = (U - expected).cwiseAbs().maxCoeff();
  CHECK(difference <= 1e-10 * scale);
  // Two threads and one give the same bits.
  Vertices U1 = m.V;
  solver.set_threads(1);
  solver.solve(b, U1, m.V);
  const bool same_bits = U1 == U;
  CHECK(same_bits);
  const SupernodalFactor& factor = solver.factor();
  CHECK(factor.supernodes() < factor.size());  // some columns do share their rows
  CHECK(factor.row_indices() < factor.nonzeros());
  MESSAGE(n << " vertices: " << factor.supernodes() << " supernodes over " << factor.size()
            << " columns, " << factor.nonzeros() << " values, " << factor.row_indices() << " row indices");
}

}  // namespace

TEST_CASE("the global solve agrees with Eigen's on a small mesh (AMD ordering, one thread)") {
  check_against_eigen(blob(3));
}

TEST_CASE("the global solve agrees with Eigen's on a large mesh (METIS ordering, two halves)") {
  check_against_eigen(bumpy_sphere(100));
}

TEST_CASE("solvers built side by side on threads of their own give the same bits as one built alone") {
  // The coarse-to-fine solve builds a coarse level's solver beside the fine level's; METIS's
  // shared random state made such orderings, and the results, differ from run to run.
  const TriangleMesh m = bumpy_sphere(100);
  const FaceWeights C = cotangent_weights(m.V, m.F).cwiseMax(0.0);
  const int n = static_cast<int>(m.V.rows());
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(n, m.F, C);
  const std::vector<int> pinned = {0};
  const Vertices targets = m.V.topRows(1);
  const Vertices b = L * m.V + Vertices::Constant(n, 3, 1e-3);
  auto solution = [&](GlobalSolver& solver) {
    Vertices U = m.V;
    solver.solve(b, U, m.V);
    return U;
  };
  GlobalSolver alone(L, pinned, targets);
  const Vertices expected = solution(alone);
  for (int trial = 0; trial < 3; ++trial) {
    std::unique_ptr<GlobalSolver> built[2];
    std::thread first([&] { built[0] = std::make_unique<GlobalSolver>(L, pinned, targets); });
    std::thread second([&] { built[1] = std::make_unique<GlobalSolver>(L, pinned, targets); });
    first.join();
    second.join();
    for (auto& solver : built) {
      const bool same_bits = solution(*solver) == expected;
      CHECK(same_bits);
    }
  }
}
