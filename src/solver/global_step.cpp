#include "solver/global_step.h"

#include <metis.h>
#include <omp.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <numeric>
#include <utility>

#include <Eigen/OrderingMethods>

#include "cubist/error.h"
#include "util/free_memory.h"

namespace cubist {

namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}
}  // namespace

std::vector<int> pinned_vertices(int vertex_count, const Faces& F, const FaceWeights& C,
                                 const std::vector<int>& user_pins) {
  std::vector<int> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> touched(vertex_count, false);
  auto live = [&](Eigen::Index f) { return C.row(f).cwiseAbs().maxCoeff() > 0.0; };
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!live(f)) continue;
    for (int k = 0; k < 3; ++k) touched[F(f, k)] = true;
    const int r0 = find_root(parent, F(f, 0));
    for (int k = 1; k < 3; ++k) parent[find_root(parent, F(f, k))] = r0;
  }
  std::vector<bool> component_pinned(vertex_count, false), is_pinned(vertex_count, false);
  std::vector<int> pinned;
  for (int v : user_pins) {
    check(v >= 0 && v < vertex_count && !is_pinned[v], "pins must be distinct vertex indices");
    is_pinned[v] = true;
    component_pinned[find_root(parent, v)] = true;
    pinned.push_back(v);
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!live(f)) continue;
    const int root = find_root(parent, F(f, 0));
    if (component_pinned[root]) continue;
    component_pinned[root] = true;
    is_pinned[F(f, 0)] = true;
    pinned.push_back(F(f, 0));
  }
  for (int v = 0; v < vertex_count; ++v)
    if (!touched[v] && !is_pinned[v]) pinned.push_back(v);
  return pinned;
}

namespace {
// The graph of a symmetric matrix with both triangles stored, without its diagonal, as METIS
// reads it (as Eigen's MetisOrdering builds it, without its O(nnz) symmetrisation pass).
struct AdjacencyGraph {
  std::vector<idx_t> start, neighbours;
};

AdjacencyGraph graph_of(const Eigen::SparseMatrix<double>& A) {
  const int n = static_cast<int>(A.cols());
  AdjacencyGraph g;
  g.start.resize(n + 1);
  g.neighbours.reserve(static_cast<size_t>(A.nonZeros()));
  for (int j = 0; j < n; ++j) {
    g.start[j] = static_cast<idx_t>(g.neighbours.size());
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it)
      if (it.row() != j) g.neighbours.push_back(static_cast<idx_t>(it.row()));
  }
  g.start[n] = static_cast<idx_t>(g.neighbours.size());
  return g;
}

// Entry k: the k-th vertex eliminated.
VertexOrder nested_dissection(AdjacencyGraph& g) {
  idx_t count = static_cast<idx_t>(g.start.size()) - 1;
  std::vector<idx_t> sequence(count), position(count);
  // METIS draws from one random number generator for the whole process: two orderings at once
  // (a coarse level's beside the fine level's, each on a thread of its own) interleave their
  // draws, and the orderings, the factors' rounding and so the results changed from run to run.
  // One at a time, each starts from METIS's fixed seed.
  static std::mutex metis_mutex;
  const std::lock_guard lock(metis_mutex);
  if (count > 0 && METIS_NodeND(&count, g.start.data(), g.neighbours.data(), nullptr, nullptr,
                                sequence.data(), position.data()) != METIS_OK)
    throw InternalError("METIS could not order the Laplacian");
  return VertexOrder(sequence.begin(), sequence.end());
}
}  // namespace

std::function<VertexOrder()> vertex_order_task(const Eigen::SparseMatrix<double>& L) {
  return [graph = std::make_shared<AdjacencyGraph>(graph_of(L))]() mutable {
    VertexOrder order;
    {
      AdjacencyGraph g = std::move(*graph);  // freed when the ordering is done, not with the task
      graph.reset();
      order = nested_dissection(g);
    }
    // METIS's workspace came from this thread's own heap, which the factorisation's thread does
    // not reuse: given back to the system now rather than at the next trim.
    return_free_memory();
    return order;
  };
}

