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

class SupernodalFactor {
public:
  SupernodalFactor() = default;
  // Factors A = L D L^T in A's own order (supernodal_factorise.cpp). `A`: symmetric positive
  // definite, compressed columns of which the upper triangle with the diagonal is read. Throws
  // InternalError where a pivot is not positive. The two halves that the solve runs side by
  // side are factored side by side too (on OpenMP's threads, where it has two); the factor is
  // the same bit for bit on one.
  explicit SupernodalFactor(const Eigen::SparseMatrix<double>& A);

  // y <- (L D L^T)^-1 y for the n by 3 row-major right-hand sides in y. With two threads the
  // factor's two halves (elimination subtrees of about equal work) run side by side; the result
  // is the same bit for bit with one.
  void solve(double* y, int threads) const;

  int size() const { return static_cast<int>(inverse_D_.size()); }
  std::int64_t nonzeros() const { return value_count_; }
  int supernodes() const { return static_cast<int>(nodes_.size()); }
  std::int64_t row_indices() const { return static_cast<std::int64_t>(rows_.size()); }

private:
  struct Supernode {
    int first_column = 0, columns = 0;
    int row_begin = 0, separator_row = 0, row_end = 0;  // rows_[row_begin, row_end): rows below
                                                        // the block; separator rows from
                                                        // separator_row on
    std::int64_t block = 0;  // in values(): the diagonal block's strictly lower part, column by
                             // column, then one row of `columns` values per row below
  };

  // The factorisation's shared state (supernodal_factorise.cpp), and row k's elimination with
  // it: false where the pivot is not positive.
  struct Elimination;
  bool eliminate_row(int k, Elimination& work, int* pattern);
  void split(const std::vector<int>& parent);
  void mark_separator_rows();
  void forward(const Supernode& node, double* y, double* separator_updates) const;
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
  std::vector<int> part_nodes_[2], separator_nodes_;
  std::vector<int> separator_slot_;  // column -> its index among the separator's columns, or -1
  int separator_columns_ = 0, widest_ = 0;
  mutable std::vector<double> separator_updates_[2], sums_[2];
};

}  // namespace cubist
