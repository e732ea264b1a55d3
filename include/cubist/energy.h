// An evaluation of the cubic-stylization energy of a deformed mesh, for comparing results (ours,
// the authors') by one yardstick: the rotations refitted tightly for the positions given. It
// shares the solver's definitions, not its state: the edge sets and weights (spokes_and_rims,
// edge_weights) and the one-vertex ADMM kernel of the local step (admm.h), run from a cold start
// with its own tight tolerances instead of the run's warm-started iterates.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"
#include "cubist/options.h"
#include "cubist/style.h"

namespace cubist {

struct EnergyEvaluation {
  double arap = 0.0, style_term = 0.0;
  double energy() const { return arap + style_term; }
  double cubeness = 0.0;  // area-weighted mean |n_f|_1 of the deformed mesh
};

// The ADMM settings of the evaluator: tight enough that the fitted rotations, not the solver's
// tolerances, decide the figure (as in shared/reference/README.md).
AdmmParameters evaluation_admm();

// E(U, R) with each R_i refitted for U: ADMM started from the pure-ARAP rotation R0
// (z = R0 n, u = 0, rho = rho0), then arap = sum_i 1/2 sum_{E_i} w |R_i d - e|^2 and
// style_term = sum_i lambda a_i |R_i n_i|_1 (h_P(A^T R_i n_i) for a polyhedral style; "l1" in files, as the authors name it). V and U are #V by 3, in the same (normalised) frame.
EnergyEvaluation evaluate_energy(const Vertices& V, const Faces& F, const Vertices& U, double lambda,
                                 const AdmmParameters& admm = evaluation_admm());
// The same with one lambda per vertex.
EnergyEvaluation evaluate_energy(const Vertices& V, const Faces& F, const Vertices& U,
                                 const Eigen::VectorXd& lambda,
                                 const AdmmParameters& admm = evaluation_admm(), const StyleFrame& style = {},
                                 const std::vector<Eigen::Matrix3d>& vertex_axes = {},
                                 Weights weights = Weights::cotan);

}  // namespace cubist