// reduced index -> row of the factor. Above nested_dissection_threshold METIS's nested
// dissection on the graph of L_ff, below it AMD.
Eigen::VectorXi GlobalSolver::fill_reducing_ordering(const Eigen::SparseMatrix<double>& L_ff) {
  const int nf = static_cast<int>(L_ff.rows());
  // The orderings give the inverse of the permutation to apply (as Eigen's own solvers use it).
  if (nf <= nested_dissection_threshold) {
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P_inverse;
    Eigen::AMDOrdering<int>()(L_ff.selfadjointView<Eigen::Lower>(), P_inverse);
    const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P = P_inverse.inverse();
    return P.indices();
  }
  AdjacencyGraph graph = graph_of(L_ff);
  const VertexOrder sequence = nested_dissection(graph);
  Eigen::VectorXi row(nf);
  for (int k = 0; k < nf; ++k) row(sequence[k]) = k;
  return row;
}

// The free vertices in the order's sequence, the pinned ones left out: a nested dissection
// without a few of its vertices is one of the rest (each separator still separates), and with a
// pin or two per component it leaves the fill an ordering of L_ff alone would.
Eigen::VectorXi GlobalSolver::restricted_ordering(const VertexOrder& order) const {
  const int n = static_cast<int>(order.size());
  std::vector<int> reduced(n, -1);
  for (int k = 0; k < static_cast<int>(free_.size()); ++k) reduced[free_[k]] = k;
  Eigen::VectorXi row(static_cast<Eigen::Index>(free_.size()));
  int next = 0;
  for (int v : order) {
    check(v >= 0 && v < n, "the vertex order names a vertex out of range");
    if (reduced[v] < 0) continue;  // pinned, or named twice
    row(reduced[v]) = next++;
    reduced[v] = -1;
  }
  check(next == static_cast<int>(free_.size()), "the vertex order misses free vertices");
  return row;
}

GlobalSolver::GlobalSolver(const Eigen::SparseMatrix<double>& L, std::vector<int> pinned,
                           const Vertices& targets, const VertexOrder& order)
    : pinned_(std::move(pinned)) {
  build(L, nullptr, targets, order);
}

GlobalSolver::GlobalSolver(Eigen::SparseMatrix<double>&& L, std::vector<int> pinned, const Vertices& targets,
                           const VertexOrder& order)
    : pinned_(std::move(pinned)) {
  build(L, &L, targets, order);
}

void GlobalSolver::build(const Eigen::SparseMatrix<double>& L, Eigen::SparseMatrix<double>* consumed,
                         const Vertices& targets, const VertexOrder& order) {
  check(order.empty() || order.size() == static_cast<size_t>(L.rows()), "a vertex order of the wrong size");
  const int n = static_cast<int>(L.rows());
  std::vector<int> reduced(n, 0);  // vertex -> reduced index, or -1 for pinned
  for (int v : pinned_) {
    check(v >= 0 && v < n, "pinned vertex out of range");
    reduced[v] = -1;
  }
  for (int v = 0; v < n; ++v)
    if (reduced[v] == 0) {
      reduced[v] = static_cast<int>(free_.size());
      free_.push_back(v);
    }

  // L_ff and L_fp straight from L's columns: reduced indices keep the vertex order, so every
  // filtered column stays sorted, as setFromTriplets would have left it (and at a tenth the cost).
  const int nf = static_cast<int>(free_.size());
  Eigen::SparseMatrix<double> L_ff(nf, nf);
  L_ff.reserve(L.nonZeros());
  for (int k = 0; k < nf; ++k) {
    L_ff.startVec(k);
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, free_[k]); it; ++it)
      if (const int row = reduced[it.row()]; row >= 0) L_ff.insertBack(row, k) = it.value();
  }
  L_ff.finalize();
  // L_fp on its rows that are not empty, those of the free vertices next to a pin: row s is the
  // reduced vertex pinned_rhs_rows_[s], in increasing order, so each column stays sorted.
  std::vector<int> slot(static_cast<size_t>(nf), -1);
  for (int v : pinned_)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, v); it; ++it)
      if (const int row = reduced[it.row()]; row >= 0) slot[row] = 0;
  for (int k = 0; k < nf; ++k)
    if (slot[k] == 0) {
      slot[k] = static_cast<int>(pinned_rhs_rows_.size());
      pinned_rhs_rows_.push_back(k);
    }
  L_fp_.resize(static_cast<Eigen::Index>(pinned_rhs_rows_.size()), static_cast<Eigen::Index>(pinned_.size()));
  for (size_t k = 0; k < pinned_.size(); ++k) {
    L_fp_.startVec(static_cast<Eigen::Index>(k));
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, pinned_[k]); it; ++it)
      if (const int row = reduced[it.row()]; row >= 0)
        L_fp_.insertBack(slot[row], static_cast<Eigen::Index>(k)) = it.value();
  }
  L_fp_.finalize();
  if (consumed) release(*consumed);  // L is in L_ff and L_fp now
  permutation_ = order.empty() ? fill_reducing_ordering(L_ff) : restricted_ordering(order);
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
  P.indices() = permutation_;
  // Its upper triangle only: the factorisation reads no other.
  Eigen::SparseMatrix<double> ordered(nf, nf);
  ordered.selfadjointView<Eigen::Upper>() = L_ff.selfadjointView<Eigen::Lower>().twistedBy(P);
  release(L_ff);  // not held through the factorisation, its peak
  ordered.makeCompressed();
  factor_ = SupernodalFactor(std::move(ordered));  // freed as soon as it is read
  y_.resize(nf, 3);
  // A second thread takes some 15 us to wake for each parallel region (threads wait passively,
  // app/start_environment.h). The solve's parts pay for that above some 2,000 unknowns (blob of
  // 2,562 vertices: 267-333 us a solve on one thread, 249-258 on two; of 642: 62-70 against
  // 92-103), the passes before and after it, one read and write a row, above some 20,000. The
  // solve's parts are the same either way, so the result does not change.
  parallel_passes_ = nf > 20000;
  parallel_solve_ = nf > 2000;
  threads_ = omp_get_max_threads();
  set_targets(targets);
}

