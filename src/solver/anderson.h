// Anderson acceleration of a fixed-point iteration x <- G(x) (Walker and Ni 2011, "type II"), as
// Peng, Deng, Zhang and Liu ("Anderson Acceleration for Geometry Optimization and Physics
// Simulation", SIGGRAPH 2018) apply it to local-global solvers: the next iterate combines the last
// m values of G so that the linearised residual G(x) - x is smallest. The caller guards it with
// the energy (an accelerated iterate that does not lower the energy is replaced by the plain one).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace cubist {

class AndersonAcceleration {
public:
  // `history`: m >= 1 past differences kept; `dimension`: the length of x.
  AndersonAcceleration(int history, Eigen::Index dimension);

  // Where the caller writes g = G(x_k) before extrapolate(): `dimension` values inside the
  // history, in the column the next call replaces, so that neither G(x_k) nor x_k needs an array
  // of its own (at a million vertices each is 24 MB).
  double* plain_target() { return dG_.col(started_ ? (newest_ + 1) % m_ : 0).data(); }
  // Takes x_k (in `x`) and g = G(x_k) (at plain_target()); writes the next iterate into `x`.
  // The first call after construction or reset() returns g itself. Allocates nothing.
  void extrapolate(double* x);

  // Forgets the history: the next call returns g. For when G changes (a new lambda, new pins) or
  // an accelerated iterate was rejected.
  void reset() {
    stored_ = 0;
    started_ = false;
  }

  int history() const { return m_; }
  // G(x_k) of the last extrapolate() call: the plain step, for when the extrapolation is refused.
  const double* last_plain() const { return g_previous_.data(); }
  // Columns in use, 0 .. m: how many past steps the last extrapolation combined.
  int columns() const { return stored_; }

private:
  int m_;
  Eigen::Index n_;
  Eigen::MatrixXd dF_, dG_;  // n by m: differences of successive residuals f = g - x and of g
  Eigen::VectorXd f_previous_, g_previous_;  // f and g of the last call
  Eigen::MatrixXd gram_;  // m by m: dF^T dF
  Eigen::VectorXd projection_;
  // Per-block partial sums of the products (fixed blocks added in order: the same bits on any
  // thread count).
  std::vector<double> partial_;
  int stored_ = 0, newest_ = -1;
  bool started_ = false;
};

}  // namespace cubist
