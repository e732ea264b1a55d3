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
  const int blocks = (n + lane_count - 1) / lane_count;
  // Vertices go through ADMM lane_count at a time, in fixed blocks: each lane computes exactly
  // what the one-vertex kernel would, so neither the blocking nor the thread count changes a bit.
#pragma omp parallel for schedule(dynamic, 32)
  for (int block = 0; block < blocks; ++block) {
    Mat3<Lanes> S_pre;
    Vec3<Lanes> normal;
    Lanes cubic_weight;
    AdmmVariables<Lanes> state;
    double half_deformed[lane_count];
    Eigen::Matrix3d covariance[lane_count];
    for (int k = 0; k < lane_count; ++k) {
      const int i = block * lane_count + k;
      // A lane past the last vertex solves S = 0, n = 0: it stops after one iteration.
      covariance[k] = i < n ? gather_covariance(data.edges, i, U, half_deformed[k])
                            : Eigen::Matrix3d::Zero();
      const AdmmState st = i < n ? buffers.admm[i] : AdmmState{{0, 0, 0}, {0, 0, 0}, 1.0};
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          S_pre.e[r][c][k] = covariance[k](r, c);
          state.basis.e[r][c][k] = st.basis(r, c);
        }
        normal.e[r][k] = i < n ? data.normals(i, r) : 0.0;
        state.z.e[r][k] = st.z(r);
        state.u.e[r][k] = st.u(r);
      }
      state.rho[k] = st.rho;
      cubic_weight[k] = i < n ? data.cubic_weight(i) : 0.0;
    }
    const AdmmResult<Lanes> result = fit_rotation_admm(S_pre, normal, cubic_weight, state, p);
    for (int k = 0; k < lane_count; ++k) {
      const int i = block * lane_count + k;
      if (i >= n) break;
      Eigen::Matrix3d R;
      AdmmState& st = buffers.admm[i];
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          R(r, c) = result.R.e[r][c][k];
          st.basis(r, c) = state.basis.e[r][c][k];
        }
        st.z(r) = state.z.e[r][k];
        st.u(r) = state.u.e[r][k];
      }
      st.rho = state.rho[k];
      buffers.rotations[i] = R;
      // 1/2 sum w |R d - e|^2 = 1/2 sum w |d|^2 + 1/2 sum w |e|^2 - tr(R S_pre)
      buffers.arap(i) = data.edges.rest_energy(i) + half_deformed[k] - (R * covariance[k]).trace();
      buffers.l1(i) = data.cubic_weight(i) * (R * data.normals.row(i).transpose()).lpNorm<1>();
      buffers.iterations(i) = static_cast<int>(result.iterations[k]);
      buffers.capped(i) = result.converged[k] == 0;
      buffers.primal(i) = result.primal[k];
      buffers.dual(i) = result.dual[k];
    }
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
