#include "geometry/edge_weights.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <tuple>
#include <vector>

#include "util/sorted_buckets.h"

namespace cubist {

namespace {

// Half-edge h = 3 f + k runs from F(f, k) to F(f, k + 1); the corner opposite it is k + 2.
int face_of(int h) { return h / 3; }
int next(int h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
int previous(int h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }

// Half the cotangent of the angle opposite side c in a triangle of sides a, b, c; 0 where the
// triangle has (numerically) no area, as cotangent_weights gives its degenerate faces.
double half_cotangent(double a, double b, double c) {
  const double s = (a + b + c) * (-a + b + c) * (a - b + c) * (a + b - c);  // (4 area)^2
  const double scale = std::max({a * a, b * b, c * c});
  if (!(s > 4e-24 * scale * scale)) return 0.0;  // as is_degenerate_triangle decides
  return (a * a + b * b - c * c) / (2.0 * std::sqrt(s));
}

struct Triangulation {
  Faces F;
  std::vector<int> twin;       // -1: boundary or non-manifold, never flipped
  std::vector<double> length;  // per half-edge, equal on both halves of an edge

  // The weight of the edge of h over both its faces (its cotangent-Laplacian weight).
  double weight(int h) const {
    auto opposite = [&](int e) { return half_cotangent(length[next(e)], length[previous(e)], length[e]); };
    return opposite(h) + opposite(twin[h]);
  }

  // Flips the edge of h (i -> j in face (i, j, k), j -> i in face (j, i, l)) to k -- l.
  bool flip(int h) {
    const int t = twin[h];
    const int h1 = next(h), h2 = previous(h), t1 = next(t), t2 = previous(t);
    const int fa = face_of(h), fb = face_of(t);
    const int i = F(fa, h % 3), j = F(fa, (h % 3 + 1) % 3), k = F(fa, (h % 3 + 2) % 3);
    const int l = F(fb, (t % 3 + 2) % 3);
    if (k == l || i == j) return false;  // would join a vertex to itself
    // Unfold the two triangles into the plane: i at the origin, j on the x axis.
    const double lij = length[h], ljk = length[h1], lki = length[h2], lil = length[t1], llj = length[t2];
    const double xk = (lij * lij + lki * lki - ljk * ljk) / (2.0 * lij);
    const double yk = std::sqrt(std::max(lki * lki - xk * xk, 0.0));
    const double xl = (lij * lij + lil * lil - llj * llj) / (2.0 * lij);
    const double yl = -std::sqrt(std::max(lil * lil - xl * xl, 0.0));
    const double lkl = std::hypot(xk - xl, yk - yl);
    if (!(lkl > 0.0) || !std::isfinite(lkl)) return false;
    // The outer half-edges and their twins before the faces are rewritten.
    const int outer[4] = {h2, t1, t2, h1};  // k->i, i->l, l->j, j->k
    int outer_twin[4];
    double outer_length[4];
    for (int q = 0; q < 4; ++q) outer_twin[q] = twin[outer[q]], outer_length[q] = length[outer[q]];
    // Face a = (k, i, l): k->i, i->l, l->k; face b = (l, j, k): l->j, j->k, k->l.
    F.row(fa) << k, i, l;
    F.row(fb) << l, j, k;
    const int placed[4] = {3 * fa, 3 * fa + 1, 3 * fb, 3 * fb + 1};
    for (int q = 0; q < 4; ++q) {
      length[placed[q]] = outer_length[q];
      twin[placed[q]] = outer_twin[q];
      if (outer_twin[q] >= 0) twin[outer_twin[q]] = placed[q];
    }
    length[3 * fa + 2] = length[3 * fb + 2] = lkl;
    twin[3 * fa + 2] = 3 * fb + 2;
    twin[3 * fb + 2] = 3 * fa + 2;
    return true;
  }
};

Triangulation triangulation(const Vertices& V, const Faces& F) {
  Triangulation T{F, std::vector<int>(3 * F.rows(), -1), std::vector<double>(3 * F.rows())};
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      T.length[3 * f + k] = (V.row(F(f, (k + 1) % 3)) - V.row(F(f, k))).norm();
  // The half-edges by the vertex they leave, each as (where it goes, half-edge).
  using Half = std::pair<int, int>;
  const SortedBuckets<Half> leaving = sorted_buckets<Half>(static_cast<int>(V.rows()), [&](auto add) {
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) add(F(f, k), Half{F(f, (k + 1) % 3), static_cast<int>(3 * f + k)});
  });
  // The half-edges a -> b: how many, and the first.
  auto halves = [&](int a, int b) {
    const auto first = leaving.values.begin() + static_cast<std::ptrdiff_t>(leaving.offsets[a]);
    const auto last = leaving.values.begin() + static_cast<std::ptrdiff_t>(leaving.offsets[a + 1]);
    const auto range = std::equal_range(first, last, Half{b, -1},
                                        [](const Half& x, const Half& y) { return x.first < y.first; });
    return std::make_pair(range.second - range.first, range.first);
  };
  for (int a = 0; a < static_cast<int>(V.rows()); ++a)
    for (std::size_t e = leaving.offsets[a]; e < leaving.offsets[a + 1]; ++e) {
      const auto [b, h] = leaving.values[e];
      if (a == b) continue;
      const auto [same, unused] = halves(a, b);
      const auto [opposite, found] = halves(b, a);
      // An edge of exactly two faces, consistently oriented: the only kind that can be flipped.
      if (same == 1 && opposite == 1) T.twin[h] = found->second;
    }
  return T;
}

}  // namespace

const char* to_string(WeightScheme scheme) {
  switch (scheme) {
    case WeightScheme::cotan:
      return "cotan";
    case WeightScheme::clamped:
      return "clamped";
    case WeightScheme::intrinsic:
      return "intrinsic";
  }
  return "?";
}

IntrinsicTriangulation intrinsic_delaunay(const Vertices& V, const Faces& F) {
  Triangulation T = triangulation(V, F);
  const int halves = static_cast<int>(T.twin.size());
  std::deque<int> queue;
  std::vector<bool> queued(halves, false);
  for (int h = 0; h < halves; ++h)
    if (T.twin[h] > h) queue.push_back(h), queued[h] = true;
  IntrinsicTriangulation result;
  // Each flip makes the triangulation strictly "more Delaunay", so this ends; the cap only
  // guards against rounding making two flips undo each other.
  const long cap = 100L * halves + 1000;
  for (long steps = 0; !queue.empty() && steps < cap; ++steps) {
    const int h = queue.front();
    queue.pop_front();
    queued[h] = false;
    if (T.twin[h] < 0) continue;
    if (!(T.weight(h) < -1e-12)) continue;  // weights are scale-free: cotangents
    const int fa = face_of(h), fb = face_of(T.twin[h]);
    if (!T.flip(h)) continue;
    ++result.flips;
    // The four outer edges of the two new faces may no longer be Delaunay.
    for (int e : {3 * fa, 3 * fa + 1, 3 * fb, 3 * fb + 1}) {
      const int t = T.twin[e];
      if (t < 0) continue;
      const int key = std::min(e, t);
      if (!queued[key]) queue.push_back(key), queued[key] = true;
    }
    // The flipped edge is stored at 3 fa + 2 / 3 fb + 2 now; it is Delaunay by construction.
  }
  result.F = T.F;
  result.C.resize(T.F.rows(), 3);
  for (Eigen::Index f = 0; f < T.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      // Corner k is opposite half-edge 3 f + (k + 1) % 3.
      const int opposite = static_cast<int>(3 * f + (k + 1) % 3);
      result.C(f, k) =
          half_cotangent(T.length[next(opposite)], T.length[previous(opposite)], T.length[opposite]);
    }
  return result;
}

namespace {
// Per face and corner, the undirected edge opposite it: sorted so that equal edges are adjacent.
std::vector<std::tuple<int, int, int>> corner_edges(const Faces& F) {
  const int vertex_count = F.rows() > 0 ? F.maxCoeff() + 1 : 0;
  // (max, 3 f + k) under min: sorted by buckets, in the order of sorting the triples whole.
  const SortedBuckets<std::pair<int, int>> by_low = sorted_buckets<std::pair<int, int>>(vertex_count, [&](auto add) {
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
        add(std::min(a, b), std::pair<int, int>(std::max(a, b), static_cast<int>(3 * f + k)));
      }
  });
  std::vector<std::tuple<int, int, int>> edges;  // (min, max, 3 f + k)
  edges.reserve(by_low.values.size());
  for (int v = 0; v < vertex_count; ++v)
    for (std::size_t e = by_low.offsets[v]; e < by_low.offsets[v + 1]; ++e)
      edges.emplace_back(v, by_low.values[e].first, by_low.values[e].second);
  return edges;
}

// Calls `edge(first, last)` for each run of corners sharing an edge.
template <class Edge>
void for_each_edge(const std::vector<std::tuple<int, int, int>>& edges, Edge edge) {
  for (size_t e = 0; e < edges.size();) {
    size_t end = e + 1;
    while (end < edges.size() && std::get<0>(edges[end]) == std::get<0>(edges[e]) &&
           std::get<1>(edges[end]) == std::get<1>(edges[e]))
      ++end;
    edge(e, end);
    e = end;
  }
}

double corner_weight(const FaceWeights& C, int corner) { return C(corner / 3, corner % 3); }
}  // namespace

