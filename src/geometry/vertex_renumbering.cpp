#include "geometry/vertex_renumbering.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "cubist/error.h"

namespace cubist {

namespace {

// The low 21 bits of x, spread to every third bit of 63.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

VertexRenumbering::VertexRenumbering(std::vector<int> input_of) : input_of_(std::move(input_of)) {
  internal_of_.assign(input_of_.size(), -1);
  for (size_t k = 0; k < input_of_.size(); ++k) {
    const int i = input_of_[k];
    if (i < 0 || static_cast<size_t>(i) >= input_of_.size() || internal_of_[i] >= 0)
      throw InternalError("a vertex renumbering that is not a permutation");
    internal_of_[i] = static_cast<int>(k);
  }
}

Faces VertexRenumbering::rename(const Faces& F, const std::vector<int>& to) {
  if (to.empty()) return F;
  Faces out(F.rows(), F.cols());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (Eigen::Index c = 0; c < F.cols(); ++c) out(f, c) = to[F(f, c)];
  return out;
}

VertexRenumbering spatial_order(const Vertices& V) {
  const Eigen::Index n = V.rows();
  if (n < 2 || !V.allFinite()) return {};
  const Eigen::RowVector3d low = V.colwise().minCoeff();
  const double extent = (V.colwise().maxCoeff() - low).maxCoeff();
  if (!std::isfinite(extent)) return {};  // coordinates near the largest double's
  // One scale for all three axes keeps the cells cubes, so a flat mesh is not cut into slivers.
  const double cells = static_cast<double>((1 << 21) - 1);
  const double scale = extent > 0.0 ? cells / extent : 0.0;
  std::vector<std::pair<std::uint64_t, int>> keyed(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int c = 0; c < 3; ++c) {
      const double cell = std::clamp((V(i, c) - low(c)) * scale, 0.0, cells);
      key |= spread_bits(static_cast<std::uint64_t>(cell)) << c;
    }
    keyed[i] = {key, static_cast<int>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> input_of(n);
  for (Eigen::Index k = 0; k < n; ++k) input_of[k] = keyed[k].second;
  return VertexRenumbering(std::move(input_of));
}

}  // namespace cubist
