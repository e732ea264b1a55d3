// The Stylizer: convergence, stepping, frames, options, pins, orientations and placement,
// checked against direct assemblies of the energy.

#include <numbers>
#include <random>

#include <doctest/doctest.h>

#include "geometry/cotmatrix.h"
#include "cubist/energy.h"
#include "cubist/error.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "solver/global_step.h"
#include "solver/local_step.h"
#include "solver_fixtures.h"
#include "geometry/vertex_geometry.h"

using namespace cubist;
using cubist::testing::global_energy;
using cubist::testing::random_rotations;
using cubist::testing::Setup;

TEST_CASE("stylize converges, lowers the energy and makes the blob cubic") {
  const TriangleMesh m = blob(3);
  StylizeOptions options;
  options.lambda = 0.2;
  const StylizeResult result = stylize(m.V, m.F, options);
  CHECK(result.converged);
  REQUIRE(result.history.size() > 2);
  CHECK(result.history.back().energy < result.history.front().energy);
  CHECK(cubeness(result.U, m.F) < cubeness(m.V, m.F) - 0.05);
  CHECK(result.U.allFinite());
}

TEST_CASE("Stylizer: stepping equals running, lambda can change, lambda 0 keeps the shape") {
  const TriangleMesh m = blob(2);
  StylizeOptions options;
  options.max_iterations = 25;
  Stylizer a(m.V, m.F, options);
  a.run();
  Stylizer b(m.V, m.F, options);
  while (!b.finished()) b.step();
  CHECK(a.positions() == b.positions());
  CHECK(b.iterations() == a.iterations());

  // A factorisation released midway is made again by the next step, to the same bits.
  Stylizer released(m.V, m.F, options);
  for (int k = 0; k < 10; ++k) released.step();
  released.release_factorisation();
  released.run();
  CHECK(released.positions() == a.positions());
  CHECK(released.iterations() == a.iterations());

  // A larger lambda from here on cubifies further.
  const double cube_before = cubeness(b.positions(), m.F);
  b.set_lambda(1.0);
  for (int k = 0; k < 40; ++k) b.step();
  CHECK(cubeness(b.positions(), m.F) < cube_before);

  StylizeOptions zero;
  zero.lambda = 0.0;
  const StylizeResult still = stylize(m.V, m.F, zero);
  CHECK((still.U - m.V).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(still.converged);

  Eigen::VectorXd per_vertex = Eigen::VectorXd::Constant(m.V.rows(), 0.2);
  Stylizer c(m.V, m.F, options);
  c.set_lambda(per_vertex);
  c.run();
  CHECK(c.positions() == a.positions());
  CHECK_THROWS_AS(c.set_lambda(Eigen::VectorXd::Constant(3, 0.2)), InputError);
  CHECK_THROWS_AS(c.set_lambda(-1.0), InputError);
}

TEST_CASE("the output sits in the input's frame; unreferenced vertices pass through") {
  TriangleMesh m = blob(2);
  const Eigen::Index n = m.V.rows();
  Vertices V(n + 1, 3);
  V << (m.V * 37.0).rowwise() + Eigen::RowVector3d(100, -5, 2), Eigen::RowVector3d(1e3, 2e3, 3e3);
  // Scale invariance: the same shape, scaled and moved back. DESIGN's iteration keeps it to
  // rounding; the accelerated one to what its energy test can tell apart, since a rounding-level
  // difference can decide whether an extrapolated step is kept.
  for (const bool plain : {true, false}) {
    CAPTURE(plain);
    StylizeOptions options = plain ? StylizeOptions::plain() : StylizeOptions{};
    options.max_iterations = 40;
    const StylizeResult big = stylize(V, m.F, options);
    const StylizeResult small = stylize(m.V, m.F, options);
    CHECK(big.U.row(n) == V.row(n));
    const Vertices expected = (small.U * 37.0).rowwise() + Eigen::RowVector3d(100, -5, 2);
    CHECK((big.U.topRows(n) - expected).cwiseAbs().maxCoeff() < (plain ? 1e-8 : 1e-6) * 37.0);
  }
}

TEST_CASE("degenerate faces produce no NaN") {
  TriangleMesh m = blob(2);
  // Collapse one face to a point and add a sliver.
  const int a = m.F(0, 0), b = m.F(0, 1);
  m.V.row(b) = m.V.row(a);
  Faces F(m.F.rows() + 1, 3);
  F << m.F, Eigen::RowVector3i(m.F(5, 0), m.F(5, 0), m.F(5, 1));
  const StylizeResult result = stylize(m.V, F, StylizeOptions{});
  CHECK(result.U.allFinite());
  CHECK(std::isfinite(result.energy.total()));
}

TEST_CASE("bad options and meshes are refused with InputError") {
  const TriangleMesh m = blob(1);
  StylizeOptions bad;
  bad.lambda = -0.1;
  CHECK_THROWS_AS(Stylizer(m.V, m.F, bad), InputError);
  bad.lambda = std::nan("");
  CHECK_THROWS_AS(Stylizer(m.V, m.F, bad), InputError);
  StylizeOptions bad_tol;
  bad_tol.tolerance = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(Stylizer(m.V, m.F, bad_tol), InputError);
  CHECK_THROWS_AS(Stylizer(m.V, Faces(0, 3)), InputError);
  Vertices nan_V = m.V;
  nan_V(3, 1) = std::nan("");
  CHECK_THROWS_AS(Stylizer(nan_V, m.F), InputError);
}

TEST_CASE("cube orientation: a cube turned 45 degrees about z is what the shape aligns to") {
  const TriangleMesh m = blob(3);
  StylizeOptions turned;
  turned.style.axes = Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const StylizeResult straight = stylize(m.V, m.F, StylizeOptions{});
  const StylizeResult rotated = stylize(m.V, m.F, turned);
  const Eigen::Matrix3d& A = turned.style.axes;
  MESSAGE("cubeness straight run: " << cubeness(straight.U, m.F) << " (coordinate axes), "
                                    << cubeness(straight.U, m.F, A) << " (turned axes); turned run: "
                                    << cubeness(rotated.U, m.F) << ", " << cubeness(rotated.U, m.F, A));
  CHECK(cubeness(rotated.U, m.F, A) < cubeness(rotated.U, m.F) - 0.05);
  CHECK(cubeness(straight.U, m.F) < cubeness(straight.U, m.F, A) - 0.05);
  // About as cubic against its own axes as the straight run is against the coordinate axes.
  CHECK(cubeness(rotated.U, m.F, A) == doctest::Approx(cubeness(straight.U, m.F)).epsilon(0.03));
}

TEST_CASE("per-axis weights scale the cubic term axis by axis") {
  const TriangleMesh m = blob(2);
  StylizeOptions none;
  none.style.weights = Eigen::Vector3d::Zero();
  CHECK((stylize(m.V, m.F, none).U - m.V).cwiseAbs().maxCoeff() < 1e-9);
  StylizeOptions doubled;
  doubled.lambda = 0.1;
  doubled.style.weights = Eigen::Vector3d::Constant(2.0);
  StylizeOptions plain;
  plain.lambda = 0.2;
  CHECK(stylize(m.V, m.F, doubled).energy.total() ==
        doctest::Approx(stylize(m.V, m.F, plain).energy.total()).epsilon(1e-4));
  // Only z weighted: the normals line up with z more than with x.
  StylizeOptions only_z;
  only_z.lambda = 0.6;
  only_z.style.weights = Eigen::Vector3d(0, 0, 1);
  const StylizeResult z = stylize(m.V, m.F, only_z);
  const Vertices N = face_normals(z.U, m.F), N0 = face_normals(m.V, m.F);
  const Eigen::VectorXd A = face_areas(z.U, m.F);
  double l1_z = 0, l1_z_rest = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    l1_z += A(f) * std::abs(N(f, 2));
    l1_z_rest += A(f) * std::abs(N0(f, 2));
  }
  CHECK(l1_z < l1_z_rest);
  StylizeOptions bad;
  bad.style.axes << 1, 0, 0, 0, 1, 0, 0, 0, -1;  // a reflection
  CHECK_THROWS_AS(Stylizer(m.V, m.F, bad), InputError);
}