int negative_weights(const Faces& F, const FaceWeights& C) {
  const auto edges = corner_edges(F);
  int negative = 0;
  for_each_edge(edges, [&](size_t first, size_t last) {
    double w = 0.0;
    for (size_t c = first; c < last; ++c) w += corner_weight(C, std::get<2>(edges[c]));
    negative += w < 0.0;
  });
  return negative;
}

EdgeWeights edge_weights(const Vertices& V, const Faces& F, Weights requested) {
  EdgeWeights w;
  w.F = F;
  w.C = cotangent_weights(V, F);
  w.negative = negative_weights(F, w.C);
  switch (requested) {
    case Weights::cotan:
      w.scheme = WeightScheme::cotan;
      break;
    case Weights::clamped:
      w.scheme = WeightScheme::clamped;
      break;
    case Weights::intrinsic:
      w.scheme = WeightScheme::intrinsic;
      break;
    case Weights::automatic:
      w.scheme = w.negative > 0 ? WeightScheme::clamped : WeightScheme::cotan;
      break;
  }
  if (w.scheme == WeightScheme::intrinsic) {
    IntrinsicTriangulation T = intrinsic_delaunay(V, F);
    w.F = std::move(T.F);
    w.C = std::move(T.C);
    w.flips = T.flips;
  }
  // Every face's share clamped: each term of the energy, local and global, is then >= 0.
  if (w.scheme != WeightScheme::cotan) w.C = w.C.cwiseMax(0.0);
  return w;
}

}  // namespace cubist
