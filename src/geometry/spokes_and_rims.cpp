#include "geometry/spokes_and_rims.h"

#include <algorithm>
#include <cstddef>
#include <utility>

#include "cubist/error.h"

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
// (the blocks side by side; `place` is told the block too, whose vertices' terms `part` holds).
// A vertex of a manifold mesh has at most `per_face` terms per face at it plus `per_vertex`:
// each block's list is reserved for that many (grown, it was copied each time it doubled; the
// most any mesh can have, three a face, is up to twice what a manifold vertex has). A block of
// other vertices grows past it as before.
template <class Term, class Fill, class Resize, class Place>
void fill_per_vertex(const IncidentFaces& inc, int per_face, int per_vertex, std::vector<int>& offsets,
                     Fill&& fill, Resize&& resize, Place&& place) {
  constexpr int block = 512;
  const int vertex_count = static_cast<int>(inc.offsets.size()) - 1;
  const int blocks = (vertex_count + block - 1) / block;
  std::vector<std::vector<Term>> parts(static_cast<std::size_t>(blocks));
  offsets.assign(static_cast<std::size_t>(vertex_count) + 1, 0);
#pragma omp parallel for schedule(dynamic, 1) if (blocks > 1)
  for (int b = 0; b < blocks; ++b) {
    std::vector<Term>& part = parts[static_cast<std::size_t>(b)];
    const int last = std::min(vertex_count, (b + 1) * block);
    const std::size_t faces = static_cast<std::size_t>(inc.offsets[last] - inc.offsets[b * block]);
    part.reserve(static_cast<std::size_t>(per_face) * faces +
                 static_cast<std::size_t>(per_vertex) * static_cast<std::size_t>(last - b * block));
    for (int v = b * block; v < last; ++v) {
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
    place(b * block, std::min(vertex_count, (b + 1) * block), part);
    std::vector<Term>().swap(part);
  }
}
}  // namespace

VertexRings vertex_rings(int vertex_count, const Faces& F) {
  const IncidentFaces inc = incident_faces(vertex_count, F);
  VertexRings rings;
  auto resize = [&](std::size_t total) { rings.vertex.resize(total); };
  auto place = [&](int first_vertex, int, const std::vector<int>& part) {
    const std::size_t first = static_cast<std::size_t>(rings.offsets[static_cast<std::size_t>(first_vertex)]);
    std::copy(part.begin(), part.end(), rings.vertex.begin() + static_cast<std::ptrdiff_t>(first));
  };
  fill_per_vertex<int>(inc, 1, 2, rings.offsets, [&](int v, std::vector<int>& out) {
    const std::size_t begin = out.size();
    for (int slot = inc.offsets[v]; slot < inc.offsets[v + 1]; ++slot)
      for (int corner = 0; corner < 3; ++corner) out.push_back(F(inc.face[slot], corner));
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(begin), out.end());
    out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(begin), out.end()), out.end());
  }, resize, place);
  return rings;
}

std::size_t SpokesAndRims::wide_first(int i) const {
  const auto at = std::lower_bound(wide.begin(), wide.end(), std::pair<int, std::size_t>(i, 0));
  check(at != wide.end() && at->first == i, "a wide vertex's terms are listed");
  return at->second;
}

EdgeTerm SpokesAndRims::term(int i, int t) const {
  if (is_wide(i)) {
    const std::array<int, 2>& e = wide_ends_of(i)[t - offsets[i]];
    return {e[0], e[1], weight[t]};
  }
  const int* ring = rings->of(i);
  return {ring[ends[t][0]], ring[ends[t][1]], weight[t]};
}

namespace {
// An edge-set term with the places of its ends in the vertex's ring, found once where the term is.
struct PlacedTerm {
  int a, b;
  double weight;
  int place_a, place_b;
};
}  // namespace