TEST_CASE("pins: targets are met exactly, other components keep their default pin") {
  const TriangleMesh m = blob(2);
  Stylizer s(m.V, m.F, StylizeOptions{});
  Vertices targets(2, 3);
  targets << m.V.row(3) + Eigen::RowVector3d(0.2, 0, 0), m.V.row(40);
  s.set_pins({3, 40}, targets);
  CHECK(s.pinned().size() == 2);  // one component, both pins are the user's
  s.run();
  const Vertices U = s.positions();
  CHECK(U.row(3) == targets.row(0));
  CHECK(U.row(40) == targets.row(1));
  CHECK(U.allFinite());
  // Moving a target keeps the factorisation and moves the vertex.
  targets.row(0) += Eigen::RowVector3d(0, 0.1, 0);
  s.set_pin_targets(targets);
  for (int k = 0; k < 5; ++k) s.step();
  CHECK(s.positions().row(3) == targets.row(0));
  CHECK_THROWS_AS(s.set_pins({3, 3}, Vertices::Zero(2, 3)), InputError);
  CHECK_THROWS_AS(s.set_pins({static_cast<int>(m.V.rows())}, Vertices::Zero(1, 3)), InputError);
  CHECK_THROWS_AS(s.set_pin_targets(Vertices::Zero(3, 3)), InputError);
}

