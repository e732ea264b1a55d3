#include "solver/supernodal_factor.h"

#include <algorithm>

#include "cubist/error.h"

namespace cubist {

// Supernodes in three sets: two unions of elimination subtrees of about equal work and the
// ancestors of both (near the root: the top separators of the nested dissection). A node's rows
// are its ancestors, so the two parts touch their own rows and the separator's only: they run
// side by side, each adding its updates of separator rows into a buffer of its own. The split
// depends on the factor alone, never on the thread count.
void SupernodalFactor::split(const std::vector<int>& parent) {
  const int count = static_cast<int>(nodes_.size());
  std::vector<int> first_child(count, -1), next_sibling(count, -1);
  std::vector<double> work(count), subtree(count);
  for (int s = count - 1; s >= 0; --s) {
    const Supernode& node = nodes_[s];
    work[s] = node.columns * (1.0 + 0.5 * node.columns + (node.row_end - node.row_begin));
    if (parent[s] >= 0) {
      next_sibling[s] = first_child[parent[s]];
      first_child[parent[s]] = s;
    }
  }
  subtree = work;
  for (int s = 0; s < count; ++s)
    if (parent[s] >= 0) subtree[parent[s]] += subtree[s];  // children precede their parent
  double total = 0.0;
  std::vector<int> frontier;
  for (int s = 0; s < count; ++s)
    if (parent[s] < 0) {
      frontier.push_back(s);
      total += subtree[s];
    }
  // Open the largest subtree until the subtrees left can be dealt into two even halves.
  std::vector<bool> separator(count, false);
  double separator_work = 0.0;
  auto larger = [&](int a, int b) { return subtree[a] != subtree[b] ? subtree[a] > subtree[b] : a < b; };
  for (;;) {
    std::sort(frontier.begin(), frontier.end(), larger);
    double half[2] = {0.0, 0.0};
    for (int r : frontier) half[half[1] < half[0] ? 1 : 0] += subtree[r];
    if (frontier.empty() || std::max(half[0], half[1]) <= 0.55 * (half[0] + half[1]) ||
        separator_work > 0.1 * total)
      break;
    const int r = frontier.front();
    frontier.erase(frontier.begin());
    separator[r] = true;
    separator_work += work[r];
    for (int c = first_child[r]; c >= 0; c = next_sibling[c]) frontier.push_back(c);
  }
  std::vector<int> owner(count, -1), stack;
  double half[2] = {0.0, 0.0};
  for (int r : frontier) {
    const int part = half[1] < half[0] ? 1 : 0;
    half[part] += subtree[r];
    stack.push_back(r);
    while (!stack.empty()) {
      const int s = stack.back();
      stack.pop_back();
      owner[s] = part;
      for (int c = first_child[s]; c >= 0; c = next_sibling[c]) stack.push_back(c);
    }
  }
  separator_slot_.assign(inverse_D_.size(), -1);
  separator_columns_ = 0;
  for (int s = 0; s < count; ++s) {
    if (!separator[s]) {
      part_nodes_[owner[s]].push_back(s);
      continue;
    }
    separator_nodes_.push_back(s);
    for (int t = 0; t < nodes_[s].columns; ++t)
      separator_slot_[nodes_[s].first_column + t] = separator_columns_++;
  }
  for (int part = 0; part < 2; ++part) {
    separator_updates_[part].assign(3 * static_cast<std::size_t>(separator_columns_), 0.0);
    sums_[part].assign(3 * static_cast<std::size_t>(widest_), 0.0);
  }
}

// Along a node's rows (its ancestors, in increasing order) its own part comes first.
void SupernodalFactor::mark_separator_rows() {
  for (Supernode& node : nodes_) {
    node.separator_row = node.row_begin;
    while (node.separator_row < node.row_end && separator_slot_[rows_[node.separator_row]] < 0)
      ++node.separator_row;
    for (int i = node.separator_row; i < node.row_end; ++i)
      check(separator_slot_[rows_[i]] >= 0, "a separator node's ancestors are separator nodes");
  }
}

namespace {

// The two kernels below for a block of `width` columns; Width > 0 fixes it at compile time (most
// supernodes of a mesh Laplacian are one to four columns wide, and unrolled loops over them keep
// the block's right-hand sides in registers), 0 takes it from the argument.
template <int Width>
void forward_block(int width_argument, const double* v, const int* rows, int row_count, int direct_count,
                   const int* separator_slot, double* y, double* block_y, double* separator_updates) {
  const int width = Width > 0 ? Width : width_argument;
  for (int t = 0; t + 1 < width; ++t) {
    const double yt[3] = {block_y[3 * t], block_y[3 * t + 1], block_y[3 * t + 2]};
    for (int j = t + 1; j < width; ++j, ++v)
      for (int c = 0; c < 3; ++c) block_y[3 * j + c] -= *v * yt[c];
  }
  for (int i = 0; i < row_count; ++i, v += width) {
    double sum[3] = {0.0, 0.0, 0.0};
    for (int t = 0; t < width; ++t)
      for (int c = 0; c < 3; ++c) sum[c] += v[t] * block_y[3 * t + c];
    if (i < direct_count) {
      double* target = y + 3 * static_cast<std::ptrdiff_t>(rows[i]);
      for (int c = 0; c < 3; ++c) target[c] -= sum[c];
    } else {
      double* target = separator_updates + 3 * separator_slot[rows[i]];
      for (int c = 0; c < 3; ++c) target[c] += sum[c];
    }
  }
}

template <int Width>
void backward_block(int width_argument, const double* block, const double* inverse_D, const int* rows,
                    int row_count, const double* y, double* block_y, double* sums) {
  const int width = Width > 0 ? Width : width_argument;
  for (int t = 0; t < width; ++t)
    for (int c = 0; c < 3; ++c) sums[3 * t + c] = block_y[3 * t + c] * inverse_D[t];
  const double* v = block + static_cast<std::ptrdiff_t>(width) * (width - 1) / 2;
  for (int i = 0; i < row_count; ++i, v += width) {
    const double* x = y + 3 * static_cast<std::ptrdiff_t>(rows[i]);
    const double xi[3] = {x[0], x[1], x[2]};
    for (int t = 0; t < width; ++t)
      for (int c = 0; c < 3; ++c) sums[3 * t + c] -= v[t] * xi[c];
  }
  for (int t = width - 1; t >= 0; --t) {
    // Column t of the block's strictly lower part starts after columns 0..t-1.
    const double* column =
        block + static_cast<std::ptrdiff_t>(t) * (width - 1) - static_cast<std::ptrdiff_t>(t) * (t - 1) / 2;
    for (int j = t + 1; j < width; ++j)
      for (int c = 0; c < 3; ++c) sums[3 * t + c] -= column[j - t - 1] * block_y[3 * j + c];
    for (int c = 0; c < 3; ++c) block_y[3 * t + c] = sums[3 * t + c];
  }
}

}  // namespace

// L y = b for one supernode: the unit lower-triangular diagonal block, then every row below it
// updated once. A part's updates of separator rows go to `separator_updates` (as sums to
// subtract); with none, every row is updated in place.
void SupernodalFactor::forward(const Supernode& node, double* y, double* separator_updates) const {
  const double* v = values() + node.block;
  const int* rows = rows_.data() + node.row_begin;
  const int count = node.row_end - node.row_begin;
  const int direct = (separator_updates ? node.separator_row : node.row_end) - node.row_begin;
  double* block_y = y + 3 * static_cast<std::ptrdiff_t>(node.first_column);
  const int* slot = separator_slot_.data();
  switch (node.columns) {
    case 1:
      return forward_block<1>(1, v, rows, count, direct, slot, y, block_y, separator_updates);
    case 2:
      return forward_block<2>(2, v, rows, count, direct, slot, y, block_y, separator_updates);
    case 3:
      return forward_block<3>(3, v, rows, count, direct, slot, y, block_y, separator_updates);
    case 4:
      return forward_block<4>(4, v, rows, count, direct, slot, y, block_y, separator_updates);
    default:
      return forward_block<0>(node.columns, v, rows, count, direct, slot, y, block_y, separator_updates);
  }
}

// D^-1 and L^T x = y for one supernode, whose rows below are solved already: their products
// gathered into `sums` (3 per column), then the diagonal block from its last column up.
void SupernodalFactor::backward(const Supernode& node, double* y, double* sums) const {
  const double* block = values() + node.block;
  const double* inverse_D = inverse_D_.data() + node.first_column;
  const int* rows = rows_.data() + node.row_begin;
  const int count = node.row_end - node.row_begin;
  double* block_y = y + 3 * static_cast<std::ptrdiff_t>(node.first_column);
  switch (node.columns) {
    case 1:
      return backward_block<1>(1, block, inverse_D, rows, count, y, block_y, sums);
    case 2:
      return backward_block<2>(2, block, inverse_D, rows, count, y, block_y, sums);
    case 3:
      return backward_block<3>(3, block, inverse_D, rows, count, y, block_y, sums);
    case 4:
      return backward_block<4>(4, block, inverse_D, rows, count, y, block_y, sums);
    default:
      return backward_block<0>(node.columns, block, inverse_D, rows, count, y, block_y, sums);
  }
}

void SupernodalFactor::solve(double* y, int threads) const {
  const bool parallel = threads > 1;
#pragma omp parallel for schedule(static, 1) num_threads(2) if (parallel)
  for (int part = 0; part < 2; ++part) {
    double* updates = separator_updates_[part].data();
    std::fill(separator_updates_[part].begin(), separator_updates_[part].end(), 0.0);
    for (int s : part_nodes_[part]) forward(nodes_[s], y, updates);
  }
  for (int s : separator_nodes_) {
    const Supernode& node = nodes_[s];
    for (int t = 0; t < node.columns; ++t) {
      const int slot = separator_slot_[node.first_column + t];
      for (int c = 0; c < 3; ++c)
        y[3 * (node.first_column + t) + c] -=
            separator_updates_[0][3 * slot + c] + separator_updates_[1][3 * slot + c];
    }
  }
  for (int s : separator_nodes_) forward(nodes_[s], y, nullptr);
  // Backward: the separator first (its rows are all separator rows), then both parts, which only
  // read the separator's results.
  backward_nodes(separator_nodes_, y, sums_[0].data());
#pragma omp parallel for schedule(static, 1) num_threads(2) if (parallel)
  for (int part = 0; part < 2; ++part) backward_nodes(part_nodes_[part], y, sums_[part].data());
}

// From the last supernode to the first: against the direction in which the hardware's
// prefetchers follow a stream, and the nodes are small (some 70 values and 13 row indices on
// average at 643k vertices), so each one's data is asked for by hand three nodes ahead. At 643k
// vertices (`cubist bench --solve-study`, alternately) the whole solve took 50.9-61.8 ms
// without, 44.2-51.5 ms with, 90-94 ms against 76-78 ms on one thread (one, two and four nodes
// ahead measured a little slower).
void SupernodalFactor::backward_nodes(const std::vector<int>& nodes, double* y, double* sums) const {
  constexpr std::size_t ahead = 3;
  for (std::size_t k = nodes.size(); k-- > 0;) {
    if (k >= ahead) prefetch(nodes[k - ahead]);
    backward(nodes_[nodes[k]], y, sums);
  }
}

void SupernodalFactor::prefetch(int s) const {
  constexpr std::int64_t values_a_line = 64 / sizeof(double), most = 512;  // values: 4 KiB
  constexpr int rows_a_line = 64 / sizeof(int);
  const Supernode& node = nodes_[s];
  const std::int64_t next = s + 1 < static_cast<int>(nodes_.size()) ? nodes_[s + 1].block : value_count_;
  const std::int64_t end = std::min(next, node.block + most);
  for (std::int64_t i = node.block; i < end; i += values_a_line) __builtin_prefetch(values() + i);
  const int* rows = rows_.data() + node.row_begin;
  for (int i = 0; i < node.row_end - node.row_begin; i += rows_a_line) __builtin_prefetch(rows + i);
}

}  // namespace cubist
