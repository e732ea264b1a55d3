#include "cubist/subdivide.h"

#include <algorithm>
#include <array>
#include <unordered_map>
#include <vector>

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
    out.row(n + static_cast<Eigen::Index>(k)) = 0.5 * (values.row(halved[k][0]) + values.row(halved[k][1]));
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

}  // namespace cubist
