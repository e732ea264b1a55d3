// Anderson acceleration and the coarse-to-fine solve: the same stylization as DESIGN's plain
// iteration, in fewer iterations, with every control carried through the levels.
#include <doctest/doctest.h>

#include "solver/anderson.h"
#include "cubist/energy.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "solver/global_step.h"
#include "solver/local_step.h"
#include "geometry/polyhedral_style.h"
#include "geometry/vertex_geometry.h"
#include "geometry/vertex_renumbering.h"

using namespace cubist;

namespace {

// The quality bar of a faster solve against the plain iteration run to a tenth of the default
// tolerance: energy within 0.3%, cubeness within 0.005, no more flipped faces.
struct Outcome {
  double energy, cubeness;
  int flipped, iterations;
};

Outcome outcome(const Stylizer& s, const TriangleMesh& m, const StylizeOptions& options) {
  const Vertices U = s.positions();
  return {s.energy().total(), cubeness(U, m.F, options.style.axes, options.style.polyhedron.get()),
          flipped_faces(m.V, U, m.F), s.iterations()};
}

Outcome run(const TriangleMesh& m, const StylizeOptions& options) {
  Stylizer s(m.V, m.F, options);
  s.run();
  return outcome(s, m, options);
}

void check_same_stylization(const Outcome& fast, const Outcome& reference) {
  CHECK(fast.energy == doctest::Approx(reference.energy).epsilon(3e-3));
  CHECK(std::abs(fast.cubeness - reference.cubeness) < 0.005);
  CHECK(fast.flipped <= reference.flipped);
}

StylizeOptions reference_options(StylizeOptions options) {
  options.anderson_history = 0;
  options.coarse_levels = 0;
  options.admm = AdmmParameters{};
  options.admm_per_vertex_area = false;
  options.tolerance = 1e-4;
  options.max_iterations = 5000;
  return options;
}

}  // namespace

TEST_CASE("Anderson acceleration solves a linear fixed point in a few steps") {
  // x <- M x + c with M = diag(0.99, 0.5, -0.9): the plain iteration needs hundreds of steps.
  const Eigen::Vector3d c(1.0, 2.0, 3.0), d(0.99, 0.5, -0.9);
  const Eigen::Vector3d fixed = c.cwiseQuotient(Eigen::Vector3d::Ones() - d);
  AndersonAcceleration anderson(3, 3);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  int steps = 0;
  for (; steps < 50 && (x - fixed).norm() > 1e-9; ++steps) {
    Eigen::Map<Eigen::Vector3d>(anderson.plain_target()) = d.cwiseProduct(x) + c;
    anderson.extrapolate(x.data());
  }
  CHECK(steps < 10);
  anderson.reset();
  CHECK(anderson.columns() == 0);
}

TEST_CASE("plain options are DESIGN's iteration: local step, right-hand side, solve, nothing else") {
  const TriangleMesh m = blob(3);
  StylizeOptions options = StylizeOptions::plain();
  options.max_iterations = 12;
  Stylizer s(m.V, m.F, options);
  s.run();
  // The same iteration written out from its parts, on the vertices in the solver's order.
  const VertexRenumbering order = spatial_order(m.V);
  REQUIRE_FALSE(order.identity());
  const Vertices V = order.to_internal(s.normalised_rest());
  const Faces F = order.faces_to_internal(m.F);
  const FaceWeights C = cotangent_weights(V, F);
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(V.rows()), F, C);
  const LocalStepData data = local_step_data(V, F, L, options.lambda);
  const RhsGather gather = rhs_gather(V, F, C);
  std::vector<int> pins = pinned_vertices(static_cast<int>(V.rows()), F, C);
  Vertices targets(static_cast<Eigen::Index>(pins.size()), 3);
  for (size_t k = 0; k < pins.size(); ++k) targets.row(static_cast<Eigen::Index>(k)) = V.row(pins[k]);
  GlobalSolver solver(L, pins, targets);
  LocalStepBuffers buffers;
  buffers.reset(data, options.admm);
  Vertices U = V, b(V.rows(), 3);
  for (int k = 0; k < 12; ++k) {
    local_step(data, U, options.admm, buffers);
    arap_rhs(gather, buffers.rotations, b);
    solver.solve(b, U, V);
  }
  CHECK(s.normalised_positions() == order.to_input(U));  // bit for bit
  for (const IterationRecord& r : s.history()) {
    CHECK_FALSE(r.accelerated);
    CHECK_FALSE(r.rejected);
    CHECK(r.level == 0);
  }
  CHECK(s.levels().size() == 1);
}

