// The per-vertex rotation fit of the local step: ADMM on
//   min_R  -tr(R S_pre) + lambda a |z|_1   subject to  z = R n,
// with Boyd et al.'s adaptive penalty (Distributed Optimization and Statistical Learning via
// ADMM, 2011, section 3.4.1) and warm start. The algorithm is DESIGN.md's, step for step.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "svd3.h"

namespace cubist {

struct AdmmParameters {
  double rho0 = 1e-3;     // initial penalty (the authors' C++ code; their paper says 1e-4)
  double eps_abs = 1e-5;  // absolute tolerance, in the normalised frame
  double eps_rel = 1e-3;  // relative tolerance
  double mu = 10.0;       // residual ratio that triggers a penalty change
  double tau = 2.0;       // factor of a penalty change
  int max_iterations = 100;
};

// What a vertex keeps between outer iterations. The deterministic start is z = n, u = 0.
// `basis` is the V of the last SVD, the warm start of the next: S changes little from one ADMM
// iteration, or one outer iteration, to the next, so its Jacobi sweeps start nearly diagonal.
struct AdmmState {
  Eigen::Vector3d z, u;
  double rho;
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
};

inline AdmmState initial_admm_state(const Eigen::Vector3d& n, const AdmmParameters& p) {
  return {n, Eigen::Vector3d::Zero(), p.rho0, Eigen::Matrix3d::Identity()};
}

struct AdmmOutcome {
  int iterations = 0;
  bool converged = false;
  double primal = 0.0, dual = 0.0;  // last residuals r and s
};

// Soft thresholding, the proximal operator of k |x|_1: sign(x) max(|x| - k, 0) per component.
inline Eigen::Vector3d shrink(const Eigen::Vector3d& x, double k) {
  Eigen::Vector3d y;
  for (int c = 0; c < 3; ++c) y(c) = std::copysign(std::max(std::abs(x(c)) - k, 0.0), x(c));
  return y;
}

// Runs ADMM from `state` and returns the last rotation iterate, also when the iteration cap is
// hit (the authors keep none in that case). `cubic_weight` is lambda_i a_i.
inline Eigen::Matrix3d fit_rotation_admm(const Eigen::Matrix3d& S_pre, const Eigen::Vector3d& n,
                                         double cubic_weight, AdmmState& state,
                                         const AdmmParameters& p, AdmmOutcome& outcome) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  auto& [z, u, rho, basis] = state;
  outcome = AdmmOutcome{};
  for (int k = 0; k < p.max_iterations; ++k) {
    R = svd3::closest_rotation(S_pre + rho * n * (z - u).transpose(), basis);
    const Eigen::Vector3d Rn = R * n;
    const Eigen::Vector3d z_old = z;
    z = shrink(Rn + u, cubic_weight / rho);
    u += Rn - z;
    const double r = (z - Rn).norm();
    const double s = rho * (z - z_old).norm();
    if (r > p.mu * s) {
      rho *= p.tau;
      u /= p.tau;
    } else if (s > p.mu * r) {
      rho /= p.tau;
      u *= p.tau;
    }
    const double eps_primal = std::sqrt(6.0) * p.eps_abs + p.eps_rel * std::max(Rn.norm(), z.norm());
    const double eps_dual = std::sqrt(3.0) * p.eps_abs + p.eps_rel * (rho * u).norm();
    outcome.iterations = k + 1;
    outcome.primal = r;
    outcome.dual = s;
    if (r < eps_primal && s < eps_dual) {
      outcome.converged = true;
      break;
    }
  }
  return R;
}

}  // namespace cubist
