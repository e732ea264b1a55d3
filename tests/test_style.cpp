// Polyhedral styles: the polyhedron built from face directions, the exact proximal operator of
// its support function against an independent brute force, and whole runs that take its shape.
#include <numbers>
#include <random>

#include <Eigen/Dense>
#include <doctest/doctest.h>

#include "solver/admm.h"
#include "cubist/error.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "geometry/polyhedral_style.h"
#include "geometry/vertex_geometry.h"

using namespace cubist;

namespace {

Eigen::Vector3d gaussian3(std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  return {g(rng), g(rng), g(rng)};
}

std::vector<StylePlane> all_planes(const PolyhedralStyle& P) {
  std::vector<StylePlane> planes;
  for (std::size_t k = 0; k < P.directions().size(); ++k) {
    planes.push_back({P.directions()[k], P.distances()[k]});
    planes.push_back({-P.directions()[k], P.distances()[k]});
  }
  return planes;
}

// The nearest point of t P by enumerating every set of at most three active planes: project x
// onto their common affine set, keep the feasible projections, take the nearest. Knows nothing
// of faces or edges, so it checks the construction as well as the projection.
Eigen::Vector3d brute_force_projection(const PolyhedralStyle& P, const Eigen::Vector3d& x, double t) {
  const std::vector<StylePlane> planes = all_planes(P);
  const int m = static_cast<int>(planes.size());
  auto feasible = [&](const Eigen::Vector3d& y) {
    for (const StylePlane& p : planes)
      if (p.normal.dot(y) > t * p.distance + 1e-12) return false;
    return true;
  };
  Eigen::Vector3d best = Eigen::Vector3d::Constant(std::nan(""));
  double best_d = std::numeric_limits<double>::infinity();
  auto consider = [&](const std::vector<int>& active) {
    Eigen::Vector3d y = x;
    if (!active.empty()) {
      Eigen::MatrixXd N(active.size(), 3);
      Eigen::VectorXd h(active.size());
      for (std::size_t k = 0; k < active.size(); ++k) {
        N.row(k) = planes[active[k]].normal.transpose();
        h(k) = t * planes[active[k]].distance;
      }
      const Eigen::MatrixXd G = N * N.transpose();
      if (std::abs(G.determinant()) < 1e-10) return;
      y = x - N.transpose() * G.ldlt().solve(N * x - h);
    }
    if (feasible(y) && (y - x).norm() < best_d) {
      best_d = (y - x).norm();
      best = y;
    }
  };
  consider({});
  for (int a = 0; a < m; ++a) {
    consider({a});
    for (int b = a + 1; b < m; ++b) {
      consider({a, b});
      for (int c = b + 1; c < m; ++c) consider({a, b, c});
    }
  }
  return best;
}

double prox_objective(const PolyhedralStyle& P, const Eigen::Vector3d& z, const Eigen::Vector3d& x,
                      double t) {
  return 0.5 * (z - x).squaredNorm() + t * P.support(z);
}

Eigen::Vector3d prox(const PolyhedralStyle& P, const Eigen::Vector3d& x, double t) {
  return to_eigen(polyhedral_shrink(P, from_eigen(x), t));
}

PolyhedralStyle irregular_style() {
  // Five skew directions, unequal distances: some faces are pentagons, some quadrilaterals.
  return PolyhedralStyle("irregular", {{1, 0.2, 0}, {0.1, 1, 0.3}, {0, 0.2, 1}, {1, 1, 0.4}, {-0.6, 1, 1.2}},
                         {1.0, 0.8, 1.3, 1.6, 1.5});
}

}  // namespace

TEST_CASE("the style polyhedra have the faces, edges and vertices of their solids") {
  const auto octahedron = named_style("octahedron");
  CHECK(octahedron->faces().size() == 8);
  CHECK(octahedron->edges().size() == 12);
  CHECK(octahedron->vertices().size() == 6);
  CHECK(octahedron->max_sides() == 3);
  const auto dodecahedron = named_style("dodecahedron");
  CHECK(dodecahedron->faces().size() == 12);
  CHECK(dodecahedron->edges().size() == 30);
  CHECK(dodecahedron->vertices().size() == 20);
  CHECK(dodecahedron->max_sides() == 5);
  const PolyhedralStyle box("box", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {1, 2, 3});
  CHECK(box.faces().size() == 6);
  CHECK(box.edges().size() == 12);
  CHECK(box.vertices().size() == 8);
  CHECK(named_style("cube") == nullptr);  // handled in closed form

  // h_P is 1 at a face normal of a polyhedron whose faces touch the unit sphere, larger elsewhere.
  for (const auto& P : {octahedron, dodecahedron})
    for (const Eigen::Vector3d& d : P->directions()) {
      CHECK(P->support(d) == doctest::Approx(1.0));
      CHECK(P->support(-d) == doctest::Approx(1.0));
    }
  CHECK(octahedron->support(Eigen::Vector3d::UnitX()) == doctest::Approx(std::sqrt(3.0)));
  // The dodecahedron's circumradius over its inradius.
  const Eigen::Vector3d vertex_direction = dodecahedron->vertices()[0].normalized();
  CHECK(dodecahedron->support(vertex_direction) == doctest::Approx(1.2584).epsilon(1e-4));
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d n = gaussian3(rng, 1.0).normalized();
    CHECK(octahedron->support(n) >= 1.0 - 1e-12);
    CHECK(dodecahedron->support(n) >= 1.0 - 1e-12);
  }
}

