// The per-vertex rotation fit of the local step: ADMM on
//   min_R  -tr(R S_pre) + lambda a |z|_1   subject to  z = R n,
// with Boyd et al.'s adaptive penalty (Distributed Optimization and Statistical Learning via
// ADMM, 2011, section 3.4.1) and warm start. The algorithm is DESIGN.md's, step for step.
// Written once over T = double (one vertex) or Lanes (several side by side, each with its own
// stopping test: a lane that has stopped is frozen while the others go on).
#pragma once

#include <limits>
#include <memory>

#include <Eigen/Core>

#include "cubist/options.h"
#include "geometry/polyhedral_style.h"
#include "util/svd3.h"

namespace cubist {

// What a vertex keeps between outer iterations. The deterministic start is z = n, u = 0.
// `basis` is the V of the last SVD, the warm start of the next: S changes little from one ADMM
// iteration, or one outer iteration, to the next, so its Jacobi sweeps start nearly diagonal.
struct AdmmState {
  Eigen::Vector3d z, u;
  double rho;
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
};

// `scale`: the vertex's factor on rho0 (LocalStepData::admm_scale).
inline AdmmState initial_admm_state(const Eigen::Vector3d& n, const AdmmParameters& p, double scale = 1.0) {
  return {n, Eigen::Vector3d::Zero(), p.rho0 * scale, Eigen::Matrix3d::Identity()};
}

template <class T>
struct AdmmVariables {
  Vec3<T> z, u;
  T rho;
  Mat3<T> basis;
};

template <class T>
struct AdmmResult {
  Mat3<T> R;
  T iterations, primal, dual;  // last residuals r and s
  MaskOf<T> converged;
  Vec3<T> frame_normal{};  // A^T R n at R: what the style term of the energy measures
};

// Soft thresholding, the proximal operator of k |x|_1: sign(x) max(|x| - k, 0) per component.
template <class T>
[[gnu::always_inline]] inline Vec3<T> shrink(const Vec3<T>& x, T k) {
  Vec3<T> y;
  for (int c = 0; c < 3; ++c) y.e[c] = copysign(max(abs(x.e[c]) - k, constant<T>(0.0)), x.e[c]);
  return y;
}

inline Eigen::Vector3d shrink(const Eigen::Vector3d& x, double k) {
  return to_eigen(shrink(from_eigen(x), k));
}

// Soft thresholding with a threshold per component, k w_c.
template <class T>
[[gnu::always_inline]] inline Vec3<T> shrink(const Vec3<T>& x, T k, const Vec3<T>& w) {
  Vec3<T> y;
  for (int c = 0; c < 3; ++c) y.e[c] = copysign(max(abs(x.e[c]) - k * w.e[c], constant<T>(0.0)), x.e[c]);
  return y;
}

template <class T>
[[gnu::always_inline]] inline Vec3<T> transpose_times(const Mat3<T>& A, const Vec3<T>& x) {
  Vec3<T> y;
  for (int c = 0; c < 3; ++c) y.e[c] = A.e[0][c] * x.e[0] + A.e[1][c] * x.e[1] + A.e[2][c] * x.e[2];
  return y;
}

// The axes and weights broadcast to T.
template <class T>
struct StyleFrameOf {
  Mat3<T> axes;
  Vec3<T> weights;
  const PolyhedralStyle* polyhedron;
};

template <class T>
StyleFrameOf<T> broadcast_axes(const StyleFrame& style) {
  StyleFrameOf<T> out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.axes.e[r][c] = constant<T>(style.axes(r, c));
    out.weights.e[r] = constant<T>(style.weights(r));
  }
  out.polyhedron = style.polyhedron.get();
  return out;
}

// lambda_i a_i |W y|_1 for the cube's axis weights W, or lambda_i a_i h_P(y) for a polyhedral
// style, at y = A^T R n. One formula for the kernel's lanes and the one-vertex evaluation, so both
// give the same bits.
template <class T>
[[gnu::always_inline]] inline T style_term_of(const StyleFrameOf<T>& style, T style_weight,
                                              const Vec3<T>& y) {
  if (style.polyhedron) return style_weight * support(*style.polyhedron, y);
  const Vec3<T>& w = style.weights;
  return style_weight * (w.e[0] * abs(y.e[0]) + w.e[1] * abs(y.e[1]) + w.e[2] * abs(y.e[2]));
}

