// The local step: its energy terms against a direct evaluation, the batched kernel against the
// one-vertex one, ADMM against the pure-ARAP rotation.
#include <algorithm>
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include "cubist/energy.h"
#include "cubist/sample_meshes.h"
#include "cubist/error.h"
#include "solver/local_step.h"
#include "solver/step_backend.h"
#include "solver_fixtures.h"
#include "geometry/cotmatrix.h"
#include "geometry/vertex_geometry.h"

using namespace cubist;
using cubist::testing::random_rotations;
using cubist::testing::Setup;

TEST_CASE("the local step's energy terms match a direct evaluation with its rotations") {
  const TriangleMesh m = blob(2);
  const LocalStepData data = local_step_data(
      m.V, m.F, cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, cotangent_weights(m.V, m.F)), 0.2);
  LocalStepBuffers buffers;
  const AdmmParameters p;
  buffers.reset(data, p);
  Vertices U = m.V;
  U.col(1) *= 0.8;
  const LocalStepSums summary = local_step(data, U, p, buffers);
  double arap = 0.0, style_term = 0.0;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Matrix3d& R = buffers.rotations[i];
    CHECK(R.determinant() == doctest::Approx(1.0));
    for (int t = data.edges.offsets[i]; t < data.edges.offsets[i + 1]; ++t) {
      const EdgeTerm term = data.edges.term(static_cast<int>(i), t);
      const Eigen::Vector3d d = m.V.row(term.b) - m.V.row(term.a), e = U.row(term.b) - U.row(term.a);
      arap += 0.5 * term.weight * (R * d - e).squaredNorm();
    }
    style_term += data.style_weight(i) * (R * Eigen::Vector3d(data.normals.row(i))).lpNorm<1>();
  }
  CHECK(summary.arap == doctest::Approx(arap).epsilon(1e-9));
  CHECK(summary.style_term == doctest::Approx(style_term).epsilon(1e-12));
  CHECK(summary.admm_mean >= 1.0);
}

TEST_CASE("a hub of more neighbours than a byte counts gathers the same covariance as its faces' edges") {
  // A double cone of 300 segments: each tip's ring has 301 places, past the byte that names a
  // term's ends elsewhere, so its terms keep vertex indices.
  constexpr int segments = 300;
  Vertices V(segments + 2, 3);
  Faces F(2 * segments, 3);
  V.row(0) << 0.0, 0.0, 1.0;
  V.row(1) << 0.0, 0.0, -1.0;
  for (int k = 0; k < segments; ++k) {
    const double angle = 2.0 * 3.141592653589793 * k / segments;
    V.row(2 + k) << std::cos(angle), std::sin(angle), 0.05 * std::sin(7.0 * angle);
    const int here = 2 + k, next = 2 + (k + 1) % segments;
    F.row(2 * k) << 0, here, next;
    F.row(2 * k + 1) << 1, next, here;
  }
  const FaceWeights C = cotangent_weights(V, F);
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(V.rows()), F, C);
  const SpokesAndRims edges = spokes_and_rims(V, F, L);
  REQUIRE(edges.is_wide(0));
  REQUIRE(edges.is_wide(1));
  REQUIRE(!edges.is_wide(2));
  Vertices U = V;
  U.col(0) *= 1.2;
  U.col(2) += 0.3 * V.col(0).cwiseAbs2();
  for (int i : {0, 1, 2, 150}) {
    Eigen::Matrix3d direct = Eigen::Matrix3d::Zero();
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      if (F(f, 0) != i && F(f, 1) != i && F(f, 2) != i) continue;
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        direct += -L.coeff(a, b) * (V.row(b) - V.row(a)).transpose() * (U.row(b) - U.row(a));
      }
    }
    const Eigen::Matrix3d gathered = gather_covariance(edges, i, U).S;
    CHECK((gathered - direct).cwiseAbs().maxCoeff() < 1e-12 * std::max(1.0, direct.cwiseAbs().maxCoeff()));
    for (int t = edges.offsets[i]; t < edges.offsets[i + 1]; ++t) {  // every end is a neighbour or i
      const EdgeTerm term = edges.term(i, t);
      CHECK(std::abs(L.coeff(term.a, term.b)) > 0.0);
    }
  }
}

