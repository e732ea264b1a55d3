// The solver's own vertex order (vertex_renumbering.h): neighbours close together whatever the
// file's numbering, and nothing of it visible through the Stylizer.
#include <omp.h>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "cubist/error.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "cubist/subdivide.h"
#include "geometry/vertex_renumbering.h"

using namespace cubist;

namespace {

// The median distance, in the numbering, between the two ends of a face's edges.
double median_edge_span(const Faces& F, const VertexRenumbering& order) {
  std::vector<int> spans;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      spans.push_back(std::abs(order.internal(F(f, k)) - order.internal(F(f, (k + 1) % 3))));
  std::nth_element(spans.begin(), spans.begin() + spans.size() / 2, spans.end());
  return spans[spans.size() / 2];
}

// The mesh with its vertices numbered by a fixed shuffle: shuffled.V.row(new_of[i]) = m.V.row(i).
struct Shuffled {
  TriangleMesh mesh;
  std::vector<int> new_of;
};

Shuffled shuffled(const TriangleMesh& m) {
  Shuffled s;
  s.new_of.resize(m.V.rows());
  std::iota(s.new_of.begin(), s.new_of.end(), 0);
  std::shuffle(s.new_of.begin(), s.new_of.end(), std::mt19937(7));
  s.mesh.V.resize(m.V.rows(), 3);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) s.mesh.V.row(s.new_of[i]) = m.V.row(i);
  s.mesh.F = m.F;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) s.mesh.F(f, k) = s.new_of[m.F(f, k)];
  return s;
}

}  // namespace

TEST_CASE("the spatial order is a permutation that puts a subdivided mesh's neighbours together") {
  const TriangleMesh coarse = blob(2);
  const TriangleMesh m = subdivide_midpoint(coarse.V, coarse.F);  // new vertices appended: far apart
  const VertexRenumbering order = spatial_order(m.V);
  REQUIRE_FALSE(order.identity());
  std::vector<bool> seen(m.V.rows(), false);
  for (int k = 0; k < m.V.rows(); ++k) {
    const int i = order.input(k);
    REQUIRE(i >= 0);
    REQUIRE(i < m.V.rows());
    CHECK_FALSE(seen[i]);
    seen[i] = true;
    CHECK(order.internal(i) == k);
  }
  const double before = median_edge_span(m.F, VertexRenumbering());
  const double after = median_edge_span(m.F, order);
  MESSAGE("median edge span in the numbering: " << before << " as subdivided, " << after << " sorted, of "
                                                << m.V.rows() << " vertices");
  CHECK(after * 10 < before);

  // Rows and faces go there and back unchanged.
  CHECK(order.to_input(order.to_internal(m.V)) == m.V);
  CHECK(order.faces_to_input(order.faces_to_internal(m.F)) == m.F);
  const Faces internal = order.faces_to_internal(m.F);
  const Vertices V = order.to_internal(m.V);
  CHECK(V.row(internal(5, 1)) == m.V.row(m.F(5, 1)));

  // The same order whatever the file's numbering (no two vertices share a cell here).
  const Shuffled s = shuffled(m);
  const VertexRenumbering from_shuffled = spatial_order(s.mesh.V);
  for (int k = 0; k < m.V.rows(); ++k) CHECK(from_shuffled.input(k) == s.new_of[order.input(k)]);

  // Meshes it cannot sort keep their numbering.
  CHECK(spatial_order(Vertices::Zero(1, 3)).identity());
  Vertices not_finite = m.V;
  not_finite(3, 1) = std::nan("");
  CHECK(spatial_order(not_finite).identity());
  Vertices huge = m.V;
  for (Eigen::Index i = 0; i < huge.rows(); ++i) huge(i, 0) = huge(i, 0) > 0 ? 1.5e308 : -1.5e308;
  REQUIRE(huge.allFinite());  // but the bounding box's extent is not
  CHECK(spatial_order(huge).identity());
  Vertices flat = m.V;
  flat.col(2).setZero();
  CHECK_FALSE(spatial_order(flat).identity());
  CHECK_THROWS_AS(VertexRenumbering({0, 0, 1}), InternalError);
}

