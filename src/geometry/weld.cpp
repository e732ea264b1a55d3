#include "cubist/weld.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "cubist/error.h"

namespace cubist {

namespace {

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

int component_count(int vertex_count, const Faces& F) {
  std::vector<int> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> used(vertex_count, false);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      used[F(f, k)] = true;
      parent[find_root(parent, F(f, k))] = find_root(parent, F(f, 0));
    }
  int count = 0;
  for (int v = 0; v < vertex_count; ++v) count += used[v] && find_root(parent, v) == v;
  return count;
}

// The welded vertices by grid cell: an open-addressed table from a cell to the last welded vertex
// put in it, and per welded vertex the one put there before it. (A std::unordered_map holding a
// vector per cell took 2.2 s of CPU for the 27 lookups a vertex at 643k vertices; this, 0.7 s.)
class CellLists {
public:
  explicit CellLists(Eigen::Index vertices) {
    std::size_t capacity = 16;
    int bits = 4;
    for (; capacity < static_cast<std::size_t>(vertices) + static_cast<std::size_t>(vertices) / 2; ++bits)
      capacity *= 2;
    slots_.resize(capacity);
    mask_ = capacity - 1;
    shift_ = 64 - bits;
    earlier_.reserve(static_cast<std::size_t>(vertices));
  }
  // The last welded vertex put in `cell`, or -1; earlier() walks back from it.
  int last(const Eigen::Array3i& cell) const {
    const Slot& slot = slots_[find(cell)];
    return slot.last;
  }
  int earlier(int welded) const { return earlier_[welded]; }
  // Welded vertices are added in their order, 0, 1, 2, ...: in a cell, or in none (add_outside).
  void add_outside() { earlier_.push_back(-1); }
  void add(const Eigen::Array3i& cell, int welded) {
    Slot& slot = slots_[find(cell)];
    earlier_.push_back(slot.last);
    slot.cell = cell;
    slot.last = welded;
  }

private:
  struct Slot {
    Eigen::Array3i cell = Eigen::Array3i::Zero();
    int last = -1;  // -1: the slot is free
  };
  // The slot that holds `cell`, or the free one where it would go.
  std::size_t find(const Eigen::Array3i& cell) const {
    const std::uint64_t mixed =
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cell(0))) * 73856093u) ^
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cell(1))) * 19349663u) ^
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cell(2))) * 83492791u);
    std::size_t i = static_cast<std::size_t>((mixed * 0x9e3779b97f4a7c15ULL) >> shift_);  // Fibonacci hashing
    while (slots_[i].last >= 0 && !(slots_[i].cell == cell).all()) i = (i + 1) & mask_;
    return i;
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  int shift_ = 0;
  std::vector<int> earlier_;
};

// The welded vertex of each input vertex: the first earlier welded vertex within `tolerance`
// (its first copy's position), found among the grid cells around it.
std::vector<int> weld_map(const Vertices& V, double tolerance, const Eigen::RowVector3d& lowest,
                          std::vector<int>& first_copy) {
  const Eigen::Index n = V.rows();
  std::vector<int> of_input(n);
  if (tolerance == 0.0) {
    // Exact: equal rows sort next to each other; ties keep the input order (stable).
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    auto less = [&](int a, int b) {
      for (int c = 0; c < 3; ++c)
        if (V(a, c) != V(b, c)) return V(a, c) < V(b, c);
      return false;
    };
    std::stable_sort(order.begin(), order.end(), less);
    int leader = -1;  // the first input vertex of the group of equal positions being read
    for (Eigen::Index k = 0; k < n; ++k) {
      if (k == 0 || less(order[k - 1], order[k])) leader = order[k];
      of_input[order[k]] = leader;
    }
    // Number the groups in the input order of their first vertices.
    std::vector<int> number(n, -1);
    for (Eigen::Index v = 0; v < n; ++v) {
      int& group = number[of_input[v]];
      if (group < 0) {
        group = static_cast<int>(first_copy.size());
        first_copy.push_back(static_cast<int>(v));
      }
      of_input[v] = group;
    }
    return of_input;
  }
  // Cells of twice the tolerance: the ball around a vertex reaches at most two cells along each
  // axis, eight in all (with cells of the tolerance it reached 27, and the lookups were most of
  // the weld's time). The bounds have a margin against rounding in the coordinates' own scale.
  const double side = 2.0 * tolerance;
  CellLists cells(n);
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Array3d at = (V.row(v) - lowest).transpose().array();
    const Eigen::Array3d scaled = (at / side).floor();
    if (!(scaled.abs() < 1 << 30).all()) {  // far outside the used box (a stray vertex): alone
      of_input[v] = static_cast<int>(first_copy.size());
      first_copy.push_back(static_cast<int>(v));
      cells.add_outside();
      continue;
    }
    const Eigen::Array3i cell = scaled.cast<int>();
    const Eigen::Array3d reach = tolerance * (1.0 + 1e-9) + 8.0 * DBL_EPSILON * (at.abs() + tolerance);
    const Eigen::Array3i low = ((at - reach) / side).floor().cast<int>().max(cell - 1);
    const Eigen::Array3i high = ((at + reach) / side).floor().cast<int>().min(cell + 1);
    int found = -1;  // the earliest welded vertex within the tolerance
    for (int x = low(0); x <= high(0); ++x)
      for (int y = low(1); y <= high(1); ++y)
        for (int z = low(2); z <= high(2); ++z)
          for (int w = cells.last(Eigen::Array3i(x, y, z)); w >= 0; w = cells.earlier(w))
            if ((found < 0 || w < found) && (V.row(first_copy[w]) - V.row(v)).norm() <= tolerance) found = w;
    if (found < 0) {
      found = static_cast<int>(first_copy.size());
      first_copy.push_back(static_cast<int>(v));
      cells.add(cell, found);
    }
    of_input[v] = found;
  }
  return of_input;
}

}  // namespace

