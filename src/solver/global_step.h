// The global step: positions that minimise the spokes-and-rims ARAP energy for fixed rotations,
// with pinned vertices held at their targets (Dirichlet conditions).
#pragma once

#include <functional>
#include <vector>

#include <Eigen/SparseCore>

#include "geometry/cotmatrix.h"
#include "cubist/mesh.h"
#include "geometry/spokes_and_rims.h"
#include "solver/supernodal_factor.h"

namespace cubist {

// The pinned vertices: first `user_pins` in their order, then one vertex for each connected
// component of the non-degenerate faces that holds no user pin (the first corner of the
// component's first face, which for a single component is the authors' choice), then every
// vertex that no non-degenerate face touches: those have an empty row in L.
std::vector<int> pinned_vertices(int vertex_count, const Faces& F, const FaceWeights& C,
                                 const std::vector<int>& user_pins = {});

// An elimination order for the vertices of a Laplacian's graph, by METIS's nested dissection:
// entry k is the k-th vertex eliminated. Pins do not change it, so it can be made before they
// are known, on a thread of its own beside the rest of the set-up (at 643k vertices it takes
// some 3.5 s); a GlobalSolver given it eliminates its free vertices in this sequence. The task
// holds its own copy of the graph and does not read L.
using VertexOrder = std::vector<int>;
std::function<VertexOrder()> vertex_order_task(const Eigen::SparseMatrix<double>& L);

// The reduced Laplacian L_ff factored once. Changing targets needs no new factorisation.
class GlobalSolver {
public:
  // Throws InternalError if the reduced system is not positive definite.
  // `order`: from vertex_order_task() on L; empty, the solver orders L_ff itself (AMD or METIS
  // by its size).
  GlobalSolver(const Eigen::SparseMatrix<double>& L, std::vector<int> pinned, const Vertices& targets,
               const VertexOrder& order = {});
  // The same, freeing L once its blocks are taken, before the factorisation's peak.
  GlobalSolver(Eigen::SparseMatrix<double>&& L, std::vector<int> pinned, const Vertices& targets,
               const VertexOrder& order = {});

  // U_f = L_ff^-1 (b_f - L_fp U_p); pinned rows of U are set to their targets. Returns how far
  // the step moved U (max |U_new - U_old| over all coordinates) and how far U now is from `rest`
  // (max |U_new - rest|): the two halves of reldV.
  struct Movement {
    double change = 0.0, displacement = 0.0;
  };
  Movement solve(Eigen::Ref<const Vertices> b, Vertices& U, const Vertices& rest) { return solve(b, U, U, rest); }
  // The same from positions `from` (the step's x_k) into `to`, which may be `from` itself, and
  // may be `b` too: b is read whole before `to` is written.
  Movement solve(Eigen::Ref<const Vertices> b, const Vertices& from, Eigen::Ref<Vertices> to, const Vertices& rest);

  // #pinned by 3 new positions of the pinned vertices, in the order given to the constructor.
  void set_targets(const Vertices& targets);
  const std::vector<int>& pinned() const { return pinned_; }
  const SupernodalFactor& factor() const { return factor_; }
  // The solve's threads (default: OpenMP's count where the solver was built): the factor's parts
  // side by side; 1: one after the other on the calling thread. The same bits on any count.
  void set_threads(int threads) { threads_ = threads; }

  // Below this many free vertices AMD orders the factor; above, METIS (nested dissection), whose
  // fill grows more slowly: on rockerArm subdivided to 643k vertices it leaves 26M nonzeros in L
  // instead of 39M and factors in 6.9 s instead of 13.3 s, while on 10k vertices AMD factors
  // faster for the same fill.
  static constexpr int nested_dissection_threshold = 50000;

private:
  void build(const Eigen::SparseMatrix<double>& L, Eigen::SparseMatrix<double>* consumed,
             const Vertices& targets, const VertexOrder& order);
  static Eigen::VectorXi fill_reducing_ordering(const Eigen::SparseMatrix<double>& L_ff);
  Eigen::VectorXi restricted_ordering(const VertexOrder& order) const;

  int threads_ = 1;  // the solve's: OpenMP's count where the solver was built
  bool parallel_passes_ = true, parallel_solve_ = true;
  std::vector<int> pinned_;
  std::vector<int> free_;  // reduced index -> vertex
  // L_fp and L_fp * targets on the free vertices that share an edge with a pin (reduced indices,
  // in order), the rows where they are not zero: one row each. Dense, #free by 3, the product
  // was 24 MB at a million vertices for the one pin of a closed mesh.
  std::vector<int> pinned_rhs_rows_;
  Eigen::SparseMatrix<double> L_fp_;
  Vertices targets_, pinned_rhs_;
  Eigen::VectorXi permutation_;    // reduced index -> row of the factor, as Eigen's P.indices()
  SupernodalFactor factor_;        // of P L_ff P^T
  Vertices y_;                     // permuted right-hand sides, then solutions
};

}  // namespace cubist
