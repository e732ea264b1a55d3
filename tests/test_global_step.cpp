// The global step's own triangular solves (supernodes, two halves side by side) against Eigen's
// solver on the same reduced system, on both orderings (AMD below 50k free vertices, METIS above).
#include <memory>
#include <random>
#include <thread>

#include <omp.h>

#include <doctest/doctest.h>

#include <Eigen/SparseCholesky>

#include "geometry/cotmatrix.h"
#include "cubist/error.h"
#include "cubist/sample_meshes.h"
#include "solver/global_step.h"
#include "solver_fixtures.h"
#include "geometry/spokes_and_rims.h"
#include "solver/supernodal_factor.h"

using namespace cubist;
using cubist::testing::global_energy;
using cubist::testing::Setup;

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

// Returns the factor's nonzeros.
std::int64_t check_against_eigen(const TriangleMesh& m, bool order_before_pins = false) {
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
  GlobalSolver solver(L, pinned, targets, order_before_pins ? vertex_order_task(L)() : VertexOrder());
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
  MESSAGE(n << " vertices: " << factor.supernodes() << " supernodes over " << factor.size() << " columns, "
            << factor.nonzeros() << " values, " << factor.row_indices() << " row indices");
  return factor.nonzeros();
}

}  // namespace

TEST_CASE("the global solve agrees with Eigen's on a small mesh (AMD ordering, one thread)") {
  check_against_eigen(blob(3));
}

TEST_CASE("the global solve agrees with Eigen's on a large mesh (METIS ordering, two halves)") {
  check_against_eigen(bumpy_sphere(100));
}

TEST_CASE("an elimination order made before the pins are known: the same solution, the same fill") {
  // The stylizer orders the whole mesh's graph while the rest of its set-up runs, and the
  // solver keeps the free vertices in that sequence.
  const TriangleMesh m = bumpy_sphere(100);
  const std::int64_t own = check_against_eigen(m), given = check_against_eigen(m, true);
  CHECK(std::abs(double(given - own)) <= 0.02 * double(own));
  // A wrong order is an internal error, not a wrong factor.
  const FaceWeights C = cotangent_weights(m.V, m.F).cwiseMax(0.0);
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C);
  VertexOrder repeated(static_cast<size_t>(m.V.rows()), 1);
  CHECK_THROWS_AS(GlobalSolver(L, {0}, m.V.topRows(1), repeated), InternalError);
  CHECK_THROWS_AS(GlobalSolver(L, {0}, m.V.topRows(1), VertexOrder{0, 1, 2}), InternalError);
}

TEST_CASE("a solver given the Laplacian to consume frees its storage, not only its size") {
  // Held through the factorisation, the Laplacian (84 MB at a million vertices) was part of the
  // run's peak memory: an empty matrix assigned over it kept its capacity.
  const TriangleMesh m = blob(3);
  const FaceWeights C = cotangent_weights(m.V, m.F).cwiseMax(0.0);
  Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C);
  const Eigen::SparseMatrix<double> kept = L;
  REQUIRE(L.data().allocatedSize() > 0);
  GlobalSolver consuming(std::move(L), {0}, m.V.topRows(1));
  CHECK(L.nonZeros() == 0);
  CHECK(L.data().allocatedSize() == 0);
  // And it solves the same system as a solver that copies it.
  GlobalSolver copying(kept, {0}, m.V.topRows(1));
  const Vertices b = kept * m.V;
  Vertices U1 = m.V, U2 = m.V;
  consuming.solve(b, U1, m.V);
  copying.solve(b, U2, m.V);
  CHECK(U1 == U2);
}

TEST_CASE(
    "any thread count (1, 2, 3, 8 and 16, oversubscribed here) makes the same factor and solution, bit for "
    "bit") {
  const TriangleMesh m = bumpy_sphere(120);  // 86k vertices: a split three parts deep
  const FaceWeights C = cotangent_weights(m.V, m.F).cwiseMax(0.0);
  const int n = static_cast<int>(m.V.rows());
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(n, m.F, C);
  const std::vector<int> pinned = {0, n / 2};
  const Vertices targets = m.V(pinned, Eigen::all);
  const Vertices b = L * m.V + Vertices::Constant(n, 3, 1e-3);
  const int threads = omp_get_max_threads();
  Vertices expected;
  for (const int t : {1, 2, 3, 8, 16}) {
    CAPTURE(t);
    omp_set_num_threads(t);  // the factorisation's threads
    GlobalSolver solver(L, pinned, targets);
    solver.set_threads(t);  // the solve's
    Vertices U = m.V;
    solver.solve(b, U, m.V);
    if (t == 1) {
      expected = U;
      CHECK(solver.factor().split_depth() == 3);
      CHECK(solver.factor().parts() >= 5);
      MESSAGE(n << " vertices: " << solver.factor().parts() << " parts, " << solver.factor().split_depth()
                << " deep");
      continue;
    }
    const bool same_bits = U == expected;
    CHECK(same_bits);
  }
  omp_set_num_threads(threads);
}