TEST_CASE("interaction: a coarse proxy follows a dragged pin, the mesh's own iterations finish from its shape") {
  const TriangleMesh m = blob(5);  // 10242 vertices
  StylizeOptions options;
  options.interactive_proxy_vertices = 5000;
  options.coarse_levels = 0;
  const double diagonal = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  int far = 0;
  (m.V.rowwise() - m.V.row(0)).rowwise().squaredNorm().maxCoeff(&far);
  Vertices targets(2, 3);
  targets << m.V.row(0), m.V.row(far);
  Stylizer s(m.V, m.F, options);
  s.set_pins({0, far}, targets);
  s.run();
  const Vertices before = s.positions();

  s.set_interactive(true);
  const Eigen::RowVector3d offset(0.15 * diagonal, 0, 0);
  targets.row(0) += offset;
  s.set_pin_targets(targets);
  CHECK_FALSE(s.finished());
  CHECK(s.step().level == 1);  // the proxy's iteration
  Vertices shown = s.positions();
  CHECK((shown.row(0) - targets.row(0)).norm() < 1e-12 * diagonal);
  CHECK(shown.allFinite());
  // Carried by the proxy: the vertices around the dragged pin moved with it, the far pin's did not.
  int followed = 0, near = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if ((m.V.row(v) - m.V.row(0)).norm() < 0.05 * diagonal) {
      ++near;
      followed += (shown.row(v) - before.row(v)).dot(offset) > 0.5 * offset.squaredNorm();
    }
  CHECK(near > 5);
  CHECK(followed == near);
  CHECK((shown.row(far) - targets.row(1)).norm() < 1e-12 * diagonal);
  int proxy_steps = 1;
  while (!s.finished() && proxy_steps < 2000) s.step(), ++proxy_steps;
  CHECK(s.finished());  // the proxy converged on the held targets

  // Released: the mesh's own iterations go on from the proxy's shape and converge to what a cold
  // solve with the same pins reaches.
  s.set_interactive(false);
  CHECK_FALSE(s.finished());
  CHECK(s.step().level == 0);
  s.run();
  CHECK(s.converged());
  CHECK((s.positions().row(0) - targets.row(0)).norm() < 1e-12 * diagonal);
  Stylizer cold(m.V, m.F, options);
  cold.set_pins({0, far}, targets);
  cold.run();
  const double warm_energy = s.history().back().energy, cold_energy = cold.history().back().energy;
  MESSAGE("energy after the drag " << warm_energy << ", cold " << cold_energy << " (proxy steps " << proxy_steps << ")");
  CHECK(std::abs(warm_energy - cold_energy) < 0.01 * cold_energy);

  // Below the size: the mesh iterates as it is.
  options.interactive_proxy_vertices = 20000;
  Stylizer small(m.V, m.F, options);
  small.set_interactive(true);
  CHECK(small.step().level == 0);
}

