#include "global_step.h"

#include <iostream>  // Eigen/MetisSupport uses std::cerr without including it
#include <numeric>

#include <Eigen/MetisSupport>
#include <Eigen/OrderingMethods>

#include "error.h"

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

void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Vertices& b) {
  const int n = static_cast<int>(gather.offsets.size()) - 1;
#pragma omp parallel for schedule(static)
  for (int v = 0; v < n; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int t = gather.offsets[v]; t < gather.offsets[v + 1]; ++t) {
      const RotationTerm& term = gather.terms[t];
      sum += R[term.vertex] * Eigen::Map<const Eigen::Vector3d>(term.rest);
    }
    b.row(v) = sum.transpose();
  }
}

GlobalSolver::GlobalSolver(const Eigen::SparseMatrix<double>& L, std::vector<int> pinned,
                           const Vertices& targets)
    : pinned_(std::move(pinned)) {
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
  std::vector<int> pinned_slot(n, -1);
  for (size_t k = 0; k < pinned_.size(); ++k) pinned_slot[pinned_[k]] = static_cast<int>(k);

  std::vector<Eigen::Triplet<double>> ff, fp;
  for (int col = 0; col < n; ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, col); it; ++it) {
      const int row = static_cast<int>(it.row());
      if (reduced[row] < 0) continue;
      if (reduced[col] >= 0)
        ff.emplace_back(reduced[row], reduced[col], it.value());
      else
        fp.emplace_back(reduced[row], pinned_slot[col], it.value());
    }
  const int nf = static_cast<int>(free_.size());
  Eigen::SparseMatrix<double> L_ff(nf, nf);
  L_ff.setFromTriplets(ff.begin(), ff.end());
  L_fp_.resize(nf, static_cast<int>(pinned_.size()));
  L_fp_.setFromTriplets(fp.begin(), fp.end());
  // The orderings return the inverse of the permutation to apply (as Eigen's own solvers use it).
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P_inverse;
  if (nf > nested_dissection_threshold)
    Eigen::MetisOrdering<int>()(L_ff, P_inverse);
  else
    Eigen::AMDOrdering<int>()(L_ff.selfadjointView<Eigen::Lower>(), P_inverse);
  const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P = P_inverse.inverse();
  permutation_ = P.indices();
  Eigen::SparseMatrix<double> ordered(nf, nf);
  ordered = L_ff.selfadjointView<Eigen::Lower>().twistedBy(P);
  factor_.compute(ordered);
  if (factor_.info() != Eigen::Success || (nf > 0 && !(factor_.vectorD().minCoeff() > 0.0)))
    throw InternalError("the reduced Laplacian is not positive definite; is every connected "
                        "component pinned?");
  inverse_diagonal_ = factor_.vectorD().cwiseInverse();  // vectorD() returns a copy
  xy_.resize(nf, 2);
  z_.resize(nf);
  set_targets(targets);
}

void GlobalSolver::set_targets(const Vertices& targets) {
  check(targets.rows() == static_cast<Eigen::Index>(pinned_.size()), "one target per pin");
  targets_ = targets;
  pinned_rhs_ = L_fp_ * targets_;
}

template <int count>
void GlobalSolver::substitute(double* y) const {
  const Eigen::SparseMatrix<double>& L = factor_.matrixL().nestedExpression();
  const int n = static_cast<int>(L.cols());
  const int* start = L.outerIndexPtr();
  const int* row = L.innerIndexPtr();
  const double* value = L.valuePtr();
  const double* inverse_D = inverse_diagonal_.data();
  for (int j = 0; j < n; ++j) {  // L y = b, column by column (unit diagonal, not stored)
    double yj[count];
    for (int c = 0; c < count; ++c) yj[c] = y[count * j + c];
    for (int p = start[j]; p < start[j + 1]; ++p)
      for (int c = 0; c < count; ++c) y[count * row[p] + c] -= value[p] * yj[c];
  }
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < count; ++c) y[count * j + c] *= inverse_D[j];
  for (int j = n - 1; j >= 0; --j) {  // L^T x = y, one dot product per column
    double sum[count];
    for (int c = 0; c < count; ++c) sum[c] = y[count * j + c];
    for (int p = start[j]; p < start[j + 1]; ++p)
      for (int c = 0; c < count; ++c) sum[c] -= value[p] * y[count * row[p] + c];
    for (int c = 0; c < count; ++c) y[count * j + c] = sum[c];
  }
}

GlobalSolver::Movement GlobalSolver::solve(const Vertices& b, Vertices& U, const Vertices& rest) {
  const int nf = static_cast<int>(free_.size());
  // x = P^T L^-T D^-1 L^-1 P (b_f - L_fp U_p), written out over the factor's CSC arrays: one
  // pass over L serves x and y together on one thread while the other solves z, each in its own
  // buffer so the threads share no cache lines. Eigen's solve() would make a pass per
  // coordinate and allocate temporaries.
  const Eigen::VectorXi& P = permutation_;
#pragma omp parallel for schedule(static, 1) num_threads(threads_)
  for (int part = 0; part < 2; ++part) {
    if (part == 0) {
      for (int k = 0; k < nf; ++k)
        xy_.row(P(k)) = b.row(free_[k]).head<2>() - pinned_rhs_.row(k).head<2>();
      substitute<2>(xy_.data());
    } else {
      for (int k = 0; k < nf; ++k) z_(P(k)) = b(free_[k], 2) - pinned_rhs_(k, 2);
      substitute<1>(z_.data());
    }
  }
  // One pass writes U and measures the step, so no copy of the old U is needed.
  Movement m;
  auto place = [&](int v, const Eigen::RowVector3d& position) {
    m.change = std::max(m.change, (position - U.row(v)).cwiseAbs().maxCoeff());
    m.displacement = std::max(m.displacement, (position - rest.row(v)).cwiseAbs().maxCoeff());
    U.row(v) = position;
  };
  for (int k = 0; k < nf; ++k) place(free_[k], {xy_(P(k), 0), xy_(P(k), 1), z_(P(k))});
  for (size_t k = 0; k < pinned_.size(); ++k) place(pinned_[k], targets_.row(k));
  return m;
}

}  // namespace cubist