TEST_CASE("the batched local step computes exactly what the one-vertex kernel computes") {
  const TriangleMesh m = blob(2);
  LocalStepData data = local_step_data(
      m.V, m.F, cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, cotangent_weights(m.V, m.F)), 0.5);
  const AdmmParameters p;
  for (const char* style : {"cube", "dodecahedron"}) {  // the closed-form z-step and the projection
    CAPTURE(style);
    data.style.polyhedron = named_style(style);
    // automatic: eight lanes where the processor has AVX-512F, four with AVX2.
    LocalStepBuffers batched, narrow, four;
    batched.reset(data, p);
    narrow.reset(data, p);
    four.reset(data, p);
    std::vector<AdmmState> single = batched.admm;
    Vertices U = m.V;
    U.col(2) *= 0.7;
    for (int round = 0; round < 3; ++round) {
      const LocalStepSums sums = local_step(data, U, p, batched);
      const LocalStepSums narrow_sums = local_step(data, U, p, narrow, LaneWidth::two);
      local_step(data, U, p, four, LaneWidth::four);
      long iterations = 0;
      int most = 0;
      for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
        CHECK(narrow.rotations[i] == batched.rotations[i]);
        CHECK(narrow.admm[i].basis == batched.admm[i].basis);
        CHECK(four.rotations[i] == batched.rotations[i]);
        CHECK(four.admm[i].basis == batched.admm[i].basis);
        AdmmOutcome outcome;
        const Eigen::Matrix3d R = fit_rotation_admm(gather_covariance(data.edges, static_cast<int>(i), U).S,
                                                    data.normals.row(i).transpose(), data.style_weight(i),
                                                    single[i], p, outcome, data.style);
        CHECK(R == batched.rotations[i]);
        // Both forms of the gather give the same bits.
        const VertexCovariance covariance = gather_covariance(data.edges, static_cast<int>(i), U);
        const VertexCovariance sse2 = gather_covariance(data.edges, static_cast<int>(i), U, LaneWidth::two);
        CHECK(covariance.S == sse2.S);
        CHECK(covariance.half_squares == sse2.half_squares);
        // The kernel's lanes form the energy's terms by the one-vertex formulas, bit for bit.
        const double arap = arap_vertex_energy(covariance, R);
        const double style_term = style_energy(data, static_cast<int>(i), R);
        CHECK(batched.arap(i) == arap);
        CHECK(narrow.arap(i) == arap);
        CHECK(four.arap(i) == arap);
        CHECK(batched.style_term(i) == style_term);
        CHECK(narrow.style_term(i) == style_term);
        CHECK(four.style_term(i) == style_term);
        CHECK(single[i].z == batched.admm[i].z);
        CHECK(single[i].rho == batched.admm[i].rho);
        iterations += outcome.iterations;
        most = std::max(most, outcome.iterations);
      }
      CHECK(sums.admm_mean == static_cast<double>(iterations) / static_cast<double>(m.V.rows()));
      CHECK(sums.admm_max == most);
      // The residuals' sums are in vertex order, whatever order the lanes finished in.
      CHECK(narrow_sums.primal_mean == sums.primal_mean);
      CHECK(narrow_sums.dual_mean == sums.dual_mean);
      U.col(0) *= 1.05;
    }
  }
}

TEST_CASE("ADMM rotations are no worse than the pure-ARAP rotation on the local energy") {
  const TriangleMesh m = blob(2);
  Vertices U = m.V;
  U.col(0) *= 1.2;
  const EnergyEvaluation tight = evaluate_energy(m.V, m.F, U, 0.5);
  AdmmParameters none = evaluation_admm();
  none.max_iterations = 1;
  const EnergyEvaluation loose = evaluate_energy(m.V, m.F, U, 0.5, none);
  CHECK(tight.energy() <= loose.energy() + 1e-12);
}

TEST_CASE("the CPU backend refuses a warm start of another size, before and after its first step") {
  const TriangleMesh m = blob(1);
  const FaceWeights C = cotangent_weights(m.V, m.F);
  const LocalStepData data =
      local_step_data(m.V, m.F, cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C), 0.2);
  const RhsGather rhs = rhs_gather(m.V, m.F, C);
  const AdmmParameters p;
  auto backend = make_cpu_backend(StepInput{data, rhs, p});
  const std::vector<AdmmState> short_by_one(m.V.rows() - 1, initial_admm_state(Eigen::Vector3d::UnitZ(), p));
  CHECK_THROWS_AS(backend->set_warm_start(short_by_one), InternalError);  // before: the buffers' reset checks
  Vertices b(m.V.rows(), 3);
  backend->run(m.V, b);
  CHECK_THROWS_AS(backend->set_warm_start(short_by_one), InternalError);
  const std::vector<AdmmState> state = backend->warm_start();
  backend->set_warm_start(state);  // the right size is taken
  CHECK(backend->warm_start().size() == static_cast<size_t>(m.V.rows()));
}
