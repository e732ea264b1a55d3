// StylizeOptions' checks and the names of the stop reasons (cubist/options.h).
#include <omp.h>

#include <algorithm>
#include <string>
#include <utility>

#include "cubist/error.h"
#include "cubist/options.h"
#include "solver/option_checks.h"

namespace cubist {

namespace {
using Anchor = StylizeOptions::Anchor;
constexpr Choice<Anchor> kAnchors[] = {{"auto", Anchor::automatic},
                                       {"pin", Anchor::pin},
                                       {"centroid", Anchor::centroid},
                                       {"bottom", Anchor::bottom},
                                       {"whole", Anchor::whole}};
constexpr Choice<Weights> kWeights[] = {{"auto", Weights::automatic},
                                        {"cotan", Weights::cotan},
                                        {"clamped", Weights::clamped},
                                        {"intrinsic", Weights::intrinsic}};
constexpr Choice<int> kUpAxes[] = {{"x", 0}, {"y", 1}, {"z", 2}};
}  // namespace

std::string or_list(const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i)
    list.append(i == 0 ? "" : i + 1 == names.size() ? " or " : ", ").append(names[i]);
  return list;
}

std::span<const Choice<Weights>> weights_choices() { return kWeights; }
std::span<const Choice<Anchor>> anchor_choices() { return kAnchors; }
std::span<const Choice<int>> up_axis_choices() { return kUpAxes; }

const char* to_string(Anchor anchor) { return choice_name(anchor_choices(), anchor); }
const char* to_string(Weights weights) { return choice_name(weights_choices(), weights); }

Anchor anchor_from_string(const std::string& name) { return choice_named(anchor_choices(), name, "anchor"); }

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::running:
      return "running";
    case StopReason::reldV:
      return "reldV";
    case StopReason::energy:
      return "energy";
    case StopReason::time_budget:
      return "time_budget";
    case StopReason::max_iterations:
      return "max_iterations";
  }
  return "?";
}

void StylizeOptions::validate() const {
  require_finite_nonnegative(lambda, "lambda");
  // Far past any style (1 is strong): the ARAP term would vanish below the cubic term's rounding
  // and the iteration would not settle.
  if (lambda > 1e4) throw InputError("lambda must be at most 10000, got " + std::to_string(lambda));
  require_finite_nonnegative(tolerance, "tolerance");
  require_finite_nonnegative(energy_tolerance, "energy tolerance");
  require_finite_nonnegative(time_budget_s, "time budget");
  if (max_iterations < 0) throw InputError("max iterations must be >= 0");
  if (!(admm.rho0 > 0.0) || !std::isfinite(admm.rho0)) throw InputError("rho0 must be > 0");
  require_finite_nonnegative(admm.eps_abs, "eps_abs");
  require_finite_nonnegative(admm.eps_rel, "eps_rel");
  if (!(admm.mu > 1.0) || !(admm.tau > 1.0)) throw InputError("mu and tau must be > 1");
  if (admm.max_iterations < 1) throw InputError("ADMM iterations must be >= 1");
  if (anderson_history < 0 || anderson_history > 32)
    throw InputError("the Anderson history must be 0 (off) .. 32");
  if (!is_rotation(style.axes)) throw InputError("the cube's axes must be a rotation");
  for (int k = 0; k < 3; ++k) require_finite_nonnegative(style.weights(k), "axis weight");
  if (threads < 0) throw InputError("the thread count must be >= 0 (0: all cores)");
  // More threads than a few per core only wait on each other; far more exhaust the OpenMP
  // runtime (threads=100000 crashed in libgomp).
  if (const int most = 4 * std::max(1, omp_get_num_procs()); threads > most)
    throw InputError("the thread count must be at most " + std::to_string(most) + " (four per core), got " +
                     std::to_string(threads));
  if (interactive_proxy_vertices < 0)
    throw InputError("interactive_proxy_vertices must be >= 0, got " + std::to_string(interactive_proxy_vertices));
  if (coarse_levels != automatic_levels && (coarse_levels < 0 || coarse_levels > 8))
    throw InputError("the coarse levels must be automatic or 0 .. 8, got " + std::to_string(coarse_levels));
  if (up_axis < 0 || up_axis > 2) throw InputError("the up axis must be 0 (x), 1 (y) or 2 (z)");
  if (style.polyhedron && style.weights != Eigen::Vector3d::Ones())
    throw InputError("axis weights apply to the cube style; a style's faces carry their own distances");
}

}  // namespace cubist
