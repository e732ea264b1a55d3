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
  Eigen::VectorXd arap, style_term;
  evaluation_fit(data, U, admm, start, arap, style_term);
  EnergyEvaluation result;
  for (int i = 0; i < n; ++i) {  // in vertex order: the same sum on any thread count
    result.arap += arap(i);
    result.style_term += style_term(i);
  }
  result.cubeness = cubeness(U, F, style.axes, style.polyhedron.get());
  return result;
}

}  // namespace cubist
