#include "solver/anderson.h"

#include <algorithm>
#include <cmath>

#include "cubist/error.h"

namespace cubist {

namespace {
// Fixed block length of the reductions: a block is summed in order by one thread, the blocks'
// sums in order after, so the result does not depend on how many threads there are.
constexpr Eigen::Index block = 4096;
constexpr int max_history = 32;
}  // namespace

AndersonAcceleration::AndersonAcceleration(int history, Eigen::Index dimension) : m_(history), n_(dimension) {
  check(history >= 1 && history <= max_history, "Anderson history must be 1 .. 32");
  dF_.resize(n_, m_);
  dG_.resize(n_, m_);
  f_previous_.resize(n_);
  g_previous_.resize(n_);
  gram_ = Eigen::MatrixXd::Zero(m_, m_);
  projection_.resize(m_);
  partial_.resize(static_cast<size_t>((n_ + block - 1) / block) * 2 * max_history);
}

namespace {

// gamma minimising |f - dF gamma| over s columns, from gram = dF^T dF and projection = dF^T f:
// the normal equations, scaled to unit diagonal and slightly regularised (successive
// differences are often nearly parallel). gamma stays zero, the plain step, where they are not
// positive definite.
void least_squares_coefficients(const Eigen::MatrixXd& gram, const Eigen::VectorXd& projection, int s,
                                double* gamma) {
  double scale[max_history], A[max_history][max_history], y[max_history];
  for (int i = 0; i < s; ++i) scale[i] = gram(i, i) > 0.0 ? 1.0 / std::sqrt(gram(i, i)) : 0.0;
  for (int i = 0; i < s; ++i) {
    for (int k = 0; k < s; ++k) A[i][k] = gram(i, k) * scale[i] * scale[k];
    A[i][i] += 1e-10;
    y[i] = projection(i) * scale[i];
  }
  // Cholesky A = C C^T in place (lower), then two substitutions.
  for (int k = 0; k < s; ++k) {
    double d = A[k][k];
    for (int p = 0; p < k; ++p) d -= A[k][p] * A[k][p];
    if (!(d > 0.0)) return;
    A[k][k] = std::sqrt(d);
    for (int i = k + 1; i < s; ++i) {
      double v = A[i][k];
      for (int p = 0; p < k; ++p) v -= A[i][p] * A[k][p];
      A[i][k] = v / A[k][k];
    }
  }
  for (int i = 0; i < s; ++i) {
    for (int p = 0; p < i; ++p) y[i] -= A[i][p] * y[p];
    y[i] /= A[i][i];
  }
  for (int i = s - 1; i >= 0; --i) {
    for (int p = i + 1; p < s; ++p) y[i] -= A[p][i] * y[p];
    y[i] /= A[i][i];
  }
  for (int i = 0; i < s; ++i) gamma[i] = y[i] * scale[i];
}

}  // namespace

void AndersonAcceleration::extrapolate(double* x) {
  const Eigen::Index blocks = static_cast<Eigen::Index>((n_ + block - 1) / block);
  if (!started_) {  // nothing to combine yet: the plain step
    const double* g = plain_target();
    started_ = true;
    for (Eigen::Index i = 0; i < n_; ++i) {
      f_previous_(i) = g[i] - x[i];
      g_previous_(i) = g[i];
      x[i] = g[i];
    }
    return;
  }
  // The newest column replaces the oldest once all m are in use.
  newest_ = (newest_ + 1) % m_;
  stored_ = std::min(stored_ + 1, m_);
  const int j = newest_, s = stored_;
  // One pass: the residual, the new differences, and their products with every column in use,
  // as partial sums per block (added up in block order below). Small problems stay on one
  // thread, where a parallel region would cost more than the work.
#pragma omp parallel for schedule(static) if (blocks > 16)
  for (Eigen::Index k = 0; k < blocks; ++k) {
    const Eigen::Index first = k * block, last = std::min(n_, first + block);
    double* partial = partial_.data() + k * 2 * max_history;
    for (int i = 0; i < 2 * s; ++i) partial[i] = 0.0;
    for (Eigen::Index r = first; r < last; ++r) {
      const double g = dG_(r, j);  // G(x_k), written there by the caller (plain_target)
      const double f = g - x[r];
      const double df = f - f_previous_(r);
      dF_(r, j) = df;
      dG_(r, j) = g - g_previous_(r);
      g_previous_(r) = g;  // read above, no longer needed: g kept for the next call
      f_previous_(r) = f;  // likewise the residual
      for (int i = 0; i < s; ++i) {
        const double column = i == j ? df : dF_(r, i);
        partial[i] += column * df;     // gram(i, j)
        partial[s + i] += column * f;  // projection(i)
      }
    }
  }
  for (int i = 0; i < s; ++i) {
    double gram = 0.0, projection = 0.0;
    for (Eigen::Index k = 0; k < blocks; ++k) {
      gram += partial_[k * 2 * max_history + i];
      projection += partial_[k * 2 * max_history + s + i];
    }
    gram_(i, j) = gram_(j, i) = gram;
    projection_(i) = projection;
  }
  double gamma[max_history] = {};
  least_squares_coefficients(gram_, projection_, s, gamma);
  // x = g - dG gamma over the columns in use.
#pragma omp parallel for schedule(static) if (blocks > 16)
  for (Eigen::Index k = 0; k < blocks; ++k) {
    const Eigen::Index first = k * block, last = std::min(n_, first + block);
    for (Eigen::Index r = first; r < last; ++r) {
      double next = g_previous_(r);  // g
      for (int i = 0; i < s; ++i) next -= gamma[i] * dG_(r, i);
      x[r] = next;
    }
  }
}

}  // namespace cubist
