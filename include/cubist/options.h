// The options of a stylization and what each iteration reports.
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "cubist/error.h"
#include "cubist/style.h"

namespace cubist {

struct AdmmParameters {
  double rho0 = 1e-3;     // initial penalty (the authors' C++ code; their paper says 1e-4)
  double eps_abs = 1e-5;  // absolute tolerance, in the normalised frame
  double eps_rel = 1e-3;  // relative tolerance
  double mu = 10.0;       // residual ratio that triggers a penalty change
  double tau = 2.0;       // factor of a penalty change
  int max_iterations = 100;
  // Boyd's rule raises rho at most to rho_growth * rho0 (the authors: no bound). Left unbounded, a
  // vertex whose start was far off can end with a penalty thousands of times what its problem
  // needs, where z and R n agree closely but creep toward the solution by tiny steps, so that
  // it runs to the iteration cap at every outer iteration.
  double rho_growth = std::numeric_limits<double>::infinity();
};

// Edge weights of the three schemes: `cotan` as they are, `clamped` (every face's share of an
// edge weight at least zero, so that every term of the energy is), `intrinsic` on the intrinsic
// Delaunay triangulation (clamped too where an edge could not be flipped).
enum class WeightScheme { cotan, clamped, intrinsic };
const char* to_string(WeightScheme scheme);

// What the solver and the evaluator use: `automatic` is exactly the cotangent weights, bit for
// bit, where none is negative, else the clamped ones (docs/design.md says why).
enum class Weights { automatic, cotan, clamped, intrinsic };

// Stopping rules combine: the run stops at the first one met. reldV (the authors') and the
// iteration cap are always on; the energy rule and the time budget are off at 0.
struct StylizeOptions {
  double lambda = 0.2;            // cubeness; the same meaning on any input size (normalised frame)
  double tolerance = 1e-3;        // stop when reldV < tolerance
  int max_iterations = 1000;      // outer local-global iterations
  double energy_tolerance = 0.0;  // stop when |E_k - E_k-1| / E_k-1 < this (0: off)
  double time_budget_s = 0.0;     // stop once the iterations took this long (0: off)
  bool warm_start = true;         // keep z, u, rho, V between iterations (off: restart each time)
  // Anderson acceleration of the outer iteration: how many past steps it combines (0: off). An
  // accelerated iterate that does not lower the energy is replaced by the plain one.
  int anderson_history = 3;
  // Coarse-to-fine: how many coarser levels (each about an eighth of the vertices of the one
  // above) are stylized first, the coarsest first, each one's rotations carried to the next as
  // its start. 0: none; automatic_levels: as many as pay for themselves at the mesh's size.
  static constexpr int automatic_levels = -1;
  int coarse_levels = automatic_levels;
  // Stylizer::set_interactive solves meshes of at least this many vertices on a coarse proxy
  // while a user drags (smaller ones iterate fast enough as they are).
  int interactive_proxy_vertices = 200'000;
  StyleFrame style;  // the style: its polyhedron, orientation and (cube) axis weights
  // Edge weights (src/geometry/edge_weights.h): cotangent weights where none is negative, else
  // clamped.
  Weights weights = Weights::automatic;
  // Where the result is placed. The energy does not change when a piece (a connected component
  // of the faces) is translated, so each piece is placed on its own: `centroid` keeps each
  // piece's area-weighted centroid where it was (a model made of parts stays together: a duck's
  // eyes stay in its head); `bottom` keeps each piece over its centroid with its lowest point
  // along `up_axis` where it was (a print stays on its plate); a piece holding a user pin stays
  // where the pins hold it (they end exactly at their targets) under both. `whole` moves the
  // model as one, keeping the whole surface's centroid (pieces may drift apart); `pin` leaves
  // every piece where its pins hold it (one default pin per piece without a user pin: the
  // authors' placement). `automatic`: centroid (--plain: pin). Vertices no face uses stay put.
  enum class Anchor { automatic, pin, centroid, bottom, whole };
  Anchor anchor = Anchor::automatic;
  int up_axis = 1;  // y, as glTF, OBJ and most DCC exports have it; STL's printers use z (2)
  // ADMM's constants. The authors' rho0 and eps_abs are absolute in the normalised frame, where a
  // vertex's share of the energy shrinks with its area: the finer the mesh, the looser their
  // tolerance in effect, until warm-started ADMM stops after one iteration everywhere and the
  // outer iteration crawls (and stops early). With admm_per_vertex_area both are multiplied by
  // each vertex's area instead, the same accuracy at every resolution; the defaults equal rho0
  // 1.5e-4 and eps_abs 3e-6 at a vertex of area 3e-4 (typical of the authors' meshes), and the
  // penalty stays within 10 times its start (docs/design.md has the alternatives measured).
  AdmmParameters admm = {.rho0 = 0.5, .eps_abs = 1e-2, .rho_growth = 10.0};
  bool admm_per_vertex_area = true;
  // Threads of every parallel part (OpenMP): 0 uses OpenMP's default (all cores, or
  // OMP_NUM_THREADS); 1 also keeps the sparse solve on one thread.
  int threads = 0;
  void validate() const;  // throws InputError for negative or non-finite values

