// The numeric factorisation behind SupernodalFactor: left-looking supernodal LDL^T. Each
// supernode gathers its columns of A and the updates of the supernodes below it in the
// elimination tree into one dense panel, factors it, and writes its values straight to their
// place in the layout the solves read. The updates and the panel's factorisation are dense
// matrix products (Eigen's) wherever they are large. Row by row (up-looking, as Eigen's
// SimplicialLDLT), the 1M-vertex bumpy sphere's factor, 3.5e10 multiply-adds, most of them in
// separators up to 2478 columns wide, took 12.6 s; this way 2.9 s.
#include <algorithm>
#include <limits>
#include <vector>

#include <omp.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cubist/error.h"
#include "solver/supernodal_factor.h"
#include "util/free_memory.h"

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

// A's lower triangle by columns (the upper one, which is what is stored, read by rows), and
// its diagonal.
struct LowerColumns {
  std::vector<int> start, row;
  std::vector<double> value, diagonal;
};

static LowerColumns lower_columns(const Eigen::SparseMatrix<double>& A) {
  const int n = static_cast<int>(A.cols());
  LowerColumns lower{std::vector<int>(n + 1, 0), {}, {}, std::vector<double>(n, 0.0)};
  for (int k = 0; k < n; ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
      if (it.row() < k) ++lower.start[it.row() + 1];
  for (int i = 0; i < n; ++i) lower.start[i + 1] += lower.start[i];
  lower.row.resize(lower.start[n]);
  lower.value.resize(lower.start[n]);
  std::vector<int> fill(lower.start.begin(), lower.start.end() - 1);
  for (int k = 0; k < n; ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      const int i = static_cast<int>(it.row());
      if (i == k) lower.diagonal[k] += it.value();
      if (i >= k) continue;  // the upper triangle is read; a full matrix may be given too
      lower.row[fill[i]] = k;
      lower.value[fill[i]++] = it.value();
    }
  return lower;
}

namespace {
using ColumnMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Below this many multiply-adds an update or a panel is done in plain loops: Eigen's products
// pay for packing their operands.
constexpr long dense_threshold = 16384;
// Columns of an update computed at once: bounds the product's buffer whatever the widths.
constexpr int update_columns = 128;

// In-place LDL^T of a column-major panel of `width` columns and `height` >= width rows: on
// return its columns hold L's below the diagonal and D on it. False where a pivot is not positive.
bool factor_panel(double* panel, int height, int width) {
  Eigen::Map<ColumnMajor> P(panel, height, width);
  if (static_cast<long>(width) * width * height <= dense_threshold) {
    for (int t = 0; t < width; ++t) {
      const double d = P(t, t);
      if (!(d > 0.0)) return false;
      for (int c = t + 1; c < width; ++c) {
        const double l = P(c, t) / d;
        for (int r = c; r < height; ++r) P(r, c) -= P(r, t) * l;
      }
      for (int r = t + 1; r < height; ++r) P(r, t) /= d;
    }
    return true;
  }
  // L L^T by Eigen's blocked Cholesky, the rows below by a triangular solve, then L D L^T by
  // scaling each column by its diagonal.
  auto top = P.topRows(width);
  Eigen::LLT<Eigen::Ref<ColumnMajor>> llt(top);
  if (llt.info() != Eigen::Success) return false;
  auto below = P.bottomRows(height - width);
  top.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(below);
  for (int t = 0; t < width; ++t) {
    const double s = P(t, t);
    if (!(s > 0.0)) return false;
    P.col(t).tail(height - t - 1) /= s;
    P(t, t) = s * s;
  }
  return true;
}
}  // namespace

// What one thread needs for a supernode: where each row sits in the panel, the panel, and the
// buffers of an update.
struct SupernodalFactor::PanelWork {
  std::vector<int> position;
  std::vector<double> panel, scaled, product;
};

// Which supernodes update which: for supernode s, the supernodes d below it whose rows reach
// its columns, in increasing order, each with the first of its rows there.
struct SupernodalFactor::Updates {
  std::vector<int> start, node, first_row;
};

void SupernodalFactor::symbolic_rows(const LowerColumns& lower, const std::vector<int>& parent,
                                     const std::vector<int>& node_of, Updates& updates) {
  const int count = static_cast<int>(nodes_.size());
  std::vector<int> first_child, next_sibling;
  children_of(parent, first_child, next_sibling);
  // A supernode's rows below it: those of A's columns in it and those of its children, past its
  // last column.
  std::vector<int> mark(static_cast<std::size_t>(size()), -1);
  for (int s = 0; s < count; ++s) {
    const Supernode& node = nodes_[s];
    const int last = node.first_column + node.columns - 1;
    int* out = rows_.data() + node.row_begin;
    int found = 0;
    auto take = [&](int k) {
      if (k <= last || mark[k] == s) return;
      check(found < node.row_end - node.row_begin, "a supernode has more rows than its column counts");
      mark[k] = s;
      out[found++] = k;
    };
    for (int j = node.first_column; j <= last; ++j)
      for (int p = lower.start[j]; p < lower.start[j + 1]; ++p) take(lower.row[p]);
    for (int c = first_child[s]; c >= 0; c = next_sibling[c])
      for (int p = nodes_[c].row_begin; p < nodes_[c].row_end; ++p) take(rows_[p]);
    check(found == node.row_end - node.row_begin, "a supernode's rows were not all named");
    std::sort(out, out + found);
  }
  // Each supernode's rows fall in runs, one per supernode above it that they update.
  updates.start.assign(count + 1, 0);
  auto runs = [&](int d, auto&& visit) {
    const Supernode& node = nodes_[d];
    for (int p = node.row_begin; p < node.row_end;) {
      const int s = node_of[rows_[p]];
      visit(s, p - node.row_begin);
      const int end = nodes_[s].first_column + nodes_[s].columns;
      while (p < node.row_end && rows_[p] < end) ++p;
    }
  };
  for (int d = 0; d < count; ++d) runs(d, [&](int s, int) { ++updates.start[s + 1]; });
  for (int s = 0; s < count; ++s) updates.start[s + 1] += updates.start[s];
  updates.node.resize(updates.start[count]);
  updates.first_row.resize(updates.start[count]);
  std::vector<int> fill(updates.start.begin(), updates.start.end() - 1);
  for (int d = 0; d < count; ++d)
    runs(d, [&](int s, int first) {
      updates.node[fill[s]] = d;
      updates.first_row[fill[s]++] = first;
    });
}

bool SupernodalFactor::factor_supernode(int s, const LowerColumns& lower, const Updates& updates,
                                        std::vector<double>& D, PanelWork& work) {
  const Supernode& node = nodes_[s];
  const int width = node.columns, below = node.row_end - node.row_begin, height = width + below;
  const int first = node.first_column, end = first + width;
  const int* rows = rows_.data() + node.row_begin;
  for (int t = 0; t < width; ++t) work.position[first + t] = t;
  for (int b = 0; b < below; ++b) work.position[rows[b]] = width + b;
  work.panel.assign(static_cast<std::size_t>(height) * width, 0.0);
  Eigen::Map<ColumnMajor> P(work.panel.data(), height, width);
  for (int t = 0; t < width; ++t) {
    P(t, t) = lower.diagonal[first + t];
    for (int p = lower.start[first + t]; p < lower.start[first + t + 1]; ++p)
      P(work.position[lower.row[p]], t) += lower.value[p];
  }
  // Each supernode below subtracts L_d(rows from here on) D_d L_d(rows in these columns)^T.
  for (int u = updates.start[s]; u < updates.start[s + 1]; ++u) {
    const Supernode& d = nodes_[updates.node[u]];
    const int wd = d.columns, from = updates.first_row[u], m = d.row_end - d.row_begin - from;
    const int* d_rows = rows_.data() + d.row_begin + from;
    int k = 0;
    while (k < m && d_rows[k] < end) ++k;
    const double* L = values() + d.block + static_cast<std::ptrdiff_t>(wd) * (wd - 1) / 2 +
                      static_cast<std::ptrdiff_t>(from) * wd;
    const double* Dd = D.data() + d.first_column;
    for (int c0 = 0; c0 < k; c0 += update_columns) {
      const int kc = std::min(update_columns, k - c0), mc = m - c0;
      const double* Lc = L + static_cast<std::ptrdiff_t>(c0) * wd;
      if (static_cast<long>(mc) * kc * wd <= dense_threshold) {
        for (int c = 0; c < kc; ++c) {
          double* column = &P(0, work.position[d_rows[c0 + c]]);
          for (int r = c; r < mc; ++r) {
            double sum = 0.0;
            for (int t = 0; t < wd; ++t)
              sum += Lc[static_cast<std::ptrdiff_t>(r) * wd + t] * Dd[t] * Lc[c * wd + t];
            column[work.position[d_rows[c0 + r]]] -= sum;
          }
        }
        continue;
      }
      work.scaled.resize(static_cast<std::size_t>(kc) * wd);
      work.product.resize(static_cast<std::size_t>(mc) * kc);
      Eigen::Map<const RowMajor> rows_from(Lc, mc, wd);
      Eigen::Map<RowMajor> scaled(work.scaled.data(), kc, wd);
      scaled = rows_from.topRows(kc) * Eigen::Map<const Eigen::VectorXd>(Dd, wd).asDiagonal();
      Eigen::Map<ColumnMajor> product(work.product.data(), mc, kc);
      product.noalias() = rows_from * scaled.transpose();
      for (int c = 0; c < kc; ++c) {
        double* column = &P(0, work.position[d_rows[c0 + c]]);
        for (int r = c; r < mc; ++r) column[work.position[d_rows[c0 + r]]] -= product(r, c);
      }
    }
  }
  if (!factor_panel(work.panel.data(), height, width)) return false;
  double* v = values() + node.block;
  for (int t = 0; t < width; ++t) {
    D[first + t] = P(t, t);
    for (int r = t + 1; r < width; ++r) *v++ = P(r, t);  // the diagonal block, column by column
  }
  for (int b = 0; b < below; ++b)  // then one row of `width` values per row below
    for (int t = 0; t < width; ++t) *v++ = P(width + b, t);
  return true;
}

SupernodalFactor::SupernodalFactor(Eigen::SparseMatrix<double>&& matrix) {
  const int n = static_cast<int>(matrix.cols());
  check(matrix.rows() == n && matrix.isCompressed(), "the matrix to factor must be square and compressed");
  const Symbolic tree = symbolic(matrix);
  // A is read once more, by columns of its lower triangle, and freed: at a million vertices it
  // is 50 MB less while the factor's values fill.
  const LowerColumns lower = lower_columns(matrix);
  release(matrix);
  std::vector<int> node_of(n);

  // Column j joins j-1's supernode when j-1's rows are j followed by exactly j's rows: j is its
  // parent and it has one row more.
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
    node.row_begin = static_cast<int>(row_count);
    node.row_end = static_cast<int>(row_count + below);
    row_count += below;
    widest_ = std::max(widest_, node.columns);
  }
  values_memory_ = LargeBuffer(static_cast<std::size_t>(value_count) * sizeof(double));
  value_count_ = value_count;
  rows_.resize(static_cast<std::size_t>(row_count));
  inverse_D_.resize(n);

  // A node's parent: the node of its last column's parent, its first row below.
  std::vector<int> parent(nodes_.size(), -1);
  for (std::size_t s = 0; s < nodes_.size(); ++s) {
    const int above = tree.parent[nodes_[s].first_column + nodes_[s].columns - 1];
    if (above >= 0) parent[s] = node_of[above];
  }
  {
    Updates updates;  // freed with the panels, once every supernode is factored
    symbolic_rows(lower, parent, node_of, updates);
    split(parent);

    // The parts of the split, deepest first, those of one depth side by side (as the solve,
    // above some 20k columns). A supernode reads only the supernodes below it, done at a greater
    // depth or earlier in its own part, and writes only its own values: the factor is the same
    // bit for bit on any number of threads.
    std::vector<double> D(n);
    const bool parallel = n > 20000 && omp_get_max_threads() > 1;
    const int threads = parallel ? std::min(omp_get_max_threads(), 16) : 1;
    std::vector<PanelWork> work(static_cast<std::size_t>(threads));
    std::vector<int> failed(parts_.size(), -1);
    for (int depth = static_cast<int>(parts_at_depth_.size()) - 1; depth >= 0; --depth) {
      const std::vector<int>& level = parts_at_depth_[depth];
      const int count = static_cast<int>(level.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && count > 1)
      for (int k = 0; k < count; ++k) {
        // Eigen's products take their threads from this task's setting: a part alone at its
        // depth may share its large products out; below the threshold, or beside other parts,
        // they stay on this thread (on a small mesh a team started per product cost more than
        // the whole factorisation).
        omp_set_num_threads(count == 1 ? threads : 1);
        PanelWork& mine = work[static_cast<std::size_t>(omp_get_thread_num())];
        if (mine.position.empty()) mine.position.resize(static_cast<std::size_t>(n));
        for (int s : parts_[level[k]].nodes)
          if (failed[level[k]] < 0 && !factor_supernode(s, lower, updates, D, mine))
            failed[level[k]] = nodes_[s].first_column;
      }
      if (*std::max_element(failed.begin(), failed.end()) >= 0)
        throw InternalError(
            "the reduced Laplacian is not positive definite; is every connected component pinned?");
    }
    for (int j = 0; j < n; ++j) inverse_D_(j) = 1.0 / D[j];
  }
  mark_separator_rows();
}

}  // namespace cubist
