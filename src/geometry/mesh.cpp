#include "cubist/mesh.h"

#include <cmath>
#include <limits>

#include "cubist/error.h"

namespace cubist {

Vertices Frame::to_normalised(const Vertices& V) const { return (V.rowwise() - origin) / scale; }

Vertices Frame::to_input(const Vertices& U) const { return (U * scale).rowwise() + origin; }

Eigen::Array<bool, Eigen::Dynamic, 1> referenced_vertices(int vertex_count, const Faces& F) {
  Eigen::Array<bool, Eigen::Dynamic, 1> used =
      Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(vertex_count, false);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used(F(f, k)) = true;
  return used;
}

Frame normalising_frame(const Vertices& V, const Faces& F) {
  const auto used = referenced_vertices(static_cast<int>(V.rows()), F);
  Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::RowVector3d hi = -lo;
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    if (!used(i)) continue;
    lo = lo.cwiseMin(V.row(i));
    hi = hi.cwiseMax(V.row(i));
    sum += V.row(i);
    ++count;
  }
  if (count == 0) throw InputError("the mesh has no vertex referenced by a face");
  Eigen::RowVector3d mean = sum / static_cast<double>(count);
  if (!mean.allFinite()) {  // the sum of coordinates near 1e308 overflowed: a running mean cannot
    mean.setZero();
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (used(i)) mean += (V.row(i) - mean) / static_cast<double>(++k);
  }
  const double extent = (hi - lo).maxCoeff();
  if (!std::isfinite(extent) || !mean.allFinite())
    throw InputError("the mesh's bounding box is too large for double precision (coordinates near 1e308)");
  if (!(extent > 0.0)) throw InputError("all vertices of the mesh coincide (zero bounding box)");
  Frame frame;
  frame.scale = extent;
  // The authors translate to the box corner, scale, then subtract the mean: the same map as
  // centring at the mean of the input vertices and scaling.
  frame.origin = mean;
  return frame;
}

}  // namespace cubist
