#include "solve_study.h"

#include <algorithm>
#include <cstdio>
#include <random>

#include "geometry/cotmatrix.h"
#include "cubist/subdivide.h"
#include "solver/global_step.h"
#include "util/timer.h"
#include "geometry/vertex_renumbering.h"

namespace cubist::cli {

namespace {

double median_ms(GlobalSolver& solver, const Vertices& b, Vertices& U, const Vertices& rest, int threads) {
  solver.set_threads(threads);
  std::vector<double> ms;
  for (int trial = 0; trial < 21; ++trial) {
    const auto start = Clock::now();
    solver.solve(b, U, rest);
    ms.push_back(milliseconds_since(start));
  }
  std::nth_element(ms.begin(), ms.begin() + 10, ms.end());
  return ms[10];
}

}  // namespace

void run_solve_study(const TriangleMesh& base, const std::string& name, const std::vector<int>& levels) {
  std::printf(
      "the global step alone: clamped cotangent weights, the solver's default pins and vertex order; "
      "set-up: ordering and factorisation;\nsolve: median of 21 solves of three right-hand sides\n");
  std::printf("%-20s %9s %8s %11s %10s %11s %9s %9s\n", "mesh", "vertices", "setup_s", "supernodes", "values",
              "row_indices", "solve_ms", "1thr_ms");
  TriangleMesh m = base;
  int done = 0;
  for (int level : levels) {
    for (; done < level; ++done) m = subdivide_midpoint(m.V, m.F);
    const int n = static_cast<int>(m.V.rows());
    const VertexRenumbering order = spatial_order(m.V);  // as the Stylizer keeps them
    const Vertices V = order.to_internal(m.V);
    const Faces F = order.faces_to_internal(m.F);
    const FaceWeights C = cotangent_weights(V, F).cwiseMax(0.0);
    const Eigen::SparseMatrix<double> L = cotangent_laplacian(n, F, C);
    const std::vector<int> pinned = pinned_vertices(n, F, C);
    Vertices targets(static_cast<Eigen::Index>(pinned.size()), 3);
    for (size_t k = 0; k < pinned.size(); ++k) targets.row(static_cast<Eigen::Index>(k)) = V.row(pinned[k]);
    // A right-hand side near the rest shape's, as the solver sees after a few iterations.
    Vertices b = L * V;
    std::mt19937 rng(1);
    std::normal_distribution<double> gauss;
    for (Eigen::Index i = 0; i < b.rows(); ++i)
      for (int c = 0; c < 3; ++c) b(i, c) += 1e-3 * gauss(rng) * L.coeff(i, i);
    const auto start = Clock::now();
    GlobalSolver solver(L, pinned, targets);
    const double setup_s = seconds_since(start);
    Vertices U = V;
    const double two = median_ms(solver, b, U, V, 2), one = median_ms(solver, b, U, V, 1);
    const SupernodalFactor& factor = solver.factor();
    std::printf("%-20s %9d %8.2f %11d %10lld %11lld %9.1f %9.1f\n",
                (name + "/sub" + std::to_string(level)).c_str(), n, setup_s, factor.supernodes(),
                static_cast<long long>(factor.nonzeros()), static_cast<long long>(factor.row_indices()), two,
                one);
    std::fflush(stdout);
  }
}

}  // namespace cubist::cli