TEST_CASE("the global solve agrees with Eigen's on a split three parts deep") {
  check_against_eigen(bumpy_sphere(120));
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

TEST_CASE("the per-vertex RHS gather equals DESIGN's per-face sum and the energy's gradient") {
  Setup s;
  Vertices b(s.m.V.rows(), 3);
  arap_rhs(rhs_gather(s.m.V, s.m.F, s.C), s.R, b);
  // Direct assembly, face by face: b = -grad E at U = 0, scattered to both ends of every edge.
  Vertices direct = Vertices::Zero(s.m.V.rows(), 3);
  for (Eigen::Index f = 0; f < s.m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.m.F(f, (k + 1) % 3), bb = s.m.F(f, (k + 2) % 3);
      const Eigen::RowVector3d g =
          s.C(f, k) * (s.Rbar[f] * Eigen::Vector3d(s.m.V.row(bb) - s.m.V.row(a))).transpose();
      direct.row(bb) += g;
      direct.row(a) -= g;
    }
  CHECK((b - direct).cwiseAbs().maxCoeff() < 1e-13);
  // And L U - b is the gradient of the global energy: check it by finite differences.
  Vertices U = s.m.V * 1.1;
  const Vertices gradient = s.L * U - b;
  const double h = 1e-6;
  for (int i : {0, 5, 17}) {
    for (int c = 0; c < 3; ++c) {
      Vertices plus = U, minus = U;
      plus(i, c) += h;
      minus(i, c) -= h;
      const double fd =
          (global_energy(s.m.V, s.m.F, s.C, s.Rbar, plus) - global_energy(s.m.V, s.m.F, s.C, s.Rbar, minus)) /
          (2 * h);
      CHECK(fd == doctest::Approx(gradient(i, c)).epsilon(1e-6));
    }
  }
}

TEST_CASE("the global step minimises the energy for fixed rotations, pins held") {
  Setup s;
  Vertices b(s.m.V.rows(), 3);
  arap_rhs(rhs_gather(s.m.V, s.m.F, s.C), s.R, b);
  const std::vector<int> pinned = {0, 9};
  Vertices targets(2, 3);
  targets << s.m.V.row(0), s.m.V.row(9) + Eigen::RowVector3d(0.1, 0, 0);
  GlobalSolver solver(s.L, pinned, targets);
  Vertices U(s.m.V.rows(), 3);
  solver.solve(b, U, s.m.V);
  CHECK(U.row(0) == targets.row(0));
  CHECK(U.row(9) == targets.row(1));
  const double E0 = global_energy(s.m.V, s.m.F, s.C, s.Rbar, U);
  auto slope = [&](const Vertices& at, const Vertices& direction, double h) {
    return (global_energy(s.m.V, s.m.F, s.C, s.Rbar, at + h * direction) -
            global_energy(s.m.V, s.m.F, s.C, s.Rbar, at - h * direction)) /
           (2 * h);
  };
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 20; ++trial) {
    Vertices direction = Vertices::Zero(U.rows(), 3);
    for (Eigen::Index i = 0; i < U.rows(); ++i)
      if (i != 0 && i != 9) direction.row(i) << gauss(rng), gauss(rng), gauss(rng);
    // The slope at the solution vanishes next to the slope a small step away from it.
    const double away = std::abs(slope(U + 1e-3 * direction, direction, 1e-4));
    CHECK(away > 0.0);
    CHECK(std::abs(slope(U, direction, 1e-4)) < 1e-4 * away);
    CHECK(global_energy(s.m.V, s.m.F, s.C, s.Rbar, U + 1e-3 * direction) > E0);
    CHECK(global_energy(s.m.V, s.m.F, s.C, s.Rbar, U - 1e-3 * direction) > E0);
  }
  // Moving a target needs no refactorisation and lands exactly.
  targets.row(1) += Eigen::RowVector3d(0, 0.2, 0);
  solver.set_targets(targets);
  solver.solve(b, U, s.m.V);
  CHECK(U.row(9) == targets.row(1));
}

