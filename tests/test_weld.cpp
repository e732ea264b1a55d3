// Welding vertices that share a position: soups and seams become one surface for the solve, and
// every copy gets its vertex's solved position.
#include <doctest/doctest.h>

#include <random>

#include "cubist/error.h"
#include "cubist/mesh_stylizer.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "cubist/weld.h"
#include "geometry/vertex_geometry.h"

using namespace cubist;

namespace {

// Every triangle with its own three vertices, as STL stores a mesh.
TriangleMesh soup(const TriangleMesh& m) {
  TriangleMesh out{Vertices(3 * m.F.rows(), 3), Faces(m.F.rows(), 3)};
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      out.V.row(3 * f + k) = m.V.row(m.F(f, k));
      out.F(f, k) = static_cast<int>(3 * f + k);
    }
  return out;
}

double diagonal(const Vertices& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

}  // namespace

TEST_CASE("weld: a soup becomes the indexed mesh it came from, in the order of first copies") {
  const TriangleMesh sphere = icosphere(2);
  const TriangleMesh s = soup(sphere);
  for (const double tolerance : {0.0, weld_tolerance(s.V, s.F)}) {
    CAPTURE(tolerance);
    const Weld w = weld_vertices(s.V, s.F, tolerance);
    CHECK(w.V.rows() == sphere.V.rows());
    CHECK(w.merged == s.V.rows() - sphere.V.rows());
    CHECK(w.collapsed_faces == 0);
    CHECK(w.components == 1);
    CHECK(w.F.rows() == sphere.F.rows());
    // The same triangles over the same positions.
    for (Eigen::Index f = 0; f < w.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) CHECK(w.V.row(w.F(f, k)) == sphere.V.row(sphere.F(f, k)));
    CHECK(w.scatter(w.V) == s.V);
    for (size_t k = 0; k < w.first_copy.size(); ++k) {
      CHECK(w.of_input[w.first_copy[k]] == static_cast<int>(k));
      if (k > 0) CHECK(w.first_copy[k] > w.first_copy[k - 1]);
    }
  }
  const Weld none = weld_vertices(s.V, s.F, 0.0, false);
  CHECK(none.merged == 0);
  CHECK(none.V == s.V);
  CHECK(none.components == s.F.rows());
}

TEST_CASE("weld: within the tolerance only, collapsed faces left out, copies' values averaged") {
  Vertices V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1e-7, 0, 0, 0, 0, 1e-3;
  Faces F(3, 3);
  F << 0, 1, 2, 3, 1, 2, 0, 3, 4;  // the third face joins 0 and 3, which weld into one
  const Weld exact = weld_vertices(V, F, 0.0);
  CHECK(exact.merged == 0);
  const Weld near = weld_vertices(V, F, 1e-6);
  CHECK(near.merged == 1);
  CHECK(near.of_input == std::vector<int>{0, 1, 2, 0, 3});
  CHECK(near.collapsed_faces == 1);
  CHECK(near.F.rows() == 2);
  CHECK(near.V.row(0) == V.row(0));  // the first copy's position
  Eigen::VectorXd values(5);
  values << 1, 2, 3, 5, 7;
  const Eigen::VectorXd mean = near.mean_over_copies(values);
  CHECK(mean(0) == 3.0);
  CHECK(mean(3) == 7.0);
  CHECK_THROWS_AS(weld_vertices(V, F, -1.0), InputError);
  CHECK(weld_tolerance(V, F) == doctest::Approx(1e-6 * std::sqrt(2.0 + 1e-6)).epsilon(1e-12).scale(0.0));
  Vertices huge(3, 3);
  huge << -1e308, 0, 0, 1e308, 0, 0, 0, 1, 0;
  CHECK(weld_tolerance(huge, Faces{{0, 1, 2}}) == 0.0);  // a box no double holds: exact copies only
}

TEST_CASE("weld: a vertex no face uses neither sets the tolerance nor takes part") {
  // A unit sphere beside a stray vertex far away: the tolerance is the sphere's, nothing of it
  // collapses, and the stray vertex (at 3e5, or at 1e300 where a grid cell would overflow) stays
  // one of its own.
  const TriangleMesh sphere = icosphere(3);
  for (const double far : {3e5, 1e300}) {
    CAPTURE(far);
    Vertices V(sphere.V.rows() + 1, 3);
    V.topRows(sphere.V.rows()) = sphere.V;
    V.row(sphere.V.rows()) << far, 0, 0;
    const double tolerance = weld_tolerance(V, sphere.F);
    CHECK(tolerance == weld_tolerance(sphere.V, sphere.F));
    const Weld w = weld_vertices(V, sphere.F, tolerance);
    CHECK(w.collapsed_faces == 0);
    CHECK(w.merged == 0);
    CHECK(w.F.rows() == sphere.F.rows());
    CHECK(w.V.rows() == V.rows());
    CHECK(w.V.row(w.of_input.back()) == V.row(V.rows() - 1));
    CHECK(w.scatter(w.V) == V);
  }
}

