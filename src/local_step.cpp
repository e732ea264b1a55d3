#include "local_step.h"

#include <algorithm>

namespace cubist {

void LocalStepBuffers::reset(const LocalStepData& data, const AdmmParameters& p) {
  const Eigen::Index n = data.normals.rows();
  rotations.assign(n, Eigen::Matrix3d::Identity());
  admm.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) admm[i] = initial_admm_state(data.normals.row(i), p);
  arap = l1 = primal = dual = Eigen::VectorXd::Zero(n);
  iterations = Eigen::VectorXi::Zero(n);
  capped = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(n, false);
}

Eigen::Matrix3d gather_covariance(const SpokesAndRims& edges, int i, const Vertices& U,
                                  double& half_deformed_energy) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  double deformed = 0.0;
  const double* u = U.data();
  for (int t = edges.offsets[i]; t < edges.offsets[i + 1]; ++t) {
    const EdgeTerm& term = edges.terms[t];
    const double* ua = u + 3 * term.a;
    const double* ub = u + 3 * term.b;
    const double e[3] = {ub[0] - ua[0], ub[1] - ua[1], ub[2] - ua[2]};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) S(r, c) += term.weighted_rest[r] * e[c];
    deformed += term.weight * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  }
  half_deformed_energy = 0.5 * deformed;
  return S;
}

LocalStepSummary local_step(const LocalStepData& data, const Vertices& U,
                            const AdmmParameters& p, LocalStepBuffers& buffers) {
  const int n = static_cast<int>(data.normals.rows());
#pragma omp parallel for schedule(dynamic, 256)
  for (int i = 0; i < n; ++i) {
    double half_deformed = 0.0;
    const Eigen::Matrix3d S_pre = gather_covariance(data.edges, i, U, half_deformed);
    const Eigen::Vector3d normal = data.normals.row(i);
    AdmmOutcome outcome;
    const Eigen::Matrix3d R =
        fit_rotation_admm(S_pre, normal, data.cubic_weight(i), buffers.admm[i], p, outcome);
    buffers.rotations[i] = R;
    // 1/2 sum w |R d - e|^2 = 1/2 sum w |d|^2 + 1/2 sum w |e|^2 - tr(R S_pre)
    buffers.arap(i) = data.edges.rest_energy(i) + half_deformed - (R * S_pre).trace();
    buffers.l1(i) = data.cubic_weight(i) * (R * normal).lpNorm<1>();
    buffers.iterations(i) = outcome.iterations;
    buffers.capped(i) = !outcome.converged;
    buffers.primal(i) = outcome.primal;
    buffers.dual(i) = outcome.dual;
  }
  return summarise(buffers);
}

LocalStepSummary summarise(const LocalStepBuffers& buffers) {
  LocalStepSummary s;
  const Eigen::Index n = buffers.arap.size();
  long total = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    s.arap += buffers.arap(i);
    s.l1 += buffers.l1(i);
    total += buffers.iterations(i);
    s.max_iterations = std::max(s.max_iterations, buffers.iterations(i));
    s.capped += buffers.capped(i) ? 1 : 0;
  }
  s.mean_iterations = n > 0 ? static_cast<double>(total) / static_cast<double>(n) : 0.0;
  return s;
}

}  // namespace cubist