namespace {
Eigen::SparseMatrix<double> sparse_of(int n, const std::vector<Eigen::Triplet<double>>& entries) {
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(entries.begin(), entries.end());
  return A;
}

// The Laplacian of a path of n vertices, plus `shift` on the diagonal: singular at shift 0.
Eigen::SparseMatrix<double> path_laplacian(int n, double shift) {
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    const double degree = (i > 0) + (i + 1 < n);
    entries.emplace_back(i, i, degree + shift);
    if (i + 1 < n) entries.emplace_back(i, i + 1, -1.0), entries.emplace_back(i + 1, i, -1.0);
  }
  return sparse_of(n, entries);
}
}  // namespace

TEST_CASE(
    "the supernodal factor on its own: a positive definite matrix solved, an indefinite and a singular one "
    "refused") {
  // Positive definite: three right-hand sides at once against a dense solve.
  const int n = 40;
  const Eigen::SparseMatrix<double> A = path_laplacian(n, 0.1);
  const SupernodalFactor factor{Eigen::SparseMatrix<double>(A)};
  CHECK(factor.size() == n);
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> y(n, 3);
  for (int i = 0; i < n; ++i) y.row(i) << std::sin(i), std::cos(0.3 * i), 1.0;
  const Eigen::MatrixXd b = y;
  factor.solve(y.data(), 1);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(A).ldlt().solve(b);
  CHECK((y - dense).cwiseAbs().maxCoeff() < 1e-12 * dense.cwiseAbs().maxCoeff());
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> two = b;
  factor.solve(two.data(), 2);
  CHECK(two == y);  // bit for bit on two threads

  // A dense block of 150 columns, one supernode: the panel is factored by the dense products
  // (the path of a wide separator), and an indefinite one is refused there too.
  {
    const int m = 150;
    Eigen::MatrixXd M(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        M(i, j) = std::sin(1.0 + i * 0.37 + j * 0.11) + std::cos(j * 0.53 - i * 0.29);
    const Eigen::MatrixXd spd = M * M.transpose() + m * Eigen::MatrixXd::Identity(m, m);
    const SupernodalFactor dense_factor{Eigen::SparseMatrix<double>(spd.sparseView())};
    CHECK(dense_factor.supernodes() == 1);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> x(m, 3);
    for (int i = 0; i < m; ++i) x.row(i) << 1.0, std::sin(i), i;
    const Eigen::MatrixXd rhs = x;
    dense_factor.solve(x.data(), 1);
    const Eigen::MatrixXd expected = spd.ldlt().solve(rhs);
    CHECK((x - expected).cwiseAbs().maxCoeff() < 1e-10 * expected.cwiseAbs().maxCoeff());
    const Eigen::MatrixXd indefinite = spd - 2.0 * spd.norm() * Eigen::MatrixXd::Identity(m, m);
    CHECK_THROWS_AS(SupernodalFactor(Eigen::SparseMatrix<double>(indefinite.sparseView())), InternalError);
  }

  // Indefinite: a negative pivot, at the first row or after elimination.
  CHECK_THROWS_AS(SupernodalFactor(sparse_of(2, {{0, 0, -1.0}, {1, 1, 1.0}})), InternalError);
  CHECK_THROWS_AS(SupernodalFactor(sparse_of(2, {{0, 0, 1.0}, {0, 1, 2.0}, {1, 0, 2.0}, {1, 1, 1.0}})),
                  InternalError);
  // Singular: an unpinned Laplacian, whose last pivot is exactly 0 (integer entries eliminate exactly).
  try {
    SupernodalFactor singular(path_laplacian(6, 0.0));
    FAIL("a singular matrix was factored");
  } catch (const InternalError& error) {
    CHECK(std::string(error.what()).find("not positive definite") != std::string::npos);
  }
  CHECK_THROWS_AS(SupernodalFactor(sparse_of(3, {{0, 0, 1.0}, {1, 1, 0.0}, {2, 2, 1.0}})), InternalError);
}