TEST_CASE("local orientations: the same axes at every vertex are the global orientation") {
  const TriangleMesh m = blob(2);
  StylizeOptions turned;
  turned.max_iterations = 40;
  turned.style.axes = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  Stylizer global(m.V, m.F, turned);
  global.run();
  StylizeOptions plain;
  plain.max_iterations = 40;
  Stylizer local(m.V, m.F, plain);
  local.set_vertex_axes(std::vector<Eigen::Matrix3d>(m.V.rows(), turned.style.axes));
  local.run();
  CHECK(local.positions() == global.positions());  // bit for bit
  CHECK(local.energy().total() == doctest::Approx(global.energy().total()).epsilon(1e-12));
  // Half the vertices turned 45 degrees about z: each half's faces move toward its own cube.
  const TriangleMesh fine = blob(3);
  const Eigen::Matrix3d turned_z =
      Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Matrix3d> halves(fine.V.rows(), Eigen::Matrix3d::Identity());
  for (Eigen::Index i = 0; i < fine.V.rows(); ++i)
    if (fine.V(i, 0) > 0.0) halves[i] = turned_z;
  Stylizer split(fine.V, fine.F, StylizeOptions{});
  split.set_vertex_axes(halves);
  split.run();
  const Vertices U = split.positions();
  std::vector<Eigen::RowVector3i> right_rows, left_rows;
  for (Eigen::Index f = 0; f < fine.F.rows(); ++f) {
    const double x = fine.V(fine.F(f, 0), 0) + fine.V(fine.F(f, 1), 0) + fine.V(fine.F(f, 2), 0);
    if (x > 0.9) right_rows.push_back(fine.F.row(f));
    if (x < -0.9) left_rows.push_back(fine.F.row(f));
  }
  auto to_faces = [](const std::vector<Eigen::RowVector3i>& rows) {
    Faces F(static_cast<Eigen::Index>(rows.size()), 3);
    for (size_t k = 0; k < rows.size(); ++k) F.row(static_cast<Eigen::Index>(k)) = rows[k];
    return F;
  };
  const Faces right = to_faces(right_rows), left = to_faces(left_rows);
  // Gain in cubeness against each cube (rest minus result; larger is more aligned).
  auto gain = [&](const Faces& F, const Eigen::Matrix3d& A) {
    return cubeness(fine.V, F, A) - cubeness(U, F, A);
  };
  MESSAGE("right half gains " << gain(right, turned_z) << " against its turned cube, "
                              << gain(right, Eigen::Matrix3d::Identity())
                              << " against the straight one; left half "
                              << gain(left, Eigen::Matrix3d::Identity()) << " and " << gain(left, turned_z));
  CHECK(gain(right, turned_z) > gain(right, Eigen::Matrix3d::Identity()));
  CHECK(gain(left, Eigen::Matrix3d::Identity()) > gain(left, turned_z));
  CHECK_THROWS_AS(split.set_vertex_axes(std::vector<Eigen::Matrix3d>(3, Eigen::Matrix3d::Identity())),
                  InputError);
}