  // DESIGN.md's iteration exactly, as the authors run it: no Anderson acceleration, no coarse
  // levels, their absolute ADMM constants.
  static StylizeOptions plain();
};

// The names of the options' choices, one table each, as the command line (its options, checks
// and reports), the Python module and its stubs spell them (tests/python holds the stubs to
// these tables).
template <class Value>
struct Choice {
  const char* name;
  Value value;
};
std::span<const Choice<Weights>> weights_choices();                // auto, cotan, clamped, intrinsic
std::span<const Choice<StylizeOptions::Anchor>> anchor_choices();  // auto, pin, centroid, bottom, whole
std::span<const Choice<int>> up_axis_choices();                    // x, y, z: the axis's index

template <class Value>
std::vector<std::string> choice_names(std::span<const Choice<Value>> choices) {
  std::vector<std::string> names;
  for (const Choice<Value>& choice : choices) names.emplace_back(choice.name);
  return names;
}

// "a, b or c": names for a message or a help text.
std::string or_list(const std::vector<std::string>& names);

template <class Value>
std::string choice_list(std::span<const Choice<Value>> choices) {
  return or_list(choice_names(choices));
}

// The value of `name` among `choices`; InputError "WHAT: one of ..., got 'NAME'" otherwise.
template <class Value>
Value choice_named(std::span<const Choice<Value>> choices, const std::string& name, const std::string& what) {
  for (const Choice<Value>& choice : choices)
    if (name == choice.name) return choice.value;
  std::string message = what;
  message.append(": one of ").append(choice_list(choices)).append(", got '").append(name).append("'");
  throw InputError(message);
}

template <class Value>
const char* choice_name(std::span<const Choice<Value>> choices, Value value) {
  for (const Choice<Value>& choice : choices)
    if (choice.value == value) return choice.name;
  return "?";
}

const char* to_string(StylizeOptions::Anchor anchor);
const char* to_string(Weights weights);
// The anchor of a name (auto, pin, centroid, bottom, whole); InputError naming the choices.
StylizeOptions::Anchor anchor_from_string(const std::string& name);

enum class StopReason { running, reldV, energy, time_budget, max_iterations };
const char* to_string(StopReason reason);

// Sums over the vertices of one local step, as every backend reports them: the first part of
// an IterationRecord.
struct LocalStepSums {
  double arap = 0.0, style_term = 0.0;         // the energy's two terms at the step's positions and rotations
  double admm_mean = 0.0;                      // ADMM iterations per vertex
  int admm_max = 0, admm_capped = 0;           // the most, and how many vertices hit the cap
  double primal_mean = 0.0, primal_max = 0.0;  // last ADMM residuals r = |z - R n| per vertex
  double dual_mean = 0.0, dual_max = 0.0;      // and s = rho |z - z_prev|
  double transfer_ms = 0.0;                    // of the local step's time, moving data to and from a device
};

// One outer iteration. The energy is that of the positions the iteration started from, with the
// rotations its local step fitted to them.
struct IterationRecord : LocalStepSums {
  int iteration = 0;  // 1-based
  double energy = 0.0;
  double reldV = 0.0;          // max |U - U_prev| / max |U - V| after the global step
  double energy_change = 0.0;  // |E - E_prev| / E_prev (NaN at the first iteration)
  double local_ms = 0.0;       // rotations and right-hand side (on the backend)
  double global_ms = 0.0;      // the sparse solve
  // Anderson acceleration: the iterate of this record was extrapolated and kept (accelerated),
  // or extrapolated, found not to lower the energy and replaced by the plain one (rejected: the
  // record's local step ran twice).
  bool accelerated = false, rejected = false;
  int level = 0;  // 0: the input mesh; 1, 2, ...: the coarse levels of a coarse-to-fine solve
};

// One level of a coarse-to-fine solve, as far as it has run.
struct LevelSummary {
  int level = 0, vertices = 0, iterations = 0;
  double setup_s = 0.0;  // simplifying to this level and precomputing its solver
  double seconds = 0.0;  // its iterations, and carrying its result to the level above
  StopReason stop = StopReason::running;
};

struct EnergyTerms {
  double arap = 0.0, style_term = 0.0;
  double total() const { return arap + style_term; }
};

// The edge weights a solver uses: their scheme, how many of the mesh's own cotangent weights are
// negative, intrinsic edge flips.
struct WeightsInUse {
  WeightScheme scheme = WeightScheme::cotan;
  int negative = 0, flips = 0;
};

}  // namespace cubist