SpokesAndRims spokes_and_rims(Vertices V, const Faces& F, const Eigen::SparseMatrix<double>& L,
                              std::shared_ptr<const VertexRings> rings) {
  const int n = static_cast<int>(V.rows());
  const IncidentFaces inc = incident_faces(n, F);
  SpokesAndRims sr;
  sr.rings = rings ? std::move(rings) : std::make_shared<const VertexRings>(vertex_rings(n, F));
  check(static_cast<int>(sr.rings->offsets.size()) == n + 1, "a ring for every vertex");
  sr.rest = std::move(V);
  auto resize = [&](std::size_t total) {
    sr.weight.resize(total);
    sr.ends.resize(total);
    std::size_t wide_terms = 0;
    for (int i = 0; i < n; ++i)
      if (sr.is_wide(i)) {
        sr.wide.emplace_back(i, wide_terms);
        wide_terms += static_cast<std::size_t>(sr.offsets[i + 1] - sr.offsets[i]);
      }
    sr.wide_ends.resize(wide_terms);
  };
  auto place = [&](int first_vertex, int last_vertex, const std::vector<PlacedTerm>& part) {
    const int base = sr.offsets[static_cast<std::size_t>(first_vertex)];
    for (int i = first_vertex; i < last_vertex; ++i) {
      const bool wide = sr.is_wide(i);
      std::array<int, 2>* wide_ends = wide ? sr.wide_ends.data() + sr.wide_first(i) : nullptr;
      for (int t = sr.offsets[i]; t < sr.offsets[i + 1]; ++t) {
        const PlacedTerm& term = part[static_cast<std::size_t>(t - base)];
        sr.weight[t] = term.weight;
        sr.ends[t] = {static_cast<std::uint8_t>(wide ? 0 : term.place_a),
                      static_cast<std::uint8_t>(wide ? 0 : term.place_b)};
        if (wide) wide_ends[t - sr.offsets[i]] = {term.a, term.b};
      }
    }
  };
  fill_per_vertex<PlacedTerm>(inc, 2, 1, sr.offsets, [&](int i, std::vector<PlacedTerm>& out) {
    const int* ring = sr.rings->of(i);
    const int ring_size = sr.rings->size(i);
    auto place_in_ring = [&](int vertex) {
      const int at = static_cast<int>(std::lower_bound(ring, ring + ring_size, vertex) - ring);
      check(at < ring_size && ring[at] == vertex, "an edge set's ends are in the vertex's ring");
      return at;
    };
    if (inc.offsets[i] == inc.offsets[i + 1]) return;  // on no face: no ring, no terms
    // Each edge as the places of its ends, the lower one in the high half. The ring ascends, so
    // the keys sort as the edges' (lower, higher) vertex pairs do.
    thread_local std::vector<std::uint64_t> edges;
    edges.clear();
    const int own_place = place_in_ring(i);
    for (int slot = inc.offsets[i]; slot < inc.offsets[i + 1]; ++slot) {
      const int f = inc.face[slot], corner = inc.corner[slot];
      int places[3];
      for (int k = 0; k < 3; ++k) places[k] = k == corner ? own_place : place_in_ring(F(f, k));
      for (int k = 0; k < 3; ++k) {
        const auto a = static_cast<std::uint64_t>(places[k]);
        const auto b = static_cast<std::uint64_t>(places[(k + 1) % 3]);
        edges.push_back(std::min(a, b) << 32 | std::max(a, b));
      }
    }
    // Equal undirected edges become one term with the copies' weights added (see header).
    std::sort(edges.begin(), edges.end());
    for (size_t e = 0; e < edges.size();) {
      size_t copies = 1;
      while (e + copies < edges.size() && edges[e + copies] == edges[e]) ++copies;
      const int place_a = static_cast<int>(edges[e] >> 32);
      const int place_b = static_cast<int>(edges[e] & 0xffffffffu);
      e += copies;
      if (place_a == place_b) continue;  // a face with a repeated corner
      const int a = ring[place_a], b = ring[place_b];
      const double w = -L.coeff(a, b) * static_cast<double>(copies);
      if (w == 0.0) continue;
      out.push_back(PlacedTerm{a, b, w, place_a, place_b});
    }
  }, resize, place);
  return sr;
}

RhsGather rhs_gather(const Vertices& V, const Faces& F, const FaceWeights& C) {
  const int n = static_cast<int>(V.rows());
  const IncidentFaces inc = incident_faces(n, F);
  RhsGather g;
  VertexRings rings;
  using Term = std::pair<int, std::array<double, 3>>;  // x, h_vx
  auto resize = [&](std::size_t total) {
    rings.vertex.resize(total);
    g.rest.resize(total);
  };
  auto place = [&](int first_vertex, int, const std::vector<Term>& part) {
    const std::size_t first = static_cast<std::size_t>(rings.offsets[static_cast<std::size_t>(first_vertex)]);
    for (std::size_t t = 0; t < part.size(); ++t) {
      rings.vertex[first + t] = part[t].first;
      g.rest[first + t] = part[t].second;
    }
  };
  fill_per_vertex<Term>(inc, 1, 2, rings.offsets, [&](int v, std::vector<Term>& out) {
    // Each face at v gives its three corners the same h: a vector per face, and per corner the
    // corner's vertex with the face's index, sorted by the vertex alone. std::sort's order of
    // equal keys depends on the keys alone, not on what they carry, so the sums run in the order
    // they did when each entry carried its vector (the same bits, a quarter of the bytes moved).
    thread_local std::vector<Eigen::Vector3d> face_share;
    thread_local std::vector<std::pair<int, int>> contributions;  // x, index in face_share
    face_share.clear();
    contributions.clear();
    for (int slot = inc.offsets[v]; slot < inc.offsets[v + 1]; ++slot) {
      const int f = inc.face[slot], k = inc.corner[slot];
      const int next = F(f, (k + 1) % 3), prev = F(f, (k + 2) % 3);
      // Edge (prev -> v) ends at v and is opposite corner k+1; edge (v -> next) starts at v and
      // is opposite corner k+2.
      const Eigen::Vector3d d_in = V.row(v) - V.row(prev), d_out = V.row(next) - V.row(v);
      const Eigen::Vector3d rest = C(f, (k + 1) % 3) * d_in - C(f, (k + 2) % 3) * d_out;
      const int share = static_cast<int>(face_share.size());
      face_share.push_back(rest / 3.0);
      for (int corner = 0; corner < 3; ++corner) contributions.emplace_back(F(f, corner), share);
    }
    std::sort(contributions.begin(), contributions.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t c = 0; c < contributions.size();) {
      Eigen::Vector3d h = Eigen::Vector3d::Zero();
      const int x = contributions[c].first;
      for (; c < contributions.size() && contributions[c].first == x; ++c)
        h += face_share[contributions[c].second];
      out.push_back(Term{x, {h.x(), h.y(), h.z()}});
    }
  }, resize, place);
  g.rings = std::make_shared<const VertexRings>(std::move(rings));
  return g;
}

void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Eigen::Ref<Vertices> b) {
  const VertexRings& rings = *gather.rings;
  const int n = static_cast<int>(rings.offsets.size()) - 1;
  // Dynamic chunks: a thread that lost its core to another process does not hold the others up.
  // Below some 20k vertices the work is less than waking a second thread.
#pragma omp parallel for schedule(dynamic, 4096) if (n > 20000)
  for (int v = 0; v < n; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int t = rings.offsets[v]; t < rings.offsets[v + 1]; ++t)
      sum += R[rings.vertex[t]] * Eigen::Map<const Eigen::Vector3d>(gather.rest[t].data());
    b.row(v) = sum.transpose();
  }
}

}  // namespace cubist
