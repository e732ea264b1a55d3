#include "geometry/spokes_and_rims.h"

#include <algorithm>
#include <cstddef>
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

// Per-vertex term lists, vertex v's at [offsets[v], offsets[v+1]): `fill(v, out)` appends vertex
// v's terms to `out`. Blocks of vertices are filled side by side, each into a list of its own,
// and joined in vertex order, so the result is the same on any thread count: `resize(total)`
// sizes the caller's arrays, then `place(first, part)` stores a block's terms from index `first`
// (the blocks side by side).
template <class Term, class Fill, class Resize, class Place>
void fill_per_vertex(int vertex_count, std::vector<int>& offsets, Fill&& fill, Resize&& resize, Place&& place) {
  constexpr int block = 512;
  const int blocks = (vertex_count + block - 1) / block;
  std::vector<std::vector<Term>> parts(static_cast<std::size_t>(blocks));
  offsets.assign(static_cast<std::size_t>(vertex_count) + 1, 0);
#pragma omp parallel for schedule(dynamic, 1) if (blocks > 1)
  for (int b = 0; b < blocks; ++b) {
    std::vector<Term>& part = parts[static_cast<std::size_t>(b)];
    for (int v = b * block; v < std::min(vertex_count, (b + 1) * block); ++v) {
      const std::size_t before = part.size();
      fill(v, part);
      offsets[static_cast<std::size_t>(v) + 1] = static_cast<int>(part.size() - before);
    }
  }
  for (int v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  resize(static_cast<std::size_t>(offsets.back()));
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (int b = 0; b < blocks; ++b) {
    std::vector<Term>& part = parts[static_cast<std::size_t>(b)];
    place(static_cast<std::size_t>(offsets[static_cast<std::size_t>(b) * block]), part);
    std::vector<Term>().swap(part);
  }
}
}  // namespace

SpokesAndRims spokes_and_rims(Vertices V, const Faces& F, const Eigen::SparseMatrix<double>& L) {
  const int n = static_cast<int>(V.rows());
  const IncidentFaces inc = incident_faces(n, F);
  SpokesAndRims sr;
  sr.rest = std::move(V);
  auto resize = [&](std::size_t total) { sr.terms.resize(total); };
  auto place = [&](std::size_t first, const std::vector<EdgeTerm>& part) {
    std::copy(part.begin(), part.end(), sr.terms.begin() + static_cast<std::ptrdiff_t>(first));
  };
  fill_per_vertex<EdgeTerm>(n, sr.offsets, [&](int i, std::vector<EdgeTerm>& out) {
    thread_local std::vector<std::pair<int, int>> edges;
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
      out.push_back(EdgeTerm{a, b, w});
    }
  }, resize, place);
  return sr;
}

RhsGather rhs_gather(const Vertices& V, const Faces& F, const FaceWeights& C) {
  const int n = static_cast<int>(V.rows());
  const IncidentFaces inc = incident_faces(n, F);
  RhsGather g;
  using Term = std::pair<int, std::array<double, 3>>;  // x, h_vx
  auto resize = [&](std::size_t total) {
    g.vertex.resize(total);
    g.rest.resize(total);
  };
  auto place = [&](std::size_t first, const std::vector<Term>& part) {
    for (std::size_t t = 0; t < part.size(); ++t) {
      g.vertex[first + t] = part[t].first;
      g.rest[first + t] = part[t].second;
    }
  };
  fill_per_vertex<Term>(n, g.offsets, [&](int v, std::vector<Term>& out) {
    thread_local std::vector<std::pair<int, Eigen::Vector3d>> contributions;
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
      out.push_back(Term{x, {h.x(), h.y(), h.z()}});
    }
  }, resize, place);
  return g;
}

void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Vertices& b) {
  const int n = static_cast<int>(gather.offsets.size()) - 1;
  // Dynamic chunks: a thread that lost its core to another process does not hold the others up.
  // Below some 20k vertices the work is less than waking a second thread.
#pragma omp parallel for schedule(dynamic, 4096) if (n > 20000)
  for (int v = 0; v < n; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int t = gather.offsets[v]; t < gather.offsets[v + 1]; ++t)
      sum += R[gather.vertex[t]] * Eigen::Map<const Eigen::Vector3d>(gather.rest[t].data());
    b.row(v) = sum.transpose();
  }
}

}  // namespace cubist