TEST_CASE(
    "placement: centroid keeps the input's centroid, bottom its lowest point, pin its pins; energy "
    "unchanged") {
  const TriangleMesh m = blob(3);
  const double diagonal = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  StylizeOptions options;
  options.lambda = 0.6;
  options.style.weights = Eigen::Vector3d(0, 0, 1);  // pulls the shape around, as spot turned 27 degrees
  options.max_iterations = 60;
  auto run = [&](StylizeOptions::Anchor anchor) {
    StylizeOptions o = options;
    o.anchor = anchor;
    return stylize(m.V, m.F, o);
  };
  const StylizeResult centroid = run(StylizeOptions::Anchor::automatic);
  const StylizeResult pin = run(StylizeOptions::Anchor::pin);
  const StylizeResult bottom = run(StylizeOptions::Anchor::bottom);
  const Eigen::RowVector3d rest = area_weighted_centroid(m.V, m.F);
  CHECK((area_weighted_centroid(centroid.U, m.F) - rest).norm() < 1e-9 * diagonal);
  const double drift = (area_weighted_centroid(pin.U, m.F) - rest).norm() / diagonal;
  MESSAGE("pinned at one vertex, the centroid moved " << drift << " of the diagonal");
  CHECK(drift > 1e-3);
  CHECK(bottom.U.col(1).minCoeff() == doctest::Approx(m.V.col(1).minCoeff()).epsilon(1e-12));
  const Eigen::RowVector3d over = area_weighted_centroid(bottom.U, m.F);
  CHECK(std::abs(over(0) - rest(0)) < 1e-9 * diagonal);
  CHECK(std::abs(over(2) - rest(2)) < 1e-9 * diagonal);
  // A translation of one solve: the same shape, the same energy bit for bit.
  CHECK(centroid.energy.total() == pin.energy.total());
  const Eigen::RowVector3d offset = centroid.U.row(0) - pin.U.row(0);
  CHECK(((centroid.U.rowwise() - offset) - pin.U).cwiseAbs().maxCoeff() < 1e-12 * diagonal);
  // The user's pins: the piece they are on stays where they hold it (automatic is centroid,
  // per piece), and they end exactly at their targets.
  Stylizer s(m.V, m.F, options);
  Vertices targets = m.V.row(5);
  targets(0, 0) += 0.1;
  s.set_pins({5}, targets);
  CHECK(s.anchor() == StylizeOptions::Anchor::centroid);
  s.run();
  CHECK(s.positions().row(5) == targets.row(0));
  CHECK(StylizeOptions::plain().anchor == StylizeOptions::Anchor::pin);
}

TEST_CASE("placement of pieces: each keeps its own centroid, a pinned one its pins, whole the model's") {
  // A body and an eye touching it: placed apart, the eye stays in the head (issue 25: a duck's
  // eyes popped out, a helmet's parts flew apart when each piece grew around a pin of its own).
  const TriangleMesh body = icosphere(3), eye = icosphere(2);
  Vertices V(body.V.rows() + eye.V.rows(), 3);
  V.topRows(body.V.rows()) = body.V;
  V.bottomRows(eye.V.rows()) = (0.2 * eye.V).rowwise() + Eigen::RowVector3d(0.0, 0.95, 0.3);
  Faces F(body.F.rows() + eye.F.rows(), 3);
  F.topRows(body.F.rows()) = body.F;
  F.bottomRows(eye.F.rows()) = eye.F.array() + static_cast<int>(body.V.rows());
  const Pieces pieces = connected_pieces(static_cast<int>(V.rows()), F);
  REQUIRE(pieces.count == 2);
  const Vertices rest = piece_centroids(V, F, pieces);
  StylizeOptions options;
  options.lambda = 0.5;
  const auto moved = [&](const Vertices& U) { return (piece_centroids(U, F, pieces) - rest).rowwise().norm().eval(); };
  const StylizeResult apart = stylize(V, F, options);
  CHECK(moved(apart.U).maxCoeff() < 1e-9);
  options.anchor = StylizeOptions::Anchor::pin;
  const StylizeResult pinned = stylize(V, F, options);
  MESSAGE("each piece at a pin of its own: the eye's centroid moved " << moved(pinned.U)(1));
  CHECK(moved(pinned.U)(1) > 1e-3);
  options.anchor = StylizeOptions::Anchor::whole;
  const StylizeResult whole = stylize(V, F, options);
  CHECK((area_weighted_centroid(whole.U, F) - area_weighted_centroid(V, F)).norm() < 1e-9);
  // The same solve placed three ways: the energy bit for bit.
  CHECK(apart.energy.total() == pinned.energy.total());
  CHECK(apart.energy.total() == whole.energy.total());
  // A user pin on the eye: the eye is held by it, the body keeps its centroid.
  options.anchor = StylizeOptions::Anchor::automatic;
  Stylizer s(V, F, options);
  const int on_eye = static_cast<int>(body.V.rows()) + 7;
  Vertices target = V.row(on_eye);
  target(0, 2) += 0.05;
  s.set_pins({on_eye}, target);
  s.run();
  const Vertices U = s.positions();
  CHECK(U.row(on_eye) == target.row(0));
  CHECK(moved(U)(0) < 1e-9);
}
