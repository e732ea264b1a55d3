// The energy evaluation of cubist/energy.h over a solver's own precomputed data.
#pragma once

#include <vector>

#include "solver/admm.h"
#include "cubist/energy.h"
#include "solver/local_step.h"

namespace cubist {

// evaluate_energy over precomputed local-step data (its cubic weights lambda_i a_i, cube and axes), with
// ADMM started from `start` where given (one state per vertex, as a solver's warm start leaves
// it: the same optimum, reached in fewer iterations) instead of from the pure-ARAP rotation.
EnergyEvaluation evaluate_energy(const LocalStepData& data, const Vertices& V, const Faces& F,
                                 const Vertices& U, const AdmmParameters& admm = evaluation_admm(),
                                 const std::vector<AdmmState>& start = {});

}  // namespace cubist