TEST_CASE("Anderson: kept iterates lower the energy, and the run ends where the plain one does") {
  for (const TriangleMesh& m : {blob(3), bumpy_sphere(20)}) {
    StylizeOptions options;
    options.coarse_levels = 0;
    Stylizer s(m.V, m.F, options);
    s.run();
    CHECK(s.converged());
    int accelerated = 0;
    for (size_t k = 1; k < s.history().size(); ++k)
      if (s.history()[k].accelerated) {
        ++accelerated;
        CHECK(s.history()[k].energy < s.history()[k - 1].energy);
      }
    CHECK(accelerated > 0);
    const Outcome fast = outcome(s, m, options);
    StylizeOptions plain_options = StylizeOptions::plain();
    plain_options.weights = options.weights;  // the same energy, only the iteration differs
    const Outcome plain = run(m, plain_options);
    MESSAGE("Anderson: " << fast.iterations << " iterations to energy " << fast.energy << ", plain "
                         << plain.iterations << " to " << plain.energy);
    CHECK(fast.iterations < plain.iterations);
    // Within the resolution of the stopping rule: plain runs stopped at reldV < 1e-3 end 5e-4 (bunny)
    // to 1.5e-3 (rockerArm) above the energy they converge to.
    CHECK(fast.energy <= plain.energy * (1.0 + 5e-4));
    check_same_stylization(fast, run(m, reference_options(options)));
  }
}

TEST_CASE("coarse to fine: the same stylization as the plain iteration to 1e-4") {
  const TriangleMesh m = bumpy_sphere(32);  // 6146 vertices, detail no coarse level holds
  StylizeOptions options;
  options.coarse_levels = 1;
  Stylizer s(m.V, m.F, options);
  s.run();
  const std::vector<LevelSummary> levels = s.levels();
  REQUIRE(levels.size() == 2);
  CHECK(levels[0].level == 1);
  CHECK(levels[0].vertices < m.V.rows() / 4);
  CHECK(levels[1].vertices == m.V.rows());
  CHECK(levels[0].iterations + levels[1].iterations == s.iterations());
  CHECK(levels[1].stop == StopReason::reldV);
  CHECK(s.history().front().level == 1);
  CHECK(s.history().back().level == 0);
  const Outcome fast = outcome(s, m, options), reference = run(m, reference_options(options));
  MESSAGE("coarse to fine: " << levels[0].iterations << " + " << levels[1].iterations
                             << " iterations, energy " << fast.energy << " against " << reference.energy
                             << " (plain, 1e-4, " << reference.iterations << " iterations)");
  check_same_stylization(fast, reference);
}