TEST_CASE("the z-step of a style is the exact proximal operator of t h_P") {
  std::mt19937 rng(5);
  const std::vector<std::shared_ptr<const PolyhedralStyle>> styles{
      named_style("octahedron"), named_style("dodecahedron"),
      std::make_shared<PolyhedralStyle>(irregular_style()),
      std::make_shared<PolyhedralStyle>("box", std::vector<Eigen::Vector3d>{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                                        std::vector<double>{0.5, 1.0, 2.0})};
  int outside = 0;
  for (const auto& P : styles) {
    CAPTURE(P->name());
    for (double t : {0.0, 0.05, 0.4, 1.0, 3.0}) {
      for (int k = 0; k < 300; ++k) {
        const Eigen::Vector3d x = gaussian3(rng, k % 3 == 0 ? 0.3 : 2.0);
        const Eigen::Vector3d y = x - prox(*P, x, t);
        const Eigen::Vector3d expected = brute_force_projection(*P, x, t);
        CAPTURE(t);
        CAPTURE(x.transpose());
        REQUIRE(expected.allFinite());
        CHECK((y - expected).norm() <= 1e-9 * (1.0 + x.norm()));
        outside += (y - x).norm() > 1e-12;
        // No nearby point does better on the prox objective.
        const Eigen::Vector3d z = x - y;
        for (int j = 0; j < 5; ++j)
          CHECK(prox_objective(*P, z, x, t) <= prox_objective(*P, z + gaussian3(rng, 1e-3), x, t) + 1e-12);
      }
    }
  }
  MESSAGE(outside << " of " << styles.size() * 5 * 300 << " random points lay outside t P");
  CHECK(outside > 1000);  // the cases that exercise faces and edges, not only the inside
}

TEST_CASE("random style files: the prox matches the brute force whatever the polyhedron") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> distance(0.3, 2.0);
  int built = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int k = 3 + trial % 8;
    std::vector<Eigen::Vector3d> directions;
    std::vector<double> distances;
    for (int j = 0; j < k; ++j) {
      directions.push_back(gaussian3(rng, 1.0));
      distances.push_back(distance(rng));
    }
    std::unique_ptr<PolyhedralStyle> P;
    try {
      P = std::make_unique<PolyhedralStyle>("random", directions, distances);
    } catch (const InputError& e) {
      MESSAGE("trial " << trial << " refused: " << e.what());  // nearly parallel draws
      continue;
    }
    ++built;
    CAPTURE(trial);
    for (int m = 0; m < 60; ++m) {
      const Eigen::Vector3d x = gaussian3(rng, 2.0);
      const double t = 0.2 + 0.1 * (m % 15);
      const Eigen::Vector3d y = x - prox(*P, x, t);
      CHECK((y - brute_force_projection(*P, x, t)).norm() <= 1e-9 * (1.0 + x.norm()));
    }
  }
  CHECK(built >= 25);
}

TEST_CASE("a box style is the weighted cube's closed-form shrink") {
  const PolyhedralStyle box("box", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0.5, 1.0, 2.0});
  const Vec3<double> weights{{0.5, 1.0, 2.0}};
  std::mt19937 rng(3);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d x = gaussian3(rng, 1.0);
    const double t = 0.01 * (k % 70);
    CHECK((prox(box, x, t) - to_eigen(shrink(from_eigen(x), t, weights))).norm() < 1e-14);
  }
}

TEST_CASE("the style prox on lanes is the scalar one, bit for bit") {
  const auto P = named_style("dodecahedron");
  std::mt19937 rng(8);
  for (int k = 0; k < 100; ++k) {
    Vec3<Lanes2> x;
    Lanes2 t;
    for (int lane = 0; lane < 2; ++lane) {
      const Eigen::Vector3d xs = gaussian3(rng, 1.5);
      for (int c = 0; c < 3; ++c) x.e[c][lane] = xs(c);
      t[lane] = 0.1 * (k % 13) + lane;
    }
    const Vec3<Lanes2> z = polyhedral_shrink(*P, x, t);
    for (int lane = 0; lane < 2; ++lane) {
      const Vec3<double> zs =
          polyhedral_shrink(*P, Vec3<double>{{x.e[0][lane], x.e[1][lane], x.e[2][lane]}}, t[lane]);
      for (int c = 0; c < 3; ++c) CHECK(z.e[c][lane] == zs.e[c]);
    }
  }
}

