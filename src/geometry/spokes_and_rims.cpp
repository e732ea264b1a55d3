#include "geometry/spokes_and_rims.h"

#include <algorithm>
#include <utility>

namespace cubist {

namespace {
// CSR of the faces incident to each vertex, with the corner at which the vertex sits.
struct IncidentFaces {
  std::vector<int> offsets, face, corner;
};

IncidentFaces incident_faces(int vertex_count, const Faces& F) {
  IncidentFaces inc;
  inc.offsets.assign(vertex_count + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++inc.offsets[F(f, k) + 1];
  for (int i = 0; i < vertex_count; ++i) inc.offsets[i + 1] += inc.offsets[i];
  inc.face.resize(inc.offsets.back());
  inc.corner.resize(inc.offsets.back());
  std::vector<int> fill(inc.offsets.begin(), inc.offsets.end() - 1);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int slot = fill[F(f, k)]++;
      inc.face[slot] = static_cast<int>(f);
      inc.corner[slot] = k;
    }
  return inc;
}
}  // namespace

SpokesAndRims spokes_and_rims(const Vertices& V, const Faces& F, const Eigen::SparseMatrix<double>& L) {
  const int n = static_cast<int>(V.rows());
  const IncidentFaces inc = incident_faces(n, F);
  SpokesAndRims sr;
  sr.rest = V;
  sr.offsets.assign(n + 1, 0);
  // Reserved for the most terms there can be (three per incident face, before merging): grown by
  // doubling instead, the array was copied whole at each step and held up to twice its size.
  // Pages of the reserve that are never written are never resident.
  sr.terms.reserve(static_cast<std::size_t>(inc.offsets.back()) * 3);
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i) {
    edges.clear();
    for (int slot = inc.offsets[i]; slot < inc.offsets[i + 1]; ++slot) {
      const int f = inc.face[slot];
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
    // Equal undirected edges become one term with the copies' weights added (see header).
    std::sort(edges.begin(), edges.end());
    for (size_t e = 0; e < edges.size();) {
      size_t copies = 1;
      while (e + copies < edges.size() && edges[e + copies] == edges[e]) ++copies;
      const auto [a, b] = edges[e];
      const double w = a == b ? 0.0 : -L.coeff(a, b) * static_cast<double>(copies);
      e += copies;
      if (w == 0.0) continue;
      sr.terms.push_back(EdgeTerm{a, b, w});
    }
    sr.offsets[i + 1] = static_cast<int>(sr.terms.size());
  }
  return sr;
}

RhsGather rhs_gather(const Vertices& V, const Faces& F, const FaceWeights& C) {
  const int n = static_cast<int>(V.rows());
  const IncidentFaces inc = incident_faces(n, F);
  RhsGather g;
  g.offsets.assign(n + 1, 0);
  // At most one term per corner of each incident face (see spokes_and_rims on reserving).
  g.terms.reserve(static_cast<std::size_t>(inc.offsets.back()) * 3);
  std::vector<std::pair<int, Eigen::Vector3d>> contributions;
  for (int v = 0; v < n; ++v) {
    contributions.clear();
    for (int slot = inc.offsets[v]; slot < inc.offsets[v + 1]; ++slot) {
      const int f = inc.face[slot], k = inc.corner[slot];
      const int next = F(f, (k + 1) % 3), prev = F(f, (k + 2) % 3);
      // Edge (prev -> v) ends at v and is opposite corner k+1; edge (v -> next) starts at v and
      // is opposite corner k+2.
      const Eigen::Vector3d d_in = V.row(v) - V.row(prev), d_out = V.row(next) - V.row(v);
      const Eigen::Vector3d rest = C(f, (k + 1) % 3) * d_in - C(f, (k + 2) % 3) * d_out;
      for (int corner = 0; corner < 3; ++corner) contributions.emplace_back(F(f, corner), rest / 3.0);
    }
    std::sort(contributions.begin(), contributions.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t c = 0; c < contributions.size();) {
      Eigen::Vector3d h = Eigen::Vector3d::Zero();
      const int x = contributions[c].first;
      for (; c < contributions.size() && contributions[c].first == x; ++c) h += contributions[c].second;
      g.terms.push_back(RotationTerm{x, {h.x(), h.y(), h.z()}});
    }
    g.offsets[v + 1] = static_cast<int>(g.terms.size());
  }
  return g;
}

void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Vertices& b) {
  const int n = static_cast<int>(gather.offsets.size()) - 1;
  // Dynamic chunks: a thread that lost its core to another process does not hold the others up.
  // Below some 20k vertices the work is less than waking a second thread.
#pragma omp parallel for schedule(dynamic, 4096) if (n > 20000)
  for (int v = 0; v < n; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int t = gather.offsets[v]; t < gather.offsets[v + 1]; ++t) {
      const RotationTerm& term = gather.terms[t];
      sum += R[term.vertex] * Eigen::Map<const Eigen::Vector3d>(term.rest);
    }
    b.row(v) = sum.transpose();
  }
}

}  // namespace cubist