TEST_CASE("coarse to fine: per-vertex lambda, orientations, pins, axis weights and styles carry through") {
  const TriangleMesh m = bumpy_sphere(32);
  const int n = static_cast<int>(m.V.rows());
  struct Case {
    std::string name;
    StylizeOptions options;
    std::function<void(Stylizer&)> controls;
  };
  std::vector<Case> cases;
  Eigen::VectorXd lambda = Eigen::VectorXd::Constant(n, 0.4);
  for (int i = 0; i < n; ++i)
    if (m.V(i, 0) < 0.0) lambda(i) = 0.0;
  cases.push_back({"per-vertex lambda", {}, [lambda](Stylizer& s) { s.set_lambda(lambda); }});
  std::vector<Eigen::Matrix3d> axes(n);
  for (int i = 0; i < n; ++i)
    axes[i] = Eigen::AngleAxisd(0.7 * m.V(i, 2), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  cases.push_back({"local orientations", {}, [axes](Stylizer& s) { s.set_vertex_axes(axes); }});
  Vertices targets(2, 3);
  targets << m.V.row(5) * 1.2, m.V.row(n - 7);
  cases.push_back({"pins", {}, [targets, n](Stylizer& s) { s.set_pins({5, n - 7}, targets); }});
  StylizeOptions weighted;
  weighted.style.weights = Eigen::Vector3d(1.0, 1.0, 0.4);
  cases.push_back({"axis weights", weighted, [](Stylizer&) {}});
  StylizeOptions octahedron;
  octahedron.style.polyhedron = named_style("octahedron");
  cases.push_back({"octahedron", octahedron, [](Stylizer&) {}});
  for (Case& c : cases) {
    CAPTURE(c.name);
    // Against the same solve on the input mesh alone: a control the coarse level missed would
    // start the fine level from another shape, and show in the energy and the fit.
    StylizeOptions hierarchical = c.options, flat = c.options;
    hierarchical.coarse_levels = 1;
    flat.coarse_levels = 0;
    Stylizer a(m.V, m.F, hierarchical), b(m.V, m.F, flat);
    c.controls(a);
    c.controls(b);
    a.run();
    b.run();
    REQUIRE(a.levels().size() == 2);
    const Outcome fast = outcome(a, m, hierarchical), reference = outcome(b, m, flat);
    MESSAGE(c.name << ": energy " << fast.energy << " against " << reference.energy << ", fit "
                   << fast.cubeness << " against " << reference.cubeness);
    // Both stop at reldV < 1e-3 short of a converged fit where the iteration is slow (the
    // octahedron: 1.3403 and 1.3244 here; 1.3295 and 1.3262 at 1e-4, the coarse-to-fine one at
    // the lower energy), so the fits may differ by more than the plain-run bar's 0.005.
    CHECK(fast.energy == doctest::Approx(reference.energy).epsilon(1e-2));
    CHECK(std::abs(fast.cubeness - reference.cubeness) < 0.02);
    CHECK(fast.flipped <= reference.flipped);
    if (c.name == "pins") {
      CHECK(a.positions().row(5) == targets.row(0));
      CHECK(a.positions().row(n - 7) == targets.row(1));
    }
    if (c.name == "per-vertex lambda") {  // the lambda-0 half stays far less cubic than the other
      std::vector<Eigen::RowVector3i> halves[2];
      for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        if (std::abs(m.V(m.F(f, 0), 0)) > 0.3) halves[m.V(m.F(f, 0), 0) > 0.0].push_back(m.F.row(f));
      double fit[2];
      for (int h = 0; h < 2; ++h) {
        Faces F(static_cast<Eigen::Index>(halves[h].size()), 3);
        for (size_t f = 0; f < halves[h].size(); ++f) F.row(static_cast<Eigen::Index>(f)) = halves[h][f];
        fit[h] = cubeness(a.positions(), F);
      }
      MESSAGE("per-vertex lambda: cubeness " << fit[0] << " where lambda is 0, " << fit[1] << " where 0.4");
      CHECK(fit[0] > fit[1] + 0.05);
    }
  }
}

TEST_CASE("coarse levels: none below their smallest size, and a control changed mid-run reaches them") {
  const TriangleMesh small = blob(2);
  StylizeOptions options;
  options.coarse_levels = 3;
  Stylizer s(small.V, small.F, options);  // 642 vertices: no coarse level is worth it
  CHECK(s.levels().size() == 1);
  // Automatic: below about 16k vertices Anderson acceleration alone is faster.
  CHECK(Stylizer(small.V, small.F, StylizeOptions{}).levels().size() == 1);
  const TriangleMesh m = bumpy_sphere(32);
  StylizeOptions forced;
  forced.coarse_levels = 1;
  Stylizer a(m.V, m.F, forced);
  CHECK(a.levels().size() == 2);  // 6146 vertices: one level of about 770
  a.step();
  a.set_lambda(0.5);  // reaches the coarse level that is running
  a.run();
  CHECK(a.converged());
  CHECK(a.levels().front().stop != StopReason::running);
}

TEST_CASE("Anderson's history, let go when a run stops, is made again when the caller goes on") {
  const TriangleMesh m = blob(2);
  Stylizer continued(m.V, m.F, StylizeOptions{});
  continued.run();
  REQUIRE(continued.converged());
  const size_t first_run = continued.history().size();
  continued.set_lambda(0.6);
  continued.run();
  CHECK(continued.converged());
  int accelerated = 0;
  for (size_t k = first_run; k < continued.history().size(); ++k)
    accelerated += continued.history()[k].accelerated;
  CHECK(accelerated > 0);
  // The same shape as a run at 0.6 from rest: it started elsewhere, so to the tolerance's order.
  StylizeOptions at_once;
  at_once.lambda = 0.6;
  Stylizer fresh(m.V, m.F, at_once);
  fresh.run();
  const double e_continued = continued.energy().total(), e_fresh = fresh.energy().total();
  MESSAGE("energy continued " << e_continued << ", from rest " << e_fresh);
  CHECK(e_continued == doctest::Approx(e_fresh).epsilon(1e-3));
}
