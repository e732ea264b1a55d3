#include "geometry/cotmatrix.h"

#include <algorithm>
#include <numeric>
#include <tuple>
#include <utility>
#include <vector>

namespace cubist {

bool is_degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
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

Eigen::SparseMatrix<double> cotangent_laplacian(int vertex_count, const Faces& F, const FaceWeights& C) {
  // Assembled column by column rather than through setFromTriplets, whose 12 triplets a face
  // and transposed copy take five times the memory of the result. Each column's entries are
  // summed in face order, as setFromTriplets sums them: the same matrix, bit for bit.
  const int n = vertex_count;
  std::vector<int> start(n + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) start[F(f, k) + 1] += 2;  // a corner's two edges
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<int> rows(start.back()), fill(start.begin(), start.end() - 1);
  std::vector<double> values(start.back());
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(n);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      const double w = C(f, k);
      rows[fill[b]] = a, values[fill[b]++] = -w;  // L(a, b), in column b
      rows[fill[a]] = b, values[fill[a]++] = -w;  // L(b, a), in column a
      diagonal(a) += w;
      diagonal(b) += w;
    }
  // Per column: sort by row keeping face order, merge repeats, place the diagonal.
  std::vector<int> count(n, 0);
#pragma omp parallel for schedule(dynamic, 1024)
  for (int v = 0; v < n; ++v) {
    const int first = start[v], last = start[v + 1];
    if (last - first <= 64) {
      for (int i = first + 1; i < last; ++i)  // insertion sort: stable, and most columns are short
        for (int j = i; j > first && rows[j - 1] > rows[j]; --j) {
          std::swap(rows[j - 1], rows[j]);
          std::swap(values[j - 1], values[j]);
        }
    } else {  // a vertex of high valence (a fan's centre, an edge of 100k faces): n log n
      std::vector<std::pair<int, double>> column(static_cast<size_t>(last - first));
      for (int i = first; i < last; ++i) column[static_cast<size_t>(i - first)] = {rows[i], values[i]};
      std::stable_sort(column.begin(), column.end(),
                       [](const auto& x, const auto& y) { return x.first < y.first; });
      for (int i = first; i < last; ++i) std::tie(rows[i], values[i]) = column[static_cast<size_t>(i - first)];
    }
    int out = first;
    for (int i = first; i < last;) {
      int j = i + 1;
      double sum = values[i];
      for (; j < last && rows[j] == rows[i]; ++j) sum += values[j];
      if (rows[i] == v) {
        diagonal(v) += sum;  // an edge from v to v, of a face with a repeated corner (weight 0)
      } else {
        rows[out] = rows[i];
        values[out++] = sum;
      }
      i = j;
    }
    count[v] = out - first + 1;  // and the diagonal
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.reserve(std::accumulate(count.begin(), count.end(), Eigen::Index{0}));
  for (int v = 0; v < n; ++v) {
    L.startVec(v);
    const int first = start[v], last = first + count[v] - 1;
    int i = first;
    for (; i < last && rows[i] < v; ++i) L.insertBack(rows[i], v) = values[i];
    L.insertBack(v, v) = diagonal(v);
    for (; i < last; ++i) L.insertBack(rows[i], v) = values[i];
  }
  L.finalize();
  return L;
}

}  // namespace cubist
