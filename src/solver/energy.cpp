#include "solver/solver_energy.h"

#include "geometry/cotmatrix.h"
#include "geometry/edge_weights.h"
#include "solver/local_step.h"
#include "geometry/spokes_and_rims.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

AdmmParameters evaluation_admm() {
  AdmmParameters p;
  p.eps_abs = 1e-9;
  p.eps_rel = 1e-7;
  p.max_iterations = 2000;
  return p;
}

EnergyEvaluation evaluate_energy(const Vertices& V, const Faces& F, const Vertices& U, double lambda,
                                 const AdmmParameters& admm) {
  return evaluate_energy(V, F, U, Eigen::VectorXd::Constant(V.rows(), lambda), admm);
}

EnergyEvaluation evaluate_energy(const Vertices& V, const Faces& F, const Vertices& U,
                                 const Eigen::VectorXd& lambda, const AdmmParameters& admm,
                                 const StyleFrame& style, const std::vector<Eigen::Matrix3d>& vertex_axes,
                                 Weights weights) {
  const int n = static_cast<int>(V.rows());
  const EdgeWeights w = edge_weights(V, F, weights);
  LocalStepData data;
  data.edges = spokes_and_rims(V, w.F, cotangent_laplacian(n, w.F, w.C));
  data.normals = area_weighted_vertex_normals(V, F);
  data.style_weight = barycentric_areas(V, F).cwiseProduct(lambda);
  data.style = style;
  data.vertex_axes = vertex_axes;
  return evaluate_energy(data, V, F, U, admm);
}

EnergyEvaluation evaluate_energy(const LocalStepData& data, const Vertices& V, const Faces& F,
                                 const Vertices& U, const AdmmParameters& admm,
                                 const std::vector<AdmmState>& start) {
  const int n = static_cast<int>(V.rows());
  const StyleFrame& style = data.style;
  const SpokesAndRims& edges = data.edges;
  Eigen::VectorXd arap(n), style_term(n);
#pragma omp parallel for schedule(dynamic, 256)
  for (int i = 0; i < n; ++i) {
    const VertexCovariance covariance = gather_covariance(edges, i, U);
    const Eigen::Matrix3d& S_pre = covariance.S;
    const Eigen::Vector3d normal = data.normals.row(i);
    const StyleFrame local{data.axes(i), style.weights, style.polyhedron};
    AdmmState state;
    if (start.empty()) {
      Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d R0 = svd3::closest_rotation(S_pre, basis);
      state = {local.axes.transpose() * (R0 * normal), Eigen::Vector3d::Zero(), admm.rho0, basis};
    } else {
      state = start[i];
    }
    AdmmOutcome outcome;
    const Eigen::Matrix3d R =
        fit_rotation_admm(S_pre, normal, data.style_weight(i), state, admm, outcome, local);
    arap(i) = arap_vertex_energy(covariance, R);
    style_term(i) = style_energy(data, i, R);
  }
  EnergyEvaluation result;
  for (int i = 0; i < n; ++i) {  // in vertex order: the same sum on any thread count
    result.arap += arap(i);
    result.style_term += style_term(i);
  }
  result.cubeness = cubeness(U, F, style.axes, style.polyhedron.get());
  return result;
}

}  // namespace cubist