// One ADMM iteration for the lanes in `active` (the others are left as they are): updates
// `state` and out.R, out.iterations and the residuals, and returns the lanes that met the
// stopping test. `style_weight` is lambda_i a_i; `eps_abs` and `rho_max` (the bound on rho) are
// per lane, for vertices whose constants scale with their area.
template <class T>
[[gnu::always_inline]] inline MaskOf<T> admm_iteration(const Mat3<T>& S_pre, const Vec3<T>& n, T style_weight,
                                                       AdmmVariables<T>& state, AdmmResult<T>& out,
                                                       MaskOf<T> active, const AdmmParameters& p, T eps_abs,
                                                       T rho_max, const StyleFrameOf<T>& style) {
  auto& [z, u, rho, basis] = state;
  Mat3<T> S = S_pre;
  const Vec3<T> target = style.axes * (z - u);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) S.e[r][c] = S.e[r][c] + rho * n.e[r] * target.e[c];
  Mat3<T> new_basis = basis;
  const Mat3<T> R = svd3::closest_rotation(S, new_basis);
  const Vec3<T> Rn = transpose_times(style.axes, R * n);  // A^T R n
  const Vec3<T> z_new = style.polyhedron ? polyhedral_shrink(*style.polyhedron, Rn + u, style_weight / rho)
                                         : shrink(Rn + u, style_weight / rho, style.weights);
  Vec3<T> u_new = u + Rn - z_new;
  const T r_norm = norm(z_new - Rn);
  const T s_norm = rho * norm(z_new - z);
  const auto raise = mask_and(r_norm > p.mu * s_norm, rho * p.tau <= rho_max);
  const auto lower = mask_and(mask_not(raise), s_norm > p.mu * r_norm);
  const T rho_new = select(raise, rho * p.tau, select(lower, rho / p.tau, rho));
  u_new = select(raise, Vec3<T>{{u_new.e[0] / p.tau, u_new.e[1] / p.tau, u_new.e[2] / p.tau}},
                 select(lower, Vec3<T>{{u_new.e[0] * p.tau, u_new.e[1] * p.tau, u_new.e[2] * p.tau}}, u_new));
  const T eps_primal = 2.449489742783178 * eps_abs + p.eps_rel * max(norm(Rn), norm(z_new));
  const Vec3<T> scaled_u{{rho_new * u_new.e[0], rho_new * u_new.e[1], rho_new * u_new.e[2]}};
  const T eps_dual = 1.7320508075688772 * eps_abs + p.eps_rel * norm(scaled_u);  // sqrt 3
  // Commit this iteration where the lane was still running.
  out.R = select(active, R, out.R);
  out.frame_normal = select(active, Rn, out.frame_normal);
  basis = select(active, new_basis, basis);
  z = select(active, z_new, z);
  u = select(active, u_new, u);
  rho = select(active, rho_new, rho);
  out.iterations = select(active, out.iterations + 1.0, out.iterations);
  out.primal = select(active, r_norm, out.primal);
  out.dual = select(active, s_norm, out.dual);
  return mask_and(active, mask_and(r_norm < eps_primal, s_norm < eps_dual));
}

// Runs ADMM from `state` and returns the last rotation iterate, also when the iteration cap is
// hit (the authors keep none in that case).
template <class T>
[[gnu::always_inline]] inline AdmmResult<T> fit_rotation_admm(const Mat3<T>& S_pre, const Vec3<T>& n,
                                                              T style_weight, AdmmVariables<T>& state,
                                                              const AdmmParameters& p,
                                                              const StyleFrameOf<T>& style) {
  const T zero = constant<T>(0.0);
  AdmmResult<T> out{identity3<T>(), zero, zero, zero, zero < zero};
  auto active = zero == zero;
  for (int k = 0; k < p.max_iterations; ++k) {
    const auto stop = admm_iteration(S_pre, n, style_weight, state, out, active, p, constant<T>(p.eps_abs),
                                     constant<T>(p.rho_growth * p.rho0), style);
    out.converged = mask_or(out.converged, stop);
    active = mask_and(active, mask_not(stop));
    if (!any(active)) break;
  }
  return out;
}

struct AdmmOutcome {
  int iterations = 0;
  bool converged = false;
  double primal = 0.0, dual = 0.0;
};

// The same for one vertex, on Eigen types.
inline Eigen::Matrix3d fit_rotation_admm(const Eigen::Matrix3d& S_pre, const Eigen::Vector3d& n,
                                         double style_weight, AdmmState& state, const AdmmParameters& p,
                                         AdmmOutcome& outcome, const StyleFrame& style = {}) {
  AdmmVariables<double> v{from_eigen(state.z), from_eigen(state.u), state.rho, from_eigen(state.basis)};
  const AdmmResult<double> result =
      fit_rotation_admm(from_eigen(S_pre), from_eigen(n), style_weight, v, p, broadcast_axes<double>(style));
  state = {to_eigen(v.z), to_eigen(v.u), v.rho, to_eigen(v.basis)};
  outcome = {static_cast<int>(result.iterations), result.converged, result.primal, result.dual};
  return to_eigen(result.R);
}

}  // namespace cubist