Weld weld_vertices(const Vertices& V, const Faces& F, double tolerance, bool weld) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw InputError("the weld tolerance must be finite and >= 0");
  Weld w;
  if (weld) {
    // The grid spans the vertices faces use: a stray vertex far away (at 3e5 beside a unit
    // sphere, or at 1e300) neither widens the tolerance's scale nor the cells' range. Cells are
    // counted in ints: a tolerance below 1e-9 of the extent is taken as exact.
    const auto used = referenced_vertices(static_cast<int>(V.rows()), F);
    Eigen::RowVector3d lowest = Eigen::RowVector3d::Constant(HUGE_VAL), highest = -lowest;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (used(i)) {
        lowest = lowest.cwiseMin(V.row(i));
        highest = highest.cwiseMax(V.row(i));
      }
    const double extent = (highest.array() >= lowest.array()).all() ? (highest - lowest).maxCoeff() : 0.0;
    if (!(extent > 0.0)) lowest.setZero();
    w.of_input = weld_map(V, tolerance > 1e-9 * extent ? tolerance : 0.0, lowest, w.first_copy);
  } else {
    w.of_input.resize(V.rows());
    std::iota(w.of_input.begin(), w.of_input.end(), 0);
    w.first_copy = w.of_input;
  }
  const int welded = static_cast<int>(w.first_copy.size());
  w.merged = static_cast<int>(V.rows()) - welded;
  w.V.resize(welded, 3);
  for (int k = 0; k < welded; ++k) w.V.row(k) = V.row(w.first_copy[k]);
  w.F.resize(F.rows(), 3);
  Eigen::Index kept = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = w.of_input[F(f, 0)], b = w.of_input[F(f, 1)], c = w.of_input[F(f, 2)];
    if (a == b || b == c || c == a) {
      ++w.collapsed_faces;
      continue;
    }
    w.F.row(kept++) << a, b, c;
  }
  w.F.conservativeResize(kept, 3);
  w.components = component_count(welded, w.F);
  return w;
}

Vertices Weld::scatter(const Vertices& welded) const {
  Vertices out(static_cast<Eigen::Index>(of_input.size()), 3);
  for (size_t i = 0; i < of_input.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = welded.row(of_input[i]);
  return out;
}

Eigen::VectorXd Weld::mean_over_copies(const Eigen::VectorXd& per_input) const {
  const auto welded = static_cast<Eigen::Index>(first_copy.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(welded), count = Eigen::VectorXd::Zero(welded);
  for (size_t i = 0; i < of_input.size(); ++i) {
    sum(of_input[i]) += per_input(static_cast<Eigen::Index>(i));
    count(of_input[i]) += 1.0;
  }
  return sum.cwiseQuotient(count);
}

double weld_tolerance(const Vertices& V, const Faces& F, double fraction) {
  const auto used = referenced_vertices(static_cast<int>(V.rows()), F);
  Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(HUGE_VAL), hi = -lo;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (used(i)) {
      lo = lo.cwiseMin(V.row(i));
      hi = hi.cwiseMax(V.row(i));
    }
  if (!(hi.array() >= lo.array()).all()) return 0.0;  // no vertex in use
  const double diagonal = (hi - lo).stableNorm();
  return std::isfinite(diagonal) ? fraction * diagonal : 0.0;
}

}  // namespace cubist
