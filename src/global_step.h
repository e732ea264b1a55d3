// The global step: positions that minimise the spokes-and-rims ARAP energy for fixed rotations,
// with pinned vertices held at their targets (Dirichlet conditions).
#pragma once

#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "cotmatrix.h"
#include "mesh.h"
#include "spokes_and_rims.h"

namespace cubist {

// The pinned vertices: first `user_pins` in their order, then one vertex for each connected
// component of the non-degenerate faces that holds no user pin (the first corner of the
// component's first face, which for a single component is the authors' choice), then every
// vertex that no non-degenerate face touches: those have an empty row in L.
std::vector<int> pinned_vertices(int vertex_count, const Faces& F, const FaceWeights& C,
                                 const std::vector<int>& user_pins = {});

// b_v = sum over x of R_x h_vx (see RhsGather): libigl's arap_rhs for spokes and rims applied
// to the rotations, one independent gather per vertex.
void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Vertices& b);

// The reduced Laplacian L_ff factored once. Changing targets needs no new factorisation.
class GlobalSolver {
public:
  // Throws InternalError if the reduced system is not positive definite.
  GlobalSolver(const Eigen::SparseMatrix<double>& L, std::vector<int> pinned,
               const Vertices& targets);

  // U_f = L_ff^-1 (b_f - L_fp U_p); pinned rows of U are set to their targets. Returns how far
  // the step moved U (max |U_new - U_old| over all coordinates) and how far U now is from `rest`
  // (max |U_new - rest|): the two halves of reldV.
  struct Movement {
    double change = 0.0, displacement = 0.0;
  };
  Movement solve(const Vertices& b, Vertices& U, const Vertices& rest);

  // #pinned by 3 new positions of the pinned vertices, in the order given to the constructor.
  void set_targets(const Vertices& targets);
  const std::vector<int>& pinned() const { return pinned_; }
  // 2 (default): x and y on one thread, z on another; 1: all on the calling thread.
  void set_threads(int threads) { threads_ = threads; }

private:
  // Below this many free vertices AMD orders the factor; above, METIS (nested dissection), whose
  // fill grows more slowly: on rockerArm subdivided to 643k vertices it leaves 26M nonzeros in L
  // instead of 39M and factors in 6.9 s instead of 13.3 s, while on 10k vertices AMD factors
  // faster for the same fill.
  static constexpr int nested_dissection_threshold = 50000;

  // Forward and back substitution with the factor, in place, on `count` right-hand sides
  // stored interleaved (#free by count, row-major).
  template <int count>
  void substitute(double* y) const;

  int threads_ = 2;
  std::vector<int> pinned_;
  std::vector<int> free_;                     // reduced index -> vertex
  Eigen::SparseMatrix<double> L_fp_;
  Vertices targets_, pinned_rhs_;             // L_fp * targets, #free by 3
  Eigen::VectorXi permutation_;  // reduced index -> row of the factor, as Eigen's P.indices()
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                        Eigen::NaturalOrdering<int>> factor_;  // of P L_ff P^T
  Eigen::VectorXd inverse_diagonal_;          // D^-1 of L D L^T
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> xy_;    // permuted x and y
  Eigen::VectorXd z_;                                               // permuted z
};

}  // namespace cubist