void GlobalSolver::set_targets(const Vertices& targets) {
  check(targets.rows() == static_cast<Eigen::Index>(pinned_.size()), "one target per pin");
  targets_ = targets;
  pinned_rhs_ = L_fp_ * targets_;
}

GlobalSolver::Movement GlobalSolver::solve(Eigen::Ref<const Vertices> b, const Vertices& from, Eigen::Ref<Vertices> to,
                                           const Vertices& rest) {
  const int nf = static_cast<int>(free_.size());
  // x = P^T L^-T D^-1 L^-1 P (b_f - L_fp U_p): one pass over the factor serves all three
  // coordinates (Eigen's solve() would make a pass per coordinate and allocate temporaries).
  // The passes before and after the solve run on every thread too (a maximum is the same in any
  // order), so that nothing of an iteration stays serial as the cores grow.
  const Eigen::VectorXi& P = permutation_;
  const int threads = parallel_passes_ ? threads_ : 1;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int k = 0; k < nf; ++k) y_.row(P(k)) = b.row(free_[k]);
  // As many rows as the pins have free neighbours: a pin file can name most of the mesh.
  const int pulled = static_cast<int>(pinned_rhs_rows_.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1 && pulled > 4096)
  for (int r = 0; r < pulled; ++r) y_.row(P(pinned_rhs_rows_[r])) -= pinned_rhs_.row(r);
  factor_.solve(y_.data(), parallel_solve_ ? threads_ : 1);
  // One pass writes the new positions and measures the step, so that they may overwrite the old.
  double change = 0.0, displacement = 0.0;
  auto place = [&](int v, const Eigen::RowVector3d& position, double& most_change, double& most_displacement) {
    most_change = std::max(most_change, (position - from.row(v)).cwiseAbs().maxCoeff());
    most_displacement = std::max(most_displacement, (position - rest.row(v)).cwiseAbs().maxCoeff());
    to.row(v) = position;
  };
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) reduction(max : change, displacement)
  for (int k = 0; k < nf; ++k) place(free_[k], y_.row(P(k)), change, displacement);
  for (size_t k = 0; k < pinned_.size(); ++k) place(pinned_[k], targets_.row(k), change, displacement);
  Movement m;
  m.change = change;
  m.displacement = displacement;
  return m;
}

}  // namespace cubist
