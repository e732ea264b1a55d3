#include "solver/supernodal_factor.h"

#include <algorithm>

#include "cubist/error.h"

namespace cubist {

// The split: the elimination forest cut into parts that can run side by side. Open the largest
// subtree of a forest (its supernode joins the separator) until the subtrees left can be dealt
// into two halves of about equal work, then split each half the same way, down to `max_depth`.
// A supernode's rows are its ancestors, so a part touches its own rows and those of the
// separators above it only. The split depends on the factor alone, never on the thread count.
int SupernodalFactor::split_forest(std::vector<int> forest, int depth, int max_depth, const std::vector<double>& work,
                                   const std::vector<double>& subtree, const std::vector<int>& first_child,
                                   const std::vector<int>& next_sibling) {
  const int index = static_cast<int>(parts_.size());
  parts_.emplace_back();
  parts_[index].depth = depth;
  auto nodes_under = [&](const std::vector<int>& roots) {
    std::vector<int> nodes, stack(roots.begin(), roots.end());
    while (!stack.empty()) {
      const int s = stack.back();
      stack.pop_back();
      nodes.push_back(s);
      for (int c = first_child[s]; c >= 0; c = next_sibling[c]) stack.push_back(c);
    }
    std::sort(nodes.begin(), nodes.end());
    return nodes;
  };
  if (depth == max_depth || forest.empty()) {
    parts_[index].nodes = nodes_under(forest);
    return index;
  }
  double total = 0.0;
  for (int r : forest) total += subtree[r];
  std::vector<int> separator;
  double separator_work = 0.0;
  auto larger = [&](int a, int b) { return subtree[a] != subtree[b] ? subtree[a] > subtree[b] : a < b; };
  for (;;) {
    std::sort(forest.begin(), forest.end(), larger);
    double half[2] = {0.0, 0.0};
    for (int r : forest) half[half[1] < half[0] ? 1 : 0] += subtree[r];
    if (forest.empty() || std::max(half[0], half[1]) <= 0.55 * (half[0] + half[1]) ||
        separator_work > 0.1 * total)
      break;
    const int r = forest.front();
    forest.erase(forest.begin());
    separator.push_back(r);
    separator_work += work[r];
    for (int c = first_child[r]; c >= 0; c = next_sibling[c]) forest.push_back(c);
  }
  std::vector<int> halves[2];
  double half[2] = {0.0, 0.0};
  for (int r : forest) {
    const int side = half[1] < half[0] ? 1 : 0;
    half[side] += subtree[r];
    halves[side].push_back(r);
  }
  std::sort(separator.begin(), separator.end());
  int column = 0;
  for (int s : separator)
    for (int t = 0; t < nodes_[s].columns; ++t) {
      separator_depth_[nodes_[s].first_column + t] = depth;
      separator_index_[nodes_[s].first_column + t] = column++;
    }
  parts_[index].nodes = std::move(separator);
  for (int side = 0; side < 2; ++side) {
    const int child = split_forest(std::move(halves[side]), depth + 1, max_depth, work, subtree, first_child,
                                   next_sibling);
    parts_[index].children[side] = child;
  }
  return index;
}

void SupernodalFactor::children_of(const std::vector<int>& parent, std::vector<int>& first_child,
                                   std::vector<int>& next_sibling) {
  const int count = static_cast<int>(parent.size());
  first_child.assign(count, -1);
  next_sibling.assign(count, -1);
  for (int s = count - 1; s >= 0; --s)  // each list in increasing order
    if (parent[s] >= 0) {
      next_sibling[s] = first_child[parent[s]];
      first_child[parent[s]] = s;
    }
}

void SupernodalFactor::split(const std::vector<int>& parent) {
  const int count = static_cast<int>(nodes_.size());
  std::vector<int> first_child, next_sibling;
  children_of(parent, first_child, next_sibling);
  std::vector<double> work(count), subtree(count);
  for (int s = 0; s < count; ++s) {
    const Supernode& node = nodes_[s];
    work[s] = node.columns * (1.0 + 0.5 * node.columns + (node.row_end - node.row_begin));
  }
  subtree = work;
  for (int s = 0; s < count; ++s)
    if (parent[s] >= 0) subtree[parent[s]] += subtree[s];  // children precede their parent
  std::vector<int> roots;
  for (int s = 0; s < count; ++s)
    if (parent[s] < 0) roots.push_back(s);
  // Each level of the split doubles the parts and costs a pass over the buffers of separator
  // updates: deeper splits where the leaves keep some 10k columns, at most 64 leaves.
  const int n = static_cast<int>(inverse_D_.size());
  int max_depth = 1;
  while (max_depth < 6 && n / (2 << max_depth) >= 10000) ++max_depth;
  separator_depth_.assign(n, -1);
  separator_index_.assign(n, 0);
  parts_.clear();
  split_forest(std::move(roots), 0, max_depth, work, subtree, first_child, next_sibling);

  // Parents come before their children in parts_: each child's buffer is its parent's layout
  // with the parent's separator after it.
  parts_at_depth_.assign(static_cast<std::size_t>(max_depth) + 1, {});
  std::size_t updates = 0;
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    Part& part = parts_[p];
    parts_at_depth_[part.depth].push_back(static_cast<int>(p));
    part.updates_begin = updates;
    updates += 3 * static_cast<std::size_t>(part.columns_above);
    if (part.leaf()) continue;
    int separator_columns = 0;
    for (int s : part.nodes) separator_columns += nodes_[s].columns;
    for (int child : part.children) {
      parts_[child].depth_offset = part.depth_offset;
      parts_[child].depth_offset.push_back(part.columns_above);
      parts_[child].columns_above = part.columns_above + separator_columns;
    }
  }
  while (parts_at_depth_.size() > 1 && parts_at_depth_.back().empty()) parts_at_depth_.pop_back();
  updates_.assign(updates, 0.0);
  sums_.assign(parts_.size() * 3 * static_cast<std::size_t>(widest_), 0.0);
}

