// The numeric factorisation behind SupernodalFactor: up-looking LDL^T, row by row (the algorithm
// of Eigen's SimplicialLDLT and of Davis's LDL), with every value written straight to its place
// in the supernodal layout the solves read. Eigen's factor first holds a row index beside every
// value (at 643k vertices 103 MB on top of the 206 MB of values) and is then rearranged; here
// the row indices exist once per supernode from the start.
#include <algorithm>
#include <limits>
#include <vector>

#include <omp.h>

#include "cubist/error.h"
#include "solver/supernodal_factor.h"

namespace cubist {

namespace {
// The elimination tree and the nonzeros below the diagonal of each column of L.
struct Symbolic {
  std::vector<int> parent, count;
};

Symbolic symbolic(const Eigen::SparseMatrix<double>& A) {
  const int n = static_cast<int>(A.cols());
  Symbolic s{std::vector<int>(n, -1), std::vector<int>(n, 0)};
  std::vector<int> visited(n, -1);
  for (int k = 0; k < n; ++k) {
    visited[k] = k;
    // Row k of L: the paths from each nonzero A(i, k), i < k, up the tree to k.
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
      for (int i = static_cast<int>(it.row()); i < k && visited[i] != k; i = s.parent[i]) {
        if (s.parent[i] == -1) s.parent[i] = k;
        ++s.count[i];
        visited[i] = k;
      }
  }
  return s;
}
}  // namespace

// Row k's elimination reads and writes only the columns of k's descendants in the elimination
// tree (and y, `visited` and `filled` at those columns): the rows of the parts of one depth of
// the split, unions of disjoint subtrees, touch disjoint parts of every array and can run side
// by side; a separator's rows, ancestors of both its children's, come after them.
struct SupernodalFactor::Elimination {
  const Eigen::SparseMatrix<double>& A;
  const Symbolic& tree;
  std::vector<int> node_of, visited, filled, row_fill;
  std::vector<double> y, D;
};

bool SupernodalFactor::eliminate_row(int k, Elimination& work, int* pattern) {
  const int n = static_cast<int>(work.y.size());
  double* y = work.y.data();
  // The nonzeros of row k of L, in an order where every column comes after those that update it
  // (descendants before ancestors), and A's column k scattered into y.
  int top = n;
  work.visited[k] = k;
  for (Eigen::SparseMatrix<double>::InnerIterator it(work.A, k); it; ++it) {
    int i = static_cast<int>(it.row());
    if (i > k) continue;  // the upper triangle is read; a full matrix may be given too
    y[i] += it.value();
    int length = 0;
    for (; work.visited[i] != k; i = work.tree.parent[i]) {
      pattern[length++] = i;
      work.visited[i] = k;
    }
    while (length > 0) pattern[--top] = pattern[--length];
  }
  double d = y[k];
  y[k] = 0.0;
  for (; top < n; ++top) {
    const int i = pattern[top];
    const double yi = y[i];
    y[i] = 0.0;
    const int s = work.node_of[i];
    const Supernode& node = nodes_[s];
    const int t = i - node.first_column, width = node.columns, in_block = width - 1 - t;
    // Column t's values: its rows inside the diagonal block contiguously, then its rows below
    // the block, contiguously too while the factorisation runs (column by column: a wide
    // separator's rows `width` apart cost a cache miss each); rearranged row by row at the end.
    const std::ptrdiff_t below_count = node.row_end - node.row_begin;
    double* block_column = values() + node.block + static_cast<std::ptrdiff_t>(t) * (width - 1) -
                           static_cast<std::ptrdiff_t>(t) * (t - 1) / 2;
    double* below =
        values() + node.block + static_cast<std::ptrdiff_t>(width) * (width - 1) / 2 + t * below_count;
    const int* rows = rows_.data() + node.row_begin;
    const int done = work.filled[i];
    const int inside = std::min(done, in_block);
    for (int p = 0; p < inside; ++p) y[i + 1 + p] -= block_column[p] * yi;
    for (int b = 0; b < done - in_block; ++b) y[rows[b]] -= below[b] * yi;
    const double l_ki = yi / work.D[i];
    d -= l_ki * yi;
    if (done < in_block) {
      block_column[done] = l_ki;
    } else {
      below[done - in_block] = l_ki;
      if (t == width - 1) rows_[node.row_begin + work.row_fill[s]++] = k;  // the last column names them
    }
    ++work.filled[i];
  }
  work.D[k] = d;
  return d > 0.0;
}

SupernodalFactor::SupernodalFactor(const Eigen::SparseMatrix<double>& A) {
  const int n = static_cast<int>(A.cols());
  check(A.rows() == n && A.isCompressed(), "the matrix to factor must be square and compressed");
  const Symbolic tree = symbolic(A);
  Elimination work{A,
                   tree,
                   std::vector<int>(n),
                   std::vector<int>(n, -1),
                   std::vector<int>(n, 0),
                   {},
                   std::vector<double>(n, 0.0),
                   std::vector<double>(n)};

  // Column j joins j-1's supernode when j-1's rows are j followed by exactly j's rows: j is its
  // parent and it has one row more.
  for (int j = 0; j < n; ++j) {
    const bool nested = j > 0 && tree.parent[j - 1] == j && tree.count[j - 1] == tree.count[j] + 1;
    if (!nested) nodes_.push_back({j, 0, 0, 0, 0, 0});
    ++nodes_.back().columns;
    work.node_of[j] = static_cast<int>(nodes_.size()) - 1;
  }
  std::int64_t value_count = 0, row_count = 0;
  for (Supernode& node : nodes_) {
    const std::int64_t width = node.columns, below = tree.count[node.first_column + node.columns - 1];
    node.block = value_count;
    value_count += width * (width - 1) / 2 + width * below;
    check(row_count + below < std::numeric_limits<int>::max(), "the factor has too many rows to index");
    node.row_begin = static_cast<int>(row_count);
    node.row_end = static_cast<int>(row_count + below);
    row_count += below;
    widest_ = std::max(widest_, node.columns);
  }
  values_memory_ = LargeBuffer(static_cast<std::size_t>(value_count) * sizeof(double));
  value_count_ = value_count;
  rows_.resize(static_cast<std::size_t>(row_count));
  work.row_fill.assign(nodes_.size(), 0);

  // A node's parent: the node of its last column's parent, its first row below.
  std::vector<int> parent(nodes_.size(), -1);
  for (std::size_t s = 0; s < nodes_.size(); ++s) {
    const int above = tree.parent[nodes_[s].first_column + nodes_[s].columns - 1];
    if (above >= 0) parent[s] = work.node_of[above];
  }
  inverse_D_.resize(n);
  split(parent);

  // The parts of the split, deepest first, those of one depth side by side (as the solve, above
  // some 20k columns). Each row's elimination is the same whoever runs it: the factor does not
  // depend on the thread count. A pattern buffer per thread (n each: the rows of a separator
  // reach down to every column below it).
  const bool parallel = n > 20000 && omp_get_max_threads() > 1;
  const int threads = parallel ? std::min(omp_get_max_threads(), 16) : 1;
  std::vector<std::vector<int>> patterns(static_cast<std::size_t>(threads));
  std::vector<int> failed_row(parts_.size(), -1);
  for (int d = static_cast<int>(parts_at_depth_.size()) - 1; d >= 0; --d) {
    const std::vector<int>& level = parts_at_depth_[d];
    const int count = static_cast<int>(level.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && count > 1)
    for (int k = 0; k < count; ++k) {
      std::vector<int>& pattern = patterns[static_cast<std::size_t>(omp_get_thread_num())];
      if (pattern.empty()) pattern.resize(static_cast<std::size_t>(n));
      int& failed = failed_row[static_cast<std::size_t>(level[k])];
      for (int s : parts_[level[k]].nodes)
        for (int row = nodes_[s].first_column; row < nodes_[s].first_column + nodes_[s].columns; ++row)
          if (!eliminate_row(row, work, pattern.data()) && failed < 0) failed = row;
    }
  }
  if (*std::max_element(failed_row.begin(), failed_row.end()) >= 0)
    throw InternalError(
        "the reduced Laplacian is not positive definite; is every connected component pinned?");
  for (int j = 0; j < n; ++j)
    check(work.filled[j] == tree.count[j], "the factor's columns were not all filled");
  for (std::size_t s = 0; s < nodes_.size(); ++s)
    check(work.row_fill[s] == nodes_[s].row_end - nodes_[s].row_begin,
          "a supernode's rows were not all named");

  for (int j = 0; j < n; ++j) inverse_D_(j) = 1.0 / work.D[j];
  rows_below_by_row();
  mark_separator_rows();
}

// The rows below each supernode's diagonal block, held column by column while the factorisation
// wrote them, rearranged into the solves' layout: one row of `columns` values per row below. The
// values are the same; only their places change.
void SupernodalFactor::rows_below_by_row() {
  std::size_t largest = 0;
  for (const Supernode& node : nodes_)
    if (node.columns > 1)
      largest = std::max(largest, static_cast<std::size_t>(node.columns) * (node.row_end - node.row_begin));
  if (largest == 0) return;
  const int count = static_cast<int>(nodes_.size());
#pragma omp parallel if (count > 20000)
  {
    std::vector<double> buffer(largest);
#pragma omp for schedule(dynamic, 256)
    for (int s = 0; s < count; ++s) {
      const Supernode& node = nodes_[static_cast<std::size_t>(s)];
      const Eigen::Index width = node.columns, below = node.row_end - node.row_begin;
      if (width < 2 || below < 2) continue;
      double* v = values() + node.block + width * (width - 1) / 2;
      using ByColumn = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>>;
      using ByRow = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
      ByRow(buffer.data(), below, width) = ByColumn(v, below, width);
      std::copy_n(buffer.data(), below * width, v);
    }
  }
}

}  // namespace cubist
