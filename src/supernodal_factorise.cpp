// The numeric factorisation behind SupernodalFactor: up-looking LDL^T, row by row (the algorithm
// of Eigen's SimplicialLDLT and of Davis's LDL), with every value written straight to its place
// in the supernodal layout the solves read. Eigen's factor first holds a row index beside every
// value (at 643k vertices 103 MB on top of the 206 MB of values) and is then rearranged; here
// the row indices exist once per supernode from the start.
#include <algorithm>
#include <limits>

#include "cubist/error.h"
#include "supernodal_factor.h"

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

SupernodalFactor::SupernodalFactor(const Eigen::SparseMatrix<double>& A) {
  const int n = static_cast<int>(A.cols());
  check(A.rows() == n && A.isCompressed(), "the matrix to factor must be square and compressed");
  const Symbolic tree = symbolic(A);

  // Column j joins j-1's supernode when j-1's rows are j followed by exactly j's rows: j is its
  // parent and it has one row more.
  std::vector<int> node_of(n);
  for (int j = 0; j < n; ++j) {
    const bool nested = j > 0 && tree.parent[j - 1] == j && tree.count[j - 1] == tree.count[j] + 1;
    if (!nested) nodes_.push_back({j, 0, 0, 0, 0, 0});
    ++nodes_.back().columns;
    node_of[j] = static_cast<int>(nodes_.size()) - 1;
  }
  std::int64_t value_count = 0, row_count = 0;
  for (Supernode& node : nodes_) {
    const std::int64_t width = node.columns, below = tree.count[node.first_column + node.columns - 1];
    node.block = value_count;
    value_count += width * (width - 1) / 2 + width * below;
    check(row_count + below < std::numeric_limits<int>::max(), "the factor has too many rows to index");
    node.row_begin = node.row_end = static_cast<int>(row_count);  // row_end grows as rows arrive
    row_count += below;
    widest_ = std::max(widest_, node.columns);
  }
  values_.resize(static_cast<std::size_t>(value_count));
  rows_.resize(static_cast<std::size_t>(row_count));

  std::vector<double> y(n, 0.0), D(n);
  std::vector<int> pattern(n), visited(n, -1), filled(n, 0);
  for (int k = 0; k < n; ++k) {
    // The nonzeros of row k of L, in an order where every column comes after those that update
    // it (descendants before ancestors), and A's column k scattered into y.
    int top = n;
    visited[k] = k;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      int i = static_cast<int>(it.row());
      if (i > k) continue;  // the upper triangle is read; a full matrix may be given too
      y[i] += it.value();
      int length = 0;
      for (; visited[i] != k; i = tree.parent[i]) {
        pattern[length++] = i;
        visited[i] = k;
      }
      while (length > 0) pattern[--top] = pattern[--length];
    }
    double d = y[k];
    y[k] = 0.0;
    for (; top < n; ++top) {
      const int i = pattern[top];
      const double yi = y[i];
      y[i] = 0.0;
      Supernode& node = nodes_[node_of[i]];
      const int t = i - node.first_column, width = node.columns, in_block = width - 1 - t;
      // Column t's values: its rows inside the diagonal block contiguously, then one value in
      // each row below the block, `width` apart.
      double* block_column = values_.data() + node.block + static_cast<std::ptrdiff_t>(t) * (width - 1) -
                             static_cast<std::ptrdiff_t>(t) * (t - 1) / 2;
      double* below = values_.data() + node.block + static_cast<std::ptrdiff_t>(width) * (width - 1) / 2 + t;
      const int* rows = rows_.data() + node.row_begin;
      const int done = filled[i];
      const int inside = std::min(done, in_block);
      for (int p = 0; p < inside; ++p) y[i + 1 + p] -= block_column[p] * yi;
      for (int b = 0; b < done - in_block; ++b)
        y[rows[b]] -= below[static_cast<std::ptrdiff_t>(b) * width] * yi;
      const double l_ki = yi / D[i];
      d -= l_ki * yi;
      if (done < in_block) {
        block_column[done] = l_ki;
      } else {
        below[static_cast<std::ptrdiff_t>(done - in_block) * width] = l_ki;
        if (t == width - 1) rows_[node.row_end++] = k;  // the last column names the block's rows
      }
      ++filled[i];
    }
    if (!(d > 0.0))
      throw InternalError(
          "the reduced Laplacian is not positive definite; is every connected component pinned?");
    D[k] = d;
  }
  for (int j = 0; j < n; ++j) check(filled[j] == tree.count[j], "the factor's columns were not all filled");

  inverse_D_.resize(n);
  for (int j = 0; j < n; ++j) inverse_D_(j) = 1.0 / D[j];
  std::vector<int> parent(nodes_.size(), -1);
  for (std::size_t s = 0; s < nodes_.size(); ++s)
    if (nodes_[s].row_end > nodes_[s].row_begin) parent[s] = node_of[rows_[nodes_[s].row_begin]];
  split(parent);
}

}  // namespace cubist
