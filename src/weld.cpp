#include "cubist/weld.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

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

struct CellHash {
  size_t operator()(const Eigen::Array3i& c) const {
    return (static_cast<size_t>(c(0)) * 73856093u) ^ (static_cast<size_t>(c(1)) * 19349663u) ^
           (static_cast<size_t>(c(2)) * 83492791u);
  }
};
struct CellEqual {
  bool operator()(const Eigen::Array3i& a, const Eigen::Array3i& b) const { return (a == b).all(); }
};

// The welded vertex of each input vertex: the first earlier welded vertex within `tolerance`
// (its first copy's position), found among the grid cells of side `tolerance` around it.
std::vector<int> weld_map(const Vertices& V, double tolerance, std::vector<int>& first_copy) {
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
  const Eigen::RowVector3d lowest = V.colwise().minCoeff();
  std::unordered_map<Eigen::Array3i, std::vector<int>, CellHash, CellEqual> cells;
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Array3i cell = ((V.row(v) - lowest) / tolerance).array().floor().cast<int>().transpose();
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = cells.find(cell + Eigen::Array3i(dx, dy, dz));
          if (it == cells.end()) continue;
          for (const int w : it->second)
            if ((V.row(first_copy[w]) - V.row(v)).norm() <= tolerance && (found < 0 || w < found)) found = w;
        }
    if (found < 0) {
      found = static_cast<int>(first_copy.size());
      first_copy.push_back(static_cast<int>(v));
      cells[cell].push_back(found);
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
    // Cells are counted in ints: a tolerance below 1e-9 of the extent is taken as exact.
    const double extent = V.rows() > 0 ? (V.colwise().maxCoeff() - V.colwise().minCoeff()).maxCoeff() : 0.0;
    w.of_input = weld_map(V, tolerance > 1e-9 * extent ? tolerance : 0.0, w.first_copy);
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
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(V.rows()), count = Eigen::VectorXd::Zero(V.rows());
  for (size_t i = 0; i < of_input.size(); ++i) {
    sum(of_input[i]) += per_input(static_cast<Eigen::Index>(i));
    count(of_input[i]) += 1.0;
  }
  return sum.cwiseQuotient(count);
}

double weld_tolerance(const Vertices& V, double fraction) {
  if (V.rows() == 0) return 0.0;
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).stableNorm();
  return std::isfinite(diagonal) ? fraction * diagonal : 0.0;
}

}  // namespace cubist
