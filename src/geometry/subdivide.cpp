#include "cubist/subdivide.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <unordered_map>
#include <vector>

#include "geometry/vertex_geometry.h"

namespace cubist {

namespace {

// The faces of one step, and for each new vertex (numbered from n on) the edge it halves.
struct MidpointSplit {
  Faces F;
  std::vector<std::array<int, 2>> halved;
};

MidpointSplit split(Eigen::Index n, const Faces& F) {
  std::unordered_map<long long, int> midpoint;
  midpoint.reserve(static_cast<size_t>(F.rows()) * 2);
  MidpointSplit out;
  auto middle = [&](int a, int b) {
    const long long key = std::min(a, b) * static_cast<long long>(n) + std::max(a, b);
    auto [it, inserted] =
        midpoint.try_emplace(key, static_cast<int>(n + static_cast<Eigen::Index>(out.halved.size())));
    if (inserted) out.halved.push_back({a, b});
    return it->second;
  };
  out.F.resize(F.rows() * 4, 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const int ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
    out.F.row(4 * f + 0) << a, ab, ca;
    out.F.row(4 * f + 1) << ab, b, bc;
    out.F.row(4 * f + 2) << ca, bc, c;
    out.F.row(4 * f + 3) << ab, bc, ca;
  }
  return out;
}

template <class Matrix>
Matrix with_midpoints(const Matrix& values, const std::vector<std::array<int, 2>>& halved) {
  const Eigen::Index n = values.rows();
  Matrix out(n + static_cast<Eigen::Index>(halved.size()), values.cols());
  out.topRows(n) = values;
  for (size_t k = 0; k < halved.size(); ++k)
    out.row(n + static_cast<Eigen::Index>(k)) = 0.5 * values.row(halved[k][0]) + 0.5 * values.row(halved[k][1]);
  return out;
}

}  // namespace

TriangleMesh subdivide_midpoint(const Vertices& V, const Faces& F) {
  MidpointSplit s = split(V.rows(), F);
  return {with_midpoints(V, s.halved), std::move(s.F)};
}

Eigen::MatrixXd subdivide_values(const Faces& F, const Eigen::MatrixXd& values) {
  return with_midpoints(values, split(values.rows(), F).halved);
}

Refinement refine(const Vertices& V, const Faces& F, int levels) {
  Refinement r;
  r.mesh = {V, F};
  for (int level = 0; level < levels; ++level) {
    MidpointSplit s = split(r.mesh.V.rows(), r.mesh.F);
    r.mesh.V = with_midpoints(r.mesh.V, s.halved);
    r.mesh.F = std::move(s.F);
    r.halved.push_back(std::move(s.halved));
  }
  return r;
}

Eigen::VectorXd refined_values(const Refinement& refinement, const Eigen::VectorXd& values) {
  Eigen::VectorXd out = values;
  for (const auto& halved : refinement.halved) out = with_midpoints(out, halved);
  return out;
}

std::vector<Eigen::Matrix3d> refined_copies(const Refinement& refinement, const std::vector<Eigen::Matrix3d>& values) {
  std::vector<Eigen::Matrix3d> out = values;
  for (const auto& halved : refinement.halved)
    for (const auto& edge : halved) out.push_back(out[static_cast<size_t>(edge[0])]);
  return out;
}

double mean_normal_deviation_degrees(const Vertices& V, const Faces& F) {
  const Vertices N = area_weighted_vertex_normals(V, F);
  double weighted = 0.0, total = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area = n.norm();
    if (!(area > 0.0)) continue;
    for (int k = 0; k < 3; ++k)
      weighted += area * std::acos(std::clamp(N.row(F(f, k)).dot(n / area), -1.0, 1.0));
    total += 3.0 * area;
  }
  return total > 0.0 ? weighted / total * 180.0 / M_PI : 0.0;
}

int automatic_refinement_levels(const Vertices& V, const Faces& F) {
  if (F.rows() == 0 || F.rows() >= kRefinedFaces) return 0;
  const double deviation = mean_normal_deviation_degrees(V, F);
  const bool coarse = (V.rows() < kRefineBelowVertices && deviation > kCoarseNormalDegrees) ||
                      deviation > 2.0 * kCoarseNormalDegrees;
  if (!coarse) return 0;
  int levels = 0;
  for (long long f = F.rows(); f < kRefinedFaces && levels < 5; f *= 4) ++levels;
  return levels;
}

}  // namespace cubist
