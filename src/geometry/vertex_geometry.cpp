#include "geometry/vertex_geometry.h"

#include <algorithm>
#include <numeric>

namespace cubist {

namespace {
Eigen::Vector3d doubled_area_normal(const Vertices& V, const Faces& F, Eigen::Index f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a);
}
}  // namespace

Vertices face_normals(const Vertices& V, const Faces& F) {
  Vertices N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n = doubled_area_normal(V, F, f);
    const double length = n.norm();
    N.row(f) = length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
  }
  return N;
}

Eigen::VectorXd face_areas(const Vertices& V, const Faces& F) {
  Eigen::VectorXd A(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) A(f) = 0.5 * doubled_area_normal(V, F, f).norm();
  return A;
}

Vertices area_weighted_vertex_normals(const Vertices& V, const Faces& F) {
  Vertices N = Vertices::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d n = doubled_area_normal(V, F, f).transpose();
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n;
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double length = N.row(i).norm();
    if (length > 0.0) N.row(i) /= length;
  }
  return N;
}

Vertices area_weighted_vertex_normals(const Vertices& V, const Faces& F, const std::vector<int>& copy_of) {
  if (copy_of.empty()) return area_weighted_vertex_normals(V, F);
  const int originals = copy_of.empty() ? 0 : *std::max_element(copy_of.begin(), copy_of.end()) + 1;
  Vertices sum = Vertices::Zero(originals, 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d n = doubled_area_normal(V, F, f).transpose();
    for (int k = 0; k < 3; ++k) sum.row(copy_of[F(f, k)]) += n;
  }
  Vertices N(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::RowVector3d n = sum.row(copy_of[i]);
    const double length = n.norm();
    N.row(i) = length > 0.0 ? Eigen::RowVector3d(n / length) : Eigen::RowVector3d::Zero();
  }
  return N;
}

Eigen::VectorXd barycentric_areas(const Vertices& V, const Faces& F) {
  Eigen::VectorXd A = Eigen::VectorXd::Zero(V.rows());
  const Eigen::VectorXd areas = face_areas(V, F);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) A(F(f, k)) += areas(f) / 3.0;
  return A;
}

Eigen::RowVector3d area_weighted_centroid(const Vertices& V, const Faces& F) {
  const Eigen::VectorXd A = face_areas(V, F);
  const double total = A.sum();
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    sum += (total > 0.0 ? A(f) / total : 1.0 / static_cast<double>(F.rows())) *
           (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3.0;
  return sum;
}

Pieces connected_pieces(int vertex_count, const Faces& F) {
  std::vector<int> parent(static_cast<size_t>(vertex_count));
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<bool> used(static_cast<size_t>(vertex_count), false);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      used[F(f, k)] = true;
      parent[root(F(f, k))] = root(F(f, 0));
    }
  Pieces pieces;
  pieces.of_vertex.assign(static_cast<size_t>(vertex_count), -1);
  std::vector<int> number(static_cast<size_t>(vertex_count), -1);
  for (int v = 0; v < vertex_count; ++v) {
    if (!used[v]) continue;
    int& piece = number[root(v)];
    if (piece < 0) piece = pieces.count++;
    pieces.of_vertex[v] = piece;
  }
  return pieces;
}

Vertices piece_centroids(const Vertices& V, const Faces& F, const Pieces& pieces) {
  // One piece: area_weighted_centroid itself, so that such a mesh is placed bit for bit as
  // before pieces were placed apart (its total is Eigen's reduction, not a running sum).
  if (pieces.count == 1) return area_weighted_centroid(V, F);
  const Eigen::VectorXd A = face_areas(V, F);
  Eigen::VectorXd total = Eigen::VectorXd::Zero(pieces.count), faces = Eigen::VectorXd::Zero(pieces.count);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    total(pieces.of_vertex[F(f, 0)]) += A(f);
    faces(pieces.of_vertex[F(f, 0)]) += 1.0;
  }
  Vertices sum = Vertices::Zero(pieces.count, 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int p = pieces.of_vertex[F(f, 0)];
    sum.row(p) += (total(p) > 0.0 ? A(f) / total(p) : 1.0 / faces(p)) *
                  (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3.0;
  }
  return sum;
}

// Face by face, storing nothing: at a million faces the two arrays of normals were 50 MB.
int flipped_faces(const Vertices& rest, const Vertices& deformed, const Faces& F) {
  int flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    flipped += doubled_area_normal(rest, F, f).dot(doubled_area_normal(deformed, F, f)) < 0.0;
  return flipped;
}

double cubeness(const Vertices& V, const Faces& F, const Eigen::Matrix3d& axes,
                const PolyhedralStyle* style) {
  double weighted = 0.0, total = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n = doubled_area_normal(V, F, f);
    const double length = n.norm();
    if (!(length > 0.0)) continue;  // no area, no normal
    const Eigen::Vector3d y = axes.transpose() * (n / length);
    weighted += 0.5 * length * (style ? style->support(y) : y.lpNorm<1>());
    total += 0.5 * length;
  }
  return total > 0.0 ? weighted / total : 0.0;
}

}  // namespace cubist
