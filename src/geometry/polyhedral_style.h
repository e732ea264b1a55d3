// The polyhedral style's z-step over T = double or Lanes: the exact projection onto a scaled
// polyhedron and its support function (the style itself: cubist/style.h).
#pragma once

#include <limits>

#include <Eigen/Core>

#include "cubist/style.h"
#include "util/fixed_matrix.h"

namespace cubist {

template <class T>
[[gnu::always_inline]] inline T dot(const Eigen::Vector3d& a, const Vec3<T>& x) {
  return a(0) * x.e[0] + a(1) * x.e[1] + a(2) * x.e[2];
}

// The nearest point to x of t P (t >= 0), exactly: x itself inside; otherwise the nearest of the
// orthogonal projections onto the faces that land inside their face and the nearest points of
// all edges. Branch-free, so that it runs on Lanes as on double.
template <class T>
[[gnu::always_inline]] inline Vec3<T> project_onto_scaled(const PolyhedralStyle& P, const Vec3<T>& x, T t) {
  const T zero = constant<T>(0.0);
  auto inside = zero == zero;
  T best = constant<T>(std::numeric_limits<double>::infinity());
  Vec3<T> nearest = x;
  const int sides = P.max_sides();
  for (std::size_t m = 0; m < P.faces().size(); ++m) {
    const StylePlane& face = P.faces()[m];
    const T excess = dot(face.normal, x) - t * face.distance;
    inside = mask_and(inside, excess <= zero);
    Vec3<T> q;
    for (int c = 0; c < 3; ++c) q.e[c] = x.e[c] - excess * face.normal(c);
    auto on_face = excess > zero;
    for (int j = 0; j < sides; ++j) {
      const StylePlane& side = P.sides()[m * sides + j];
      on_face = mask_and(on_face, dot(side.normal, q) <= t * side.distance);
    }
    const auto better = mask_and(on_face, excess * excess < best);
    best = select(better, excess * excess, best);
    nearest = select(better, q, nearest);
  }
  for (const StyleEdge& edge : P.edges()) {
    const double inverse_length2 = 1.0 / edge.direction.squaredNorm();
    Vec3<T> r;
    for (int c = 0; c < 3; ++c) r.e[c] = x.e[c] - t * edge.start(c);
    // The edge of t P runs from t start over s direction, s in [0, t].
    const T s = min(max(dot(edge.direction, r) * inverse_length2, zero), t);
    Vec3<T> p, gap;
    for (int c = 0; c < 3; ++c) {
      p.e[c] = t * edge.start(c) + s * edge.direction(c);
      gap.e[c] = x.e[c] - p.e[c];
    }
    const T d2 = dot(gap, gap);
    const auto better = d2 < best;
    best = select(better, d2, best);
    nearest = select(better, p, nearest);
  }
  return select(inside, x, nearest);
}

// The proximal operator of t h_P: argmin_z 1/2 |z - x|^2 + t h_P(z) = x - proj_{tP}(x).
template <class T>
[[gnu::always_inline]] inline Vec3<T> polyhedral_shrink(const PolyhedralStyle& P, const Vec3<T>& x, T t) {
  return x - project_onto_scaled(P, x, t);
}

// h_P(y) over T.
template <class T>
[[gnu::always_inline]] inline T support(const PolyhedralStyle& P, const Vec3<T>& y) {
  T best = constant<T>(-std::numeric_limits<double>::infinity());
  for (const Eigen::Vector3d& v : P.vertices()) best = max(best, dot(v, y));
  return best;
}

}  // namespace cubist
