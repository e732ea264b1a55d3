#include "geometry/coarsen.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "cubist/error.h"
#include "util/sorted_buckets.h"
#include "util/svd3.h"

namespace cubist {

namespace {

// CSR of each vertex's neighbours over the edges of F (each once).
struct Adjacency {
  std::vector<int> offsets, neighbours;
};

Adjacency vertex_adjacency(int vertex_count, const Faces& F) {
  const SortedBuckets<int> ends = sorted_buckets<int>(vertex_count, [&](auto add) {
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        if (a == b) continue;
        add(a, b);
        add(b, a);
      }
  });
  Adjacency adjacency;
  adjacency.offsets.assign(vertex_count + 1, 0);
  adjacency.neighbours.reserve(ends.values.size() / 2);  // an inner edge comes from both faces
  for (int v = 0; v < vertex_count; ++v) {
    for (std::size_t e = ends.offsets[v]; e < ends.offsets[v + 1]; ++e)
      if (e == ends.offsets[v] || ends.values[e] != ends.values[e - 1]) adjacency.neighbours.push_back(ends.values[e]);
    adjacency.offsets[v + 1] = static_cast<int>(adjacency.neighbours.size());
  }
  return adjacency;
}

}  // namespace

CoarseLevel coarsen(const Vertices& V, const Faces& F, int target_vertices) {
  const int n = static_cast<int>(V.rows());
  std::vector<float> positions(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) positions[3 * i + c] = static_cast<float>(V(i, c));
  std::vector<unsigned> indices(3 * static_cast<size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(F(f, k));
  // A closed triangle mesh has about twice as many faces as vertices. No error bound: the level
  // is a means to the fine solve, and its size is what the caller chose.
  const size_t target_indices = 6 * static_cast<size_t>(std::max(target_vertices, 4));
  std::vector<unsigned> simplified(indices.size());
  simplified.resize(meshopt_simplify(simplified.data(), indices.data(), indices.size(), positions.data(),
                                     static_cast<size_t>(n), 3 * sizeof(float), target_indices,
                                     std::numeric_limits<float>::max(), 0, nullptr));

  CoarseLevel level;
  std::vector<int> coarse_index(n, -1);
  for (unsigned v : simplified)
    if (coarse_index[v] < 0) coarse_index[v] = 0;
  for (int v = 0; v < n; ++v)
    if (coarse_index[v] == 0) {
      coarse_index[v] = static_cast<int>(level.fine_vertex.size());
      level.fine_vertex.push_back(v);
    }
  const int m = static_cast<int>(level.fine_vertex.size());
  if (simplified.empty() || m < 3) throw InputError("the mesh simplifies to nothing");
  level.mesh.V.resize(m, 3);
  for (int c = 0; c < m; ++c) level.mesh.V.row(c) = V.row(level.fine_vertex[c]);
  level.mesh.F.resize(static_cast<Eigen::Index>(simplified.size() / 3), 3);
  for (size_t t = 0; t < simplified.size(); ++t)
    level.mesh.F(static_cast<Eigen::Index>(t / 3), static_cast<int>(t % 3)) = coarse_index[simplified[t]];

  // Nearest coarse vertex along the fine mesh's edges.
  const Adjacency adjacency = vertex_adjacency(n, F);
  std::vector<double> distance(n, std::numeric_limits<double>::infinity());
  level.seed.assign(n, -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (int c = 0; c < m; ++c) {
    distance[level.fine_vertex[c]] = 0.0;
    level.seed[level.fine_vertex[c]] = c;
    queue.emplace(0.0, level.fine_vertex[c]);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[v]) continue;
    for (int p = adjacency.offsets[v]; p < adjacency.offsets[v + 1]; ++p) {
      const int w = adjacency.neighbours[p];
      const double through = d + (V.row(w) - V.row(v)).norm();
      if (through < distance[w]) {
        distance[w] = through;
        level.seed[w] = level.seed[v];
        queue.emplace(through, w);
      }
    }
  }
  // A cell spans about sqrt(n / m) edges across; blending over half that reaches the neighbouring
  // cells' rotations without washing out the coarse solution.
  level.smoothing_rounds = static_cast<int>(std::ceil(0.5 * std::sqrt(static_cast<double>(n) / m)));
  return level;
}

std::vector<Eigen::Matrix3d> prolong_rotations(const CoarseLevel& level, NeighbourLists fine_neighbours,
                                               const std::vector<Eigen::Matrix3d>& coarse) {
  const int n = static_cast<int>(level.seed.size());
  check(coarse.size() == level.fine_vertex.size(), "one coarse rotation per coarse vertex");
  check(fine_neighbours.offsets.size() == level.seed.size() + 1, "neighbour lists for every fine vertex");
  std::vector<Eigen::Matrix3d> R(n), next(n);
  for (int v = 0; v < n; ++v) R[v] = level.seed[v] >= 0 ? coarse[level.seed[v]] : Eigen::Matrix3d::Identity();
  if (level.smoothing_rounds > 0) {
    for (int round = 0; round < level.smoothing_rounds; ++round) {
#pragma omp parallel for schedule(static)
      for (int v = 0; v < n; ++v) {
        Eigen::Matrix3d sum = R[v];
        for (int p = fine_neighbours.offsets[v]; p < fine_neighbours.offsets[v + 1]; ++p) {
          const int w = fine_neighbours.vertex[p];
          if (w != v) sum += R[w];
        }
        next[v] = sum;
      }
      R.swap(next);
    }
#pragma omp parallel for schedule(static)
    for (int v = 0; v < n; ++v) {
      // The rotation nearest to the averaged matrix M maximises tr(R^T M) = tr(R M^T).
      Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
      R[v] = svd3::closest_rotation(Eigen::Matrix3d(R[v].transpose()), basis);
    }
  }
  return R;
}

Eigen::VectorXd restrict_values(const CoarseLevel& level, const Eigen::VectorXd& fine,
                                const Eigen::VectorXd& fine_areas) {
  const Eigen::Index m = static_cast<Eigen::Index>(level.fine_vertex.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(m), weight = Eigen::VectorXd::Zero(m);
  for (size_t v = 0; v < level.seed.size(); ++v) {
    const int c = level.seed[v];
    if (c < 0) continue;
    sum(c) += fine_areas(static_cast<Eigen::Index>(v)) * fine(static_cast<Eigen::Index>(v));
    weight(c) += fine_areas(static_cast<Eigen::Index>(v));
  }
  Eigen::VectorXd coarse(m);
  for (Eigen::Index c = 0; c < m; ++c)
    coarse(c) = weight(c) > 0.0 ? sum(c) / weight(c) : fine(level.fine_vertex[c]);
  return coarse;
}

}  // namespace cubist
