#include "cotmatrix.h"

#include <vector>

namespace cubist {

bool is_degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a;
  const double doubled_area = ab.cross(ac).norm();
  // Relative to the squared edge lengths, so the test does not depend on the mesh's scale.
  const double scale = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  return !(doubled_area > 1e-12 * scale);
}

FaceWeights cotangent_weights(const Vertices& V, const Faces& F) {
  FaceWeights C(F.rows(), 3);
#pragma omp parallel for schedule(static)
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                  V.row(F(f, 2)).transpose()};
    if (is_degenerate_triangle(p[0], p[1], p[2])) {
      C.row(f).setZero();
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
      C(f, k) = 0.5 * u.dot(v) / u.cross(v).norm();
    }
  }
  return C;
}

Eigen::SparseMatrix<double> cotangent_laplacian(int vertex_count, const Faces& F,
                                                const FaceWeights& C) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(F.rows()) * 12);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      const double w = C(f, k);
      entries.emplace_back(a, b, -w);
      entries.emplace_back(b, a, -w);
      entries.emplace_back(a, a, w);
      entries.emplace_back(b, b, w);
    }
  }
  Eigen::SparseMatrix<double> L(vertex_count, vertex_count);
  L.setFromTriplets(entries.begin(), entries.end());
  return L;
}

}  // namespace cubist