TEST_CASE("weld: a sphere split along a seam stylizes as the whole one, and its copies stay together") {
  // A seam: every vertex with x > 0 near y = 0 duplicated for the faces on one side, as UV seams are.
  const TriangleMesh sphere = icosphere(3);
  TriangleMesh split = sphere;
  std::vector<int> copy(sphere.V.rows(), -1);
  for (Eigen::Index f = 0; f < split.F.rows(); ++f) {
    Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 3; ++k) centre += sphere.V.row(sphere.F(f, k)) / 3.0;
    if (centre(1) <= 0.0 || centre(0) <= 0.0) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = sphere.F(f, k);
      if (std::abs(sphere.V(v, 1)) > 0.2) continue;
      if (copy[v] < 0) {
        copy[v] = static_cast<int>(split.V.rows());
        split.V.conservativeResize(split.V.rows() + 1, 3);
        split.V.row(copy[v]) = sphere.V.row(v);
      }
      split.F(f, k) = copy[v];
    }
  }
  const int copies = static_cast<int>(split.V.rows() - sphere.V.rows());
  REQUIRE(copies > 10);
  const Weld w = weld_vertices(split.V, split.F, weld_tolerance(split.V, split.F));
  CHECK(w.merged == copies);
  CHECK(w.V == sphere.V);  // the first copies come first, in the sphere's own order
  CHECK(w.F == sphere.F);
  const StylizeResult welded = stylize(w.V, w.F);
  const Vertices U = w.scatter(welded.U);
  for (int v = 0; v < sphere.V.rows(); ++v)
    if (copy[v] >= 0) CHECK(U.row(v) == U.row(copy[v]));
  CHECK(welded.U == stylize(sphere.V, sphere.F).U);  // bit for bit: the same mesh
  // Unwelded, the two sides of the seam pull apart.
  const StylizeResult torn = stylize(split.V, split.F);
  double gap = 0.0;
  for (int v = 0; v < sphere.V.rows(); ++v)
    if (copy[v] >= 0) gap = std::max(gap, (torn.U.row(v) - torn.U.row(copy[v])).norm());
  MESSAGE("unwelded seam opens by " << gap / diagonal(sphere.V) << " of the diagonal");
  CHECK(gap > 1e-3 * diagonal(sphere.V));
}

TEST_CASE(
    "weld: in a dense cloud every vertex joins a first copy within the tolerance, and no first copy lies "
    "within it of an earlier one") {
  // Points in clusters a little wider than the tolerance: cells hold several welded vertices,
  // many points have more than one candidate, and the table's probes collide.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> centre(-1.0, 1.0), offset(-0.004, 0.004);
  const int clusters = 400, per_cluster = 8;
  Vertices V(clusters * per_cluster, 3);
  for (int c = 0; c < clusters; ++c) {
    const Eigen::RowVector3d at(centre(rng), centre(rng), centre(rng));
    for (int k = 0; k < per_cluster; ++k)
      V.row(c * per_cluster + k) = at + Eigen::RowVector3d(offset(rng), offset(rng), offset(rng));
  }
  const Faces F = Faces::Zero(0, 3);
  const double tolerance = 0.005;
  const Weld w = weld_vertices(V, F, tolerance);
  REQUIRE(w.of_input.size() == static_cast<size_t>(V.rows()));
  CHECK(w.merged > 0);
  CHECK(w.merged == V.rows() - static_cast<Eigen::Index>(w.first_copy.size()));
  for (size_t k = 0; k < w.first_copy.size(); ++k) {
    CHECK(w.of_input[w.first_copy[k]] == static_cast<int>(k));
    if (k > 0) CHECK(w.first_copy[k - 1] < w.first_copy[k]);
  }
  int far = 0, close_pairs = 0;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const int joined = w.first_copy[w.of_input[v]];
    far += joined > v || (V.row(joined) - V.row(v)).norm() > tolerance;
  }
  for (size_t a = 0; a < w.first_copy.size(); ++a)
    for (size_t b = 0; b < a; ++b)
      close_pairs += (V.row(w.first_copy[a]) - V.row(w.first_copy[b])).norm() <= tolerance;
  CHECK(far == 0);
  CHECK(close_pairs == 0);
}

