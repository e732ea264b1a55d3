// The factor L D L^T of the global step stored by supernodes, for solving three right-hand sides
// at once. The triangular solves are memory-bound: a column-by-column (CSC) factor reads a row
// index with every value and touches the right-hand side once per nonzero. Consecutive columns
// whose rows nest (column j's rows below the diagonal are j+1 and then exactly column j+1's
// rows) share one row list, and each of those rows is updated once per supernode. On rockerArm
// subdivided to 643k vertices this keeps the 25.8M values but reads 4.7M row indices, not 25.8M.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include <Eigen/SparseCore>

#include "util/free_memory.h"

namespace cubist {

struct LowerColumns;  // the matrix being factored, by columns of its lower triangle

class SupernodalFactor {
public:
  SupernodalFactor() = default;
  // Factors A = L D L^T in A's own order (supernodal_factorise.cpp). `A`: symmetric positive
  // definite, compressed columns of which the upper triangle with the diagonal is read; it is
  // consumed (left empty once read, before the factor's values fill). Throws InternalError
  // where a pivot is not positive. The parts that the solve runs side by side are factored side
  // by side too, on OpenMP's threads; the factor is the same bit for bit on any number of them.
  explicit SupernodalFactor(Eigen::SparseMatrix<double>&& A);

  // y <- (L D L^T)^-1 y for the n by 3 row-major right-hand sides in y, on `threads` threads:
  // the parts of the split (unions of elimination subtrees of about equal work) run side by
  // side. The split depends on the factor alone, so the result is the same bit for bit on any
  // number of threads.
  void solve(double* y, int threads) const;
  // The parts the solve splits into (leaves of the split), and the depth of the split.
  int parts() const;
  int split_depth() const { return static_cast<int>(parts_at_depth_.size()) - 1; }

  int size() const { return static_cast<int>(inverse_D_.size()); }
  std::int64_t nonzeros() const { return value_count_; }
  int supernodes() const { return static_cast<int>(nodes_.size()); }
  std::int64_t row_indices() const { return static_cast<std::int64_t>(rows_.size()); }

private:
  struct Supernode {
    int first_column = 0, columns = 0;
    int row_begin = 0, separator_row = 0, row_end = 0;  // rows_[row_begin, row_end): rows below
                                                        // the block; from separator_row on, rows
                                                        // of the separators above its part
    std::int64_t block = 0;  // in values(): the diagonal block's strictly lower part, column by
                             // column, then one row of `columns` values per row below
  };

  // A node of the split (supernodal_factor.cpp): a leaf holds a union of elimination subtrees,
  // an inner node the separator over its two children's (ancestors of both). Each adds its
  // updates of the rows of the separators above it into a buffer of its own, laid out as those
  // separators' columns from the top down, which its parent sums with its sibling's.
  struct Part {
    int depth = 0;
    int children[2] = {-1, -1};     // none for a leaf
    std::vector<int> nodes;         // supernodes in increasing order: the leaf's, or the separator
    std::vector<int> depth_offset;  // per depth above: where that separator's columns start
    int columns_above = 0;          // columns of every separator above
    std::size_t updates_begin = 0;  // its 3 * columns_above values in updates_
    bool leaf() const { return children[0] < 0; }
  };

  // The factorisation (supernodal_factorise.cpp): every supernode's rows below it, and which
  // supernodes update which; then one supernode's columns, false where a pivot is not positive.
  struct PanelWork;
  struct Updates;
  void symbolic_rows(const LowerColumns& lower, const std::vector<int>& parent,
                     const std::vector<int>& node_of, Updates& updates);
  bool factor_supernode(int s, const LowerColumns& lower, const Updates& updates, std::vector<double>& D,
                        PanelWork& work);
  // The supernodes' children as lists, from their parents.
  static void children_of(const std::vector<int>& parent, std::vector<int>& first_child,
                          std::vector<int>& next_sibling);
  void split(const std::vector<int>& parent);
  int split_forest(std::vector<int> forest, int depth, int max_depth, const std::vector<double>& work,
                   const std::vector<double>& subtree, const std::vector<int>& first_child,
                   const std::vector<int>& next_sibling);
  void forward_part(const Part& part, double* y) const;
  void mark_separator_rows();
  void forward(const Supernode& node, const Part* part, double* y) const;
  void backward(const Supernode& node, double* y, double* sums) const;
  void backward_nodes(const std::vector<int>& nodes, double* y, double* sums) const;
  void prefetch(int supernode) const;

  std::vector<Supernode> nodes_;
  std::vector<int> rows_;
  LargeBuffer values_memory_;  // L's values, supernode by supernode
  std::int64_t value_count_ = 0;
  double* values() { return static_cast<double*>(values_memory_.data()); }
  const double* values() const { return static_cast<const double*>(values_memory_.data()); }
  Eigen::VectorXd inverse_D_;
  std::vector<Part> parts_;  // parts_[0]: the top separator (or the one leaf)
  std::vector<std::vector<int>> parts_at_depth_;
  // Per column: the depth of the separator it belongs to (-1: a leaf's) and its index there.
  std::vector<int> separator_depth_, separator_index_;
  int widest_ = 0;
  mutable std::vector<double> updates_, sums_;  // sums_: 3 * widest_ a part
};

}  // namespace cubist
