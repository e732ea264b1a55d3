#include "anderson.h"

#include <algorithm>
#include <cmath>

#include "error.h"

namespace cubist {

namespace {
// Fixed block length of the reductions: a block is summed in order by one thread, the blocks'
// sums in order after, so the result does not depend on how many threads there are.
constexpr Eigen::Index block = 4096;
constexpr int max_history = 32;
}  // namespace

AndersonAcceleration::AndersonAcceleration(int history, Eigen::Index dimension)
    : m_(history), n_(dimension) {
  check(history >= 1 && history <= max_history, "Anderson history must be 1 .. 32");
  dF_.resize(n_, m_);
  dG_.resize(n_, m_);
  f_.resize(n_);
  f_previous_.resize(n_);
  g_previous_.resize(n_);
  gram_ = Eigen::MatrixXd::Zero(m_, m_);
  projection_.resize(m_);
  gamma_.resize(m_);
  partial_.resize(static_cast<size_t>((n_ + block - 1) / block));
}

double AndersonAcceleration::dot(const double* a, const double* b) const {
  const Eigen::Index blocks = static_cast<Eigen::Index>(partial_.size());
#pragma omp parallel for schedule(static)
  for (Eigen::Index k = 0; k < blocks; ++k) {
    const Eigen::Index first = k * block, last = std::min(n_, first + block);
    double sum = 0.0;
    for (Eigen::Index i = first; i < last; ++i) sum += a[i] * b[i];
    partial_[k] = sum;
  }
  double total = 0.0;
  for (double p : partial_) total += p;
  return total;
}

void AndersonAcceleration::extrapolate(const double* g, double* x) {
  const Eigen::Map<const Eigen::VectorXd> G(g, n_);
  Eigen::Map<Eigen::VectorXd> X(x, n_);
  f_ = G - X;
  if (!started_) {  // nothing to combine yet: the plain step
    started_ = true;
    f_previous_.swap(f_);
    g_previous_ = G;
    X = G;
    return;
  }
  // The newest column replaces the oldest once all m are in use.
  newest_ = (newest_ + 1) % m_;
  stored_ = std::min(stored_ + 1, m_);
  const int j = newest_;
  dF_.col(j) = f_ - f_previous_;
  dG_.col(j) = G - g_previous_;
  for (int i = 0; i < stored_; ++i) {
    gram_(i, j) = gram_(j, i) = dot(dF_.col(i).data(), dF_.col(j).data());
    projection_(i) = dot(dF_.col(i).data(), f_.data());
  }
  // min |f - dF gamma| by the normal equations, scaled to unit diagonal and slightly
  // regularised: successive differences are often nearly parallel.
  const int s = stored_;
  double scale[max_history], A[max_history][max_history], y[max_history];
  for (int i = 0; i < s; ++i) scale[i] = gram_(i, i) > 0.0 ? 1.0 / std::sqrt(gram_(i, i)) : 0.0;
  for (int i = 0; i < s; ++i) {
    for (int k = 0; k < s; ++k) A[i][k] = gram_(i, k) * scale[i] * scale[k];
    A[i][i] += 1e-10;
    y[i] = projection_(i) * scale[i];
  }
  // Cholesky A = C C^T in place (lower), then two substitutions.
  bool positive = true;
  for (int k = 0; k < s && positive; ++k) {
    double d = A[k][k];
    for (int p = 0; p < k; ++p) d -= A[k][p] * A[k][p];
    if (!(d > 0.0)) {
      positive = false;
      break;
    }
    A[k][k] = std::sqrt(d);
    for (int i = k + 1; i < s; ++i) {
      double v = A[i][k];
      for (int p = 0; p < k; ++p) v -= A[i][p] * A[k][p];
      A[i][k] = v / A[k][k];
    }
  }
  gamma_.setZero();
  if (positive) {
    for (int i = 0; i < s; ++i) {
      for (int p = 0; p < i; ++p) y[i] -= A[i][p] * y[p];
      y[i] /= A[i][i];
    }
    for (int i = s - 1; i >= 0; --i) {
      for (int p = i + 1; p < s; ++p) y[i] -= A[p][i] * y[p];
      y[i] /= A[i][i];
    }
    for (int i = 0; i < s; ++i) gamma_(i) = y[i] * scale[i];
  }
  f_previous_.swap(f_);
  g_previous_ = G;
  // x = g - dG gamma, over the columns in use.
  X = G;
  for (int i = 0; i < s; ++i) X.noalias() -= gamma_(i) * dG_.col(i);
}

}  // namespace cubist