TEST_CASE("stylize_mesh: a soup is stylized as the surface it came from, every copy at its vertex") {
  const TriangleMesh blob = sample_mesh("blob", 2);  // coarse: refined, the same way both times
  const TriangleMesh s = soup(blob);
  StylizeOptions options;
  options.threads = 1;
  const StylizeResult indexed = stylize_mesh(blob.V, blob.F, options);
  const StylizeResult souped = stylize_mesh(s.V, s.F, options);
  // The soup welds into the blob's vertex order: the same solve, bit for bit, then scattered.
  for (Eigen::Index f = 0; f < blob.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) CHECK(souped.U.row(3 * f + k) == indexed.U.row(blob.F(f, k)));
  CHECK(souped.history.size() == indexed.history.size());
  // Summed in the order of the soup's first copies, not the blob's.
  CHECK(souped.energy.total() == doctest::Approx(indexed.energy.total()).epsilon(1e-12));
  // Unwelded, each triangle is a piece of its own: copies of one position end far apart.
  const StylizeResult apart = stylize_mesh(s.V, s.F, options, {}, {.weld = false});
  double widest = 0.0;
  for (Eigen::Index f = 0; f < blob.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      widest = std::max(widest, (apart.U.row(3 * f + k) - indexed.U.row(blob.F(f, k))).norm());
  CHECK(widest > 1e-3 * diagonal(blob.V));
}

TEST_CASE("MeshStylizer: controls per input vertex, summary and warnings of the input") {
  const TriangleMesh blob = sample_mesh("blob", 3);  // fine enough to be solved as it is
  const TriangleMesh s = soup(blob);
  PreparedMesh prepared(s.V, s.F);
  CHECK(prepared.summary().merged == s.V.rows() - blob.V.rows());
  CHECK(prepared.summary().pieces == 1);
  CHECK(prepared.summary().non_manifold_edges == 0);
  CHECK(prepared.summary().refinement_levels == 0);
  CHECK(prepared.summary().warnings.empty());
  CHECK(prepared.solved().V.rows() == blob.V.rows());

  // A per-vertex lambda and pins given per copy: copies of one vertex average and agree.
  VertexControls controls;
  controls.lambda = Eigen::VectorXd::Constant(s.V.rows(), 0.3);
  controls.pins = {0, 3 * 5 + 1};
  controls.targets = Vertices(2, 3);
  controls.targets.row(0) = s.V.row(0);
  controls.targets.row(1) = s.V.row(3 * 5 + 1) + Eigen::RowVector3d(0, 0.05, 0);
  MeshStylizer m(std::move(prepared), {}, controls);
  m.run();
  const Vertices U = m.positions();
  CHECK(U.rows() == s.V.rows());
  CHECK((U.row(3 * 5 + 1) - controls.targets.row(1)).norm() < 1e-9);
  CHECK(m.pinned().size() == 2);
  // Two copies of one vertex pinned to different places cannot both hold.
  int other = -1;
  for (Eigen::Index v = 1; v < s.V.rows() && other < 0; ++v)
    if (s.V.row(v) == s.V.row(0)) other = static_cast<int>(v);
  REQUIRE(other > 0);
  Vertices two(2, 3);
  two.row(0) = s.V.row(0);
  two.row(1) = s.V.row(0) + Eigen::RowVector3d(0.1, 0, 0);
  CHECK_THROWS_AS(m.set_pins({0, other}, two), InputError);
  CHECK_THROWS_AS(m.set_lambda(Eigen::VectorXd::Constant(blob.V.rows(), 0.3)), InputError);

  // Two blobs sharing one edge's worth of faces: a non-manifold edge and two pieces are reported.
  TriangleMesh pair{Vertices(2 * blob.V.rows(), 3), Faces(2 * blob.F.rows() + 1, 3)};
  pair.V << blob.V, blob.V.rowwise() + Eigen::RowVector3d(3, 0, 0);
  pair.F << blob.F, blob.F.array() + static_cast<int>(blob.V.rows()), Eigen::RowVector3i(blob.F(0, 0), blob.F(0, 1), blob.F(1, 2));
  const PreparedMesh odd(pair.V, pair.F);
  CHECK(odd.summary().non_manifold_edges >= 1);
  CHECK(odd.summary().warnings.size() >= 1);
  const MeshStylizer pieces(pair.V, pair.F.topRows(2 * blob.F.rows()));
  CHECK(pieces.summary().pieces == 2);
  REQUIRE(pieces.summary().warnings.size() == 1);
  CHECK(pieces.summary().warnings[0].find("2 pieces") == 0);
}

TEST_CASE("MeshStylizer: a coarse box is solved on a refinement and stays a box") {
  Vertices V(8, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  Faces F(12, 3);
  F << 0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  MeshStylizer refined(V, F);
  CHECK(refined.summary().refinement_levels > 0);
  CHECK(refined.summary().solved_vertices > 1000);
  refined.run();
  CHECK(refined.positions().rows() == 8);
  // Solved as it is, it is less of a box than it was; the warning says why and what to do.
  MeshStylizer as_is(V, F, {}, {}, {.refine = 0});
  REQUIRE(as_is.summary().warnings.size() == 1);
  CHECK(as_is.summary().warnings[0].find("coarse") != std::string::npos);
  CHECK_THROWS_AS(PreparedMesh(V, F, {.refine = 6}), InputError);
  CHECK_THROWS_AS(PreparedMesh(V, F, {.weld_fraction = 0.5}), InputError);
}
