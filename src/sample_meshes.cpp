#include "sample_meshes.h"

#include <cmath>
#include <numbers>

#include "error.h"

namespace cubist {

TriangleMesh icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.V.resize(12, 3);
  m.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0,  //
      0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t,      //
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

std::vector<std::string> sample_mesh_names() { return {"blob", "sphere", "torus", "grid"}; }

TriangleMesh sample_mesh(const std::string& name, int detail) {
  if (detail < 0 || detail > 8) throw InputError("detail must be between 0 and 8");
  if (name == "sphere") return icosphere(detail);
  if (name == "blob") return blob(detail);
  if (name == "torus") return torus(12 << detail, 6 << detail);
  if (name == "grid") return grid(4 << detail);
  throw InputError("unknown sample mesh '" + name + "' (blob, sphere, torus, grid)");
}

}  // namespace cubist
