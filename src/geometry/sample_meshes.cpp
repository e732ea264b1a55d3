#include "cubist/sample_meshes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>
#include <vector>

#include "cubist/error.h"
#include "cubist/subdivide.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

TriangleMesh icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.V.resize(12, 3);
  m.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0,  //
      0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t,     //
      t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1;
  m.F.resize(20, 3);
  m.F << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11,  //
      1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,     //
      3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9,         //
      4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  for (int level = 0; level < levels; ++level) m = subdivide_midpoint(m.V, m.F);
  m.V.rowwise().normalize();
  return m;
}

TriangleMesh torus(int segments_around, int segments_tube, double minor) {
  const int a = segments_around, b = segments_tube;
  TriangleMesh m;
  m.V.resize(a * b, 3);
  m.F.resize(2 * a * b, 3);
  const double two_pi = 2.0 * std::numbers::pi;
  for (int i = 0; i < a; ++i)
    for (int j = 0; j < b; ++j) {
      const double u = two_pi * i / a, v = two_pi * j / b;
      const double r = 1.0 + minor * std::cos(v);
      m.V.row(i * b + j) << r * std::cos(u), r * std::sin(u), minor * std::sin(v);
    }
  for (int i = 0; i < a; ++i)
    for (int j = 0; j < b; ++j) {
      const int p = i * b + j, q = ((i + 1) % a) * b + j;
      const int p1 = i * b + (j + 1) % b, q1 = ((i + 1) % a) * b + (j + 1) % b;
      m.F.row(2 * p) << p, q, q1;
      m.F.row(2 * p + 1) << p, q1, p1;
    }
  return m;
}

TriangleMesh blob(int levels) {
  TriangleMesh m = icosphere(levels);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::RowVector3d p = m.V.row(i);
    const double r = 1.0 + 0.18 * std::sin(3.0 * p.x() + 1.0) * std::cos(2.0 * p.y()) +
                     0.12 * std::sin(4.0 * p.z() + 2.0 * p.x()) + 0.08 * std::cos(5.0 * p.y());
    m.V.row(i) = r * p;
  }
  m.V.col(2) *= 1.3;  // taller than wide, so the cube has a clear up axis
  return m;
}

TriangleMesh bumpy_sphere(int n) {
  // Lattice points (i, j, k) in [0, n]^3 on the cube's surface, each one vertex.
  std::unordered_map<long, int> index;
  std::vector<Eigen::RowVector3d> points;
  auto vertex = [&](int i, int j, int k) {
    const long key = (static_cast<long>(i) * (n + 1) + j) * (n + 1) + k;
    const auto [it, inserted] = index.emplace(key, static_cast<int>(points.size()));
    if (inserted)
      points.push_back(Eigen::RowVector3d(2.0 * i / n - 1.0, 2.0 * j / n - 1.0, 2.0 * k / n - 1.0));
    return it->second;
  };
  std::vector<Eigen::RowVector3i> faces;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          int corner[4];
          for (int q = 0; q < 4; ++q) {
            int c[3];
            c[axis] = side * n;
            c[(axis + 1) % 3] = a + (q == 1 || q == 2);
            c[(axis + 2) % 3] = b + (q >= 2);
            corner[q] = vertex(c[0], c[1], c[2]);
          }
          // Outward: the (axis+1, axis+2) frame is right-handed about +axis.
          if (side == 1) {
            faces.emplace_back(corner[0], corner[1], corner[2]);
            faces.emplace_back(corner[0], corner[2], corner[3]);
          } else {
            faces.emplace_back(corner[0], corner[2], corner[1]);
            faces.emplace_back(corner[0], corner[3], corner[2]);
          }
        }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  const Eigen::Vector3d d[3] = {Eigen::Vector3d(0.8, 0.5, 0.33).normalized(),
                                Eigen::Vector3d(-0.3, 0.9, 0.31).normalized(),
                                Eigen::Vector3d(0.2, -0.4, 0.89).normalized()};
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].transpose().normalized();
    double r = 1.0;
    double frequency = 3.0, amplitude = 0.12;
    for (int octave = 0; octave < 7; ++octave, frequency *= 2.0, amplitude /= 1.8)
      r += amplitude * std::sin(frequency * p.dot(d[0]) + octave) *
           std::sin(frequency * p.dot(d[1]) + 2.0 * octave) * std::sin(frequency * p.dot(d[2]) + 0.5);
    m.V.row(static_cast<Eigen::Index>(i)) = r * p.transpose();
  }
  return m;
}

TriangleMesh grid(int n) {
  TriangleMesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      m.V.row(i * (n + 1) + j) << static_cast<double>(j) / n, static_cast<double>(i) / n, 0.0;
  m.F.resize(2 * n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int p = i * (n + 1) + j;
      m.F.row(2 * (i * n + j)) << p, p + 1, p + n + 2;
      m.F.row(2 * (i * n + j) + 1) << p, p + n + 2, p + n + 1;
    }
  return m;
}

std::vector<std::string> sample_mesh_names() { return {"blob", "sphere", "torus", "bumpy", "grid"}; }

TriangleMesh jittered(const TriangleMesh& m, double max_fraction, unsigned seed) {
  const Vertices N = area_weighted_vertex_normals(m.V, m.F);
  Eigen::VectorXd length = Eigen::VectorXd::Zero(m.V.rows()), count = Eigen::VectorXd::Zero(m.V.rows());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      const double l = (m.V.row(a) - m.V.row(b)).norm();
      length(a) += l, length(b) += l, count(a) += 1, count(b) += 1;
    }
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(0.0, max_fraction);
  TriangleMesh out = m;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    Eigen::Vector3d r(gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Vector3d n = N.row(i).transpose();
    r = (r - r.dot(n) * n).normalized();
    out.V.row(i) += uniform(rng) * length(i) / count(i) * r.transpose();
  }
  return out;
}

TriangleMesh sample_mesh(const std::string& name, int detail, long vertices) {
  if (detail < 0 || detail > 8) throw InputError("detail must be between 0 and 8");
  if (vertices > 0) {
    if (name != "bumpy") throw InputError("--vertices sets the size of bumpy only; the others take --detail");
    if (vertices > 50'000'000) throw InputError("--vertices: at most 50000000");
    return bumpy_sphere(
        std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(vertices - 2) / 6.0)))));
  }
  if (name == "bumpy") return bumpy_sphere(std::min(4 << detail, 4096));
  if (name == "sphere") return icosphere(detail);
  if (name == "blob") return blob(detail);
  if (name == "torus") return torus(12 << detail, 6 << detail);
  if (name == "grid") return grid(4 << detail);
  throw InputError("unknown sample mesh '" + name + "' (blob, sphere, torus, bumpy, grid)");
}

}  // namespace cubist