int SupernodalFactor::parts() const {
  return static_cast<int>(std::count_if(parts_.begin(), parts_.end(), [](const Part& p) { return p.leaf(); }));
}

// Along a node's rows (its ancestors, in increasing order) its own part's come first, then
// those of the separators above it, the nearest first.
void SupernodalFactor::mark_separator_rows() {
  for (const Part& part : parts_)
    for (int s : part.nodes) {
      Supernode& node = nodes_[s];
      auto above = [&](int row) { return separator_depth_[row] >= 0 && separator_depth_[row] < part.depth; };
      node.separator_row = node.row_begin;
      while (node.separator_row < node.row_end && !above(rows_[node.separator_row])) ++node.separator_row;
      for (int i = node.separator_row; i < node.row_end; ++i)
        check(above(rows_[i]), "a part's ancestors are the separators above it");
    }
}

namespace {

// The two kernels below for a block of `width` columns; Width > 0 fixes it at compile time (most
// supernodes of a mesh Laplacian are one to four columns wide, and unrolled loops over them keep
// the block's right-hand sides in registers), 0 takes it from the argument.
// Where a row of a separator above goes in a part's buffer of updates.
struct UpdateSlots {
  const int *depth_of, *index_of, *depth_offset;
  int operator()(int row) const { return depth_offset[depth_of[row]] + index_of[row]; }
};

template <int Width>
void forward_block(int width_argument, const double* v, const int* rows, int row_count, int direct_count,
                   UpdateSlots slot, double* y, double* block_y, double* separator_updates) {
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
      double* target = separator_updates + 3 * slot(rows[i]);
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
// updated once: its own part's in place, those of the separators above into the part's buffer
// (as sums to subtract).
void SupernodalFactor::forward(const Supernode& node, const Part* part, double* y) const {
  const double* v = values() + node.block;
  const int* rows = rows_.data() + node.row_begin;
  const int count = node.row_end - node.row_begin;
  const int direct = node.separator_row - node.row_begin;
  double* block_y = y + 3 * static_cast<std::ptrdiff_t>(node.first_column);
  const UpdateSlots slot{separator_depth_.data(), separator_index_.data(), part->depth_offset.data()};
  double* updates = updates_.data() + part->updates_begin;
  switch (node.columns) {
    case 1:
      return forward_block<1>(1, v, rows, count, direct, slot, y, block_y, updates);
    case 2:
      return forward_block<2>(2, v, rows, count, direct, slot, y, block_y, updates);
    case 3:
      return forward_block<3>(3, v, rows, count, direct, slot, y, block_y, updates);
    case 4:
      return forward_block<4>(4, v, rows, count, direct, slot, y, block_y, updates);
    default:
      return forward_block<0>(node.columns, v, rows, count, direct, slot, y, block_y, updates);
  }
}

// A part's forward pass. A separator first takes its children's updates: their sums for its own
// columns are subtracted, those for the separators above it become its own buffer's start; a
// leaf starts from zeros. Always in the same order, whatever thread runs it.
void SupernodalFactor::forward_part(const Part& part, double* y) const {
  double* updates = updates_.data() + part.updates_begin;
  const std::size_t above = 3 * static_cast<std::size_t>(part.columns_above);
  if (part.leaf()) {
    std::fill(updates, updates + above, 0.0);
  } else {
    const double* first = updates_.data() + parts_[part.children[0]].updates_begin;
    const double* second = updates_.data() + parts_[part.children[1]].updates_begin;
    for (int s : part.nodes)
      for (int t = 0; t < nodes_[s].columns; ++t) {
        const int column = nodes_[s].first_column + t;
        const std::size_t at = above + 3 * static_cast<std::size_t>(separator_index_[column]);
        for (int c = 0; c < 3; ++c) y[3 * column + c] -= first[at + c] + second[at + c];
      }
    for (std::size_t i = 0; i < above; ++i) updates[i] = first[i] + second[i];
  }
  for (int s : part.nodes) forward(nodes_[s], &part, y);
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

// Forward from the deepest parts up, backward from the top separator down; the parts of one
// depth side by side (each reads and writes its own rows, and the rows above it only through its
// buffer).
void SupernodalFactor::solve(double* y, int threads) const {
  const int depths = static_cast<int>(parts_at_depth_.size());
  for (int d = depths - 1; d >= 0; --d) {
    const std::vector<int>& level = parts_at_depth_[d];
    const int count = static_cast<int>(level.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && count > 1)
    for (int k = 0; k < count; ++k) forward_part(parts_[level[k]], y);
  }
  for (int d = 0; d < depths; ++d) {
    const std::vector<int>& level = parts_at_depth_[d];
    const int count = static_cast<int>(level.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && count > 1)
    for (int k = 0; k < count; ++k)
      backward_nodes(parts_[level[k]].nodes, y, sums_.data() + static_cast<std::size_t>(level[k]) * 3 * widest_);
  }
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
