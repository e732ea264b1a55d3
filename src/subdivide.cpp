#include "cubist/subdivide.h"

#include <algorithm>
#include <unordered_map>

namespace cubist {

TriangleMesh subdivide_midpoint(const Vertices& V, const Faces& F) {
  std::unordered_map<long long, int> midpoint;
  midpoint.reserve(static_cast<size_t>(F.rows()) * 2);
  std::vector<Eigen::RowVector3d> added;
  const long long n = V.rows();
  auto middle = [&](int a, int b) {
    const long long key = std::min(a, b) * n + std::max(a, b);
    auto [it, inserted] = midpoint.try_emplace(key, static_cast<int>(n + added.size()));
    if (inserted) added.push_back(0.5 * (V.row(a) + V.row(b)));
    return it->second;
  };
  TriangleMesh out;
  out.F.resize(F.rows() * 4, 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const int ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
    out.F.row(4 * f + 0) << a, ab, ca;
    out.F.row(4 * f + 1) << ab, b, bc;
    out.F.row(4 * f + 2) << ca, bc, c;
    out.F.row(4 * f + 3) << ab, bc, ca;
  }
  out.V.resize(n + static_cast<Eigen::Index>(added.size()), 3);
  out.V.topRows(n) = V;
  for (size_t k = 0; k < added.size(); ++k) out.V.row(n + static_cast<Eigen::Index>(k)) = added[k];
  return out;
}

}  // namespace cubist
