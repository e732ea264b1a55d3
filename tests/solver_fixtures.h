// What the local-step, global-step and Stylizer suites share: a blob with its weights and
// Laplacian, random rotations, and the global step's energy written out face by face.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/cotmatrix.h"
#include "cubist/sample_meshes.h"

namespace cubist::testing {

inline std::vector<Eigen::Matrix3d> random_rotations(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  std::vector<Eigen::Matrix3d> R(n);
  for (auto& r : R)
    r = Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized().toRotationMatrix();
  return R;
}

// The energy the global step minimises: 1/2 sum_f sum_{e in f} c_e^f |e - Rbar_f d|^2.
inline double global_energy(const Vertices& V, const Faces& F, const FaceWeights& C,
                            const std::vector<Eigen::Matrix3d>& Rbar, const Vertices& U) {
  double E = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      const Eigen::Vector3d d = V.row(b) - V.row(a), e = U.row(b) - U.row(a);
      E += 0.5 * C(f, k) * (e - Rbar[f] * d).squaredNorm();
    }
  return E;
}

struct Setup {
  TriangleMesh m = blob(2);
  FaceWeights C = cotangent_weights(m.V, m.F);
  Eigen::SparseMatrix<double> L = cotangent_laplacian(static_cast<int>(m.V.rows()), m.F, C);
  std::vector<Eigen::Matrix3d> R = random_rotations(static_cast<int>(m.V.rows()), 3);
  std::vector<Eigen::Matrix3d> Rbar = std::vector<Eigen::Matrix3d>(m.F.rows());
  Setup() {
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      Rbar[f] = (R[m.F(f, 0)] + R[m.F(f, 1)] + R[m.F(f, 2)]) / 3.0;
  }
};

}  // namespace cubist::testing