TEST_CASE("degenerate style directions are refused with a message that names them") {
  auto message = [](const std::vector<Eigen::Vector3d>& d, const std::vector<double>& w) {
    try {
      PolyhedralStyle("bad", d, w);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::vector<double> ones(3, 1.0);
  CHECK(message({{1, 0, 0}, {0, 1, 0}, {-2, 0, 0}}, ones).find("direction 1 and direction 3 are parallel") !=
        std::string::npos);
  CHECK(message({{1, 0, 0}, {0, 0, 0}, {0, 0, 1}}, ones).find("direction 2 is zero") != std::string::npos);
  CHECK(message({{1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, ones).find("lie in one plane") != std::string::npos);
  CHECK(message({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {1, -1, 1}).find("direction 2: the face distance") !=
        std::string::npos);
  CHECK(message({{1, 0, 0}, {0, 1, 0}}, {1, 1}).find("3 to 32") != std::string::npos);
  CHECK(message({{1, 0, 0}, {0, std::nan(""), 0}, {0, 0, 1}}, ones).find("direction 2") != std::string::npos);
  CHECK_THROWS_AS(named_style("tetrahedron"), InputError);
  StylizeOptions weighted;
  weighted.style.polyhedron = named_style("octahedron");
  weighted.style.weights = Eigen::Vector3d(1, 2, 1);
  CHECK_THROWS_AS(weighted.validate(), InputError);
}

TEST_CASE(
    "an octahedral style turns the normals toward the octahedron's faces, a dodecahedral one toward its "
    "own") {
  const TriangleMesh m = icosphere(3);
  const auto octahedron = named_style("octahedron");
  const auto dodecahedron = named_style("dodecahedron");
  StylizeOptions cube_options, octahedron_options, dodecahedron_options;
  cube_options.lambda = octahedron_options.lambda = 0.3;
  dodecahedron_options.lambda = 0.6;  // h_P spans only [1, 1.26] on a dodecahedron, [1, 1.73] on the others
  octahedron_options.style.polyhedron = octahedron;
  dodecahedron_options.style.polyhedron = dodecahedron;
  const StylizeResult as_cube = stylize(m.V, m.F, cube_options);
  const StylizeResult as_octahedron = stylize(m.V, m.F, octahedron_options);
  const StylizeResult as_dodecahedron = stylize(m.V, m.F, dodecahedron_options);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  auto measure = [&](const Vertices& U, const std::shared_ptr<const PolyhedralStyle>& P) {
    return cubeness(U, m.F, I, P.get());
  };
  const double rest_octahedral = measure(m.V, octahedron), rest_cubic = measure(m.V, nullptr);
  const double rest_dodecahedral = measure(m.V, dodecahedron);
  MESSAGE("mean h_P over faces (1: every face is one of P's)\n"
          << "  sphere:              cube " << rest_cubic << ", octahedron " << rest_octahedral
          << ", dodecahedron " << rest_dodecahedral << "\n  cube style:          cube "
          << measure(as_cube.U, nullptr) << ", octahedron " << measure(as_cube.U, octahedron)
          << "\n  octahedron style:    cube " << measure(as_octahedron.U, nullptr) << ", octahedron "
          << measure(as_octahedron.U, octahedron) << "\n  dodecahedron style:  dodecahedron "
          << measure(as_dodecahedron.U, dodecahedron) << ", cube " << measure(as_dodecahedron.U, nullptr));
  CHECK(as_octahedron.converged);
  CHECK(as_dodecahedron.converged);
  // As far from the sphere toward a perfect octahedron as the cube style goes toward a cube
  // (about half way at this lambda), and far nearer to it than the cube style gets.
  const double cube_progress = (measure(as_cube.U, nullptr) - 1.0) / (rest_cubic - 1.0);
  CHECK(cube_progress < 0.6);
  CHECK(measure(as_octahedron.U, octahedron) - 1.0 < (cube_progress + 0.05) * (rest_octahedral - 1.0));
  CHECK(measure(as_octahedron.U, octahedron) < measure(as_cube.U, octahedron) - 0.1);
  CHECK(measure(as_cube.U, nullptr) < measure(as_octahedron.U, nullptr) - 0.1);
  CHECK(measure(as_dodecahedron.U, dodecahedron) - 1.0 < (cube_progress + 0.1) * (rest_dodecahedral - 1.0));
  // The energy the solver reports is the style's: lambda a h_P summed over vertices.
  CHECK(as_octahedron.energy.style_term > 0.0);
}