TEST_CASE("a Stylizer's results do not depend on how the input numbers its vertices") {
  const TriangleMesh m = subdivide_midpoint(blob(2).V, blob(2).F);
  const Shuffled s = shuffled(m);
  const int n = static_cast<int>(m.V.rows());
  auto to_shuffled = [&](const Vertices& rows) {
    Vertices out(rows.rows(), 3);
    for (int i = 0; i < n; ++i) out.row(s.new_of[i]) = rows.row(i);
    return out;
  };
  StylizeOptions options;
  options.max_iterations = 30;
  Stylizer a(m.V, m.F, options), b(s.mesh.V, s.mesh.F, options);
  CHECK(to_shuffled(a.normalised_rest()) == b.normalised_rest());
  CHECK(b.faces() == s.mesh.F);

  // Every per-vertex control in the caller's numbering: pins, lambda, orientations.
  Vertices targets(2, 3);
  targets << m.V.row(3) + Eigen::RowVector3d(0.1, 0, 0), m.V.row(40);
  a.set_pins({3, 40}, targets);
  b.set_pins({s.new_of[3], s.new_of[40]}, targets);
  CHECK(b.pinned() == std::vector<int>{s.new_of[3], s.new_of[40]});
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda(i) = m.V(i, 0) > 0 ? 0.4 : 0.1;
  Eigen::VectorXd lambda_shuffled(n);
  for (int i = 0; i < n; ++i) lambda_shuffled(s.new_of[i]) = lambda(i);
  a.set_lambda(lambda);
  b.set_lambda(lambda_shuffled);
  std::vector<Eigen::Matrix3d> axes(n), axes_shuffled(n);
  for (int i = 0; i < n; ++i) {
    axes[i] = Eigen::AngleAxisd(m.V(i, 1), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    axes_shuffled[s.new_of[i]] = axes[i];
  }
  a.set_vertex_axes(axes);
  b.set_vertex_axes(axes_shuffled);
  a.run();
  b.run();
  CHECK(a.iterations() == b.iterations());
  CHECK(to_shuffled(a.positions()) == b.positions());  // bit for bit
  CHECK(to_shuffled(a.normalised_positions()) == b.normalised_positions());
  CHECK(b.positions().row(s.new_of[3]) == targets.row(0));
  const std::vector<Eigen::Matrix3d> Ra = a.rotations(), Rb = b.rotations();
  for (int i = 0; i < n; ++i) CHECK(Ra[i] == Rb[s.new_of[i]]);
  CHECK(a.energy().total() == b.energy().total());
}

TEST_CASE("errors name the vertex as the caller numbers it") {
  const TriangleMesh m = subdivide_midpoint(blob(1).V, blob(1).F);
  Stylizer s(m.V, m.F, StylizeOptions{});
  auto message_of = [](auto&& call) {
    try {
      call();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message_of([&] { s.set_pins({17, 17}, Vertices::Zero(2, 3)); }) == "vertex 17 is pinned twice");
  const std::string out_of_range = message_of([&] { s.set_pins({-1}, Vertices::Zero(1, 3)); });
  CHECK(out_of_range.find("pinned vertex -1 out of range") == 0);
  std::vector<Eigen::Matrix3d> axes(m.V.rows(), Eigen::Matrix3d::Identity());
  axes[21] *= 2.0;
  CHECK(message_of([&] { s.set_vertex_axes(axes); }) == "the orientation of vertex 21 is not a rotation");
}

// The same bits on any thread count, as on any vertex order.
TEST_CASE("results do not depend on the thread count") {
  const TriangleMesh m = blob(3);
  StylizeOptions options;
  options.max_iterations = 30;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const StylizeResult one = stylize(m.V, m.F, options);
  omp_set_num_threads(2);
  const StylizeResult two = stylize(m.V, m.F, options);
  omp_set_num_threads(before);
  CHECK(one.U == two.U);  // bit for bit
  CHECK(one.energy.total() == two.energy.total());
}

TEST_CASE("a whole solve on 1, 2, 3, 8 and 16 threads, coarse levels and a split solve included: the same bits") {
  const TriangleMesh m = bumpy_sphere(90);  // 48.6k vertices: coarse levels, a factor in four parts
  StylizeOptions options;
  options.max_iterations = 12;
  Vertices expected;
  const int before = omp_get_max_threads();
  for (const int threads : {1, 2, 3, 8, 16}) {
    CAPTURE(threads);
    // StylizeOptions takes up to four threads a core; 16 comes from OpenMP's own setting.
    options.threads = threads <= 8 ? threads : 0;
    omp_set_num_threads(threads);
    Stylizer s(m.V, m.F, options);
    s.run();
    omp_set_num_threads(before);
    CHECK(s.levels().size() > 1);
    if (threads == 1) {
      expected = s.positions();
      continue;
    }
    const bool same_bits = s.positions() == expected;
    CHECK(same_bits);
  }
}
