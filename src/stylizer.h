// Cubic stylization (Liu and Jacobson 2019): the stateful solver and the one-call function.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <functional>
#include <future>
#include <memory>
#include <string>

#include "admm.h"
#include "anderson.h"
#include "coarsen.h"
#include "global_step.h"
#include "intrinsic_delaunay.h"
#include "local_step.h"
#include "mesh.h"
#include "step_backend.h"

namespace cubist {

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
  int hierarchy_levels = automatic_levels;
  CubeAxes cube;                  // orientation of the cube and per-axis weights of the L1 term
  // Edge weights (intrinsic_delaunay.h): cotangent weights where none is negative, else clamped.
  // `cubist bench --weights-study` (docs/benchmarks.md): on meshes simplified to a tenth or
  // jittered, cotan hit the iteration cap in 12 of 16, every one with a negative ARAP term, up
  // to 1978 faces turned over; clamped converged in 15 (the 16th capped under every scheme) with
  // none turned, intrinsic turned faces in 5. On the shared meshes as they are (0.01-4% of the
  // weights negative) clamped ends within 0.4% of cotan's energy and 0.003 of its cubeness.
  Weights weights = Weights::automatic;
  // Where the result is placed (the energy does not change under translation): `centroid` keeps
  // the surface's area-weighted centroid where the input's was; `bottom` keeps it over the
  // input's and the lowest point along `up_axis` at the input's lowest; `pin` leaves the result
  // where the pins hold it (the authors' placement). `automatic`: pin when the user pins
  // vertices (they end exactly at their targets), else centroid. Vertices no face uses stay put.
  enum class Anchor { automatic, pin, centroid, bottom };
  Anchor anchor = Anchor::automatic;
  int up_axis = 1;  // y, as glTF, OBJ and most DCC exports have it; STL's printers use z (2)
  // ADMM's constants. The authors' rho0 and eps_abs are absolute in the normalised frame, where a
  // vertex's share of the energy shrinks with its area: the finer the mesh, the looser their
  // tolerance in effect, until warm-started ADMM stops after one iteration everywhere and the
  // outer iteration crawls (and stops early). With admm_per_vertex_area both are multiplied by
  // each vertex's area instead, the same accuracy at every resolution; the defaults equal rho0
  // 1.5e-4 and eps_abs 3e-6 at a vertex of area 3e-4 (typical of the authors' meshes), and the
  // penalty stays within 10 times its start. (Measured on the shared meshes: 3.3 and 3.3e-2,
  // the authors' constants at that area, stop Anderson's runs up to 0.4% above the plain
  // iteration's energy; 0.33 and 6.7e-3 cost up to twice the time per iteration.)
  AdmmParameters admm = {.rho0 = 0.5, .eps_abs = 1e-2, .rho_growth = 10.0};
  bool admm_per_vertex_area = true;
  void validate() const;          // throws InputError for negative or non-finite values

  // DESIGN.md's iteration exactly, as the authors run it: no Anderson acceleration, no coarse
  // levels, their absolute ADMM constants.
  static StylizeOptions plain();
};

enum class StopReason { running, reldV, energy, time_budget, max_iterations };
const char* to_string(StopReason reason);

// One outer iteration. The energy is that of the positions the iteration started from, with the
// rotations its local step fitted to them.
struct IterationRecord {
  int iteration = 0;  // 1-based
  double energy = 0.0, arap = 0.0, l1 = 0.0;
  double reldV = 0.0;  // max |U - U_prev| / max |U - V| after the global step
  double energy_change = 0.0;  // |E - E_prev| / E_prev (NaN at the first iteration)
  double admm_mean = 0.0;
  int admm_max = 0, admm_capped = 0;
  double primal_mean = 0.0, primal_max = 0.0;  // last ADMM residuals r = |z - R n| per vertex
  double dual_mean = 0.0, dual_max = 0.0;      // and s = rho |z - z_prev|
  double local_ms = 0.0;     // rotations and right-hand side (on the backend)
  double transfer_ms = 0.0;  // the part of local_ms spent moving data to and from a device
  double global_ms = 0.0;    // the sparse solve
  // Anderson acceleration: the iterate of this record was extrapolated and kept (accelerated),
  // or extrapolated, found not to lower the energy and replaced by the plain one (rejected: the
  // record's local step ran twice).
  bool accelerated = false, rejected = false;
  int level = 0;  // 0: the input mesh; 1, 2, ...: the coarse levels of a coarse-to-fine solve
};

// One level of a coarse-to-fine solve, as far as it has run.
struct LevelSummary {
  int level = 0, vertices = 0, iterations = 0;
  double setup_s = 0.0;    // simplifying to this level and precomputing its solver
  double seconds = 0.0;    // its iterations, and carrying its result to the level above
  StopReason stop = StopReason::running;
};

// Makes the backend of the per-vertex half of each iteration; the CPU one by default.
using BackendFactory = std::function<std::unique_ptr<StepBackend>(const StepInput&)>;

struct EnergyTerms {
  double arap = 0.0, l1 = 0.0;
  double total() const { return arap + l1; }
};

// Owns the precomputation (geometry, the factorised Laplacian) and the ADMM warm-start state, so
// a caller can run it one iteration at a time and change lambda between iterations.
class Stylizer {
public:
  // V: #V by 3 rest positions in the input's frame; F: #F by 3 triangles. Throws InputError for
  // a mesh it cannot work on.
  Stylizer(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
           const BackendFactory& backend = make_cpu_backend);
  // Not movable: a factorisation being built on its own thread holds this object's address.
  Stylizer(Stylizer&&) = delete;
  Stylizer& operator=(Stylizer&&) = delete;

  // One local-global iteration; returns its record (also appended to history()).
  const IterationRecord& step();
  // Steps until converged() or the iteration limit.
  void run();

  // The input mesh's level met the reldV or the energy rule.
  bool converged() const { return stop_ == StopReason::reldV || stop_ == StopReason::energy; }
  // The input mesh's level has stopped (coarse levels, if any, stopped before it).
  bool finished() const {
    return !coarse_ && (stop_ != StopReason::running || level_iterations_ >= options_.max_iterations);
  }
  StopReason stop_reason() const {
    return stop_ == StopReason::running && level_iterations_ >= options_.max_iterations
               ? StopReason::max_iterations
               : stop_;
  }
  double elapsed_s() const { return coarse_ ? coarse_->elapsed_s() : elapsed_s_; }  // in step(), all levels
  // Iterations of all levels; history() holds their records, coarsest level first.
  int iterations() const { return static_cast<int>(history_.size()); }
  const std::vector<IterationRecord>& history() const { return history_; }
  // The levels of a coarse-to-fine solve, coarsest first, ending with the input mesh's; one
  // entry without it.
  std::vector<LevelSummary> levels() const;

  // Changes the cubeness for the following iterations; the warm start is kept.
  void set_lambda(double lambda);
  void set_lambda(const Eigen::VectorXd& per_vertex_lambda);

  // Local orientations: one rotation of the cube's axes per vertex (columns are the axes),
  // replacing options.cube.axes; an empty vector goes back to the global axes. Restarts the ADMM
  // warm start, whose split variable lives in the cube's frame. Throws InputError for a wrong
  // count or a matrix that is not a rotation.
  void set_vertex_axes(const std::vector<Eigen::Matrix3d>& axes);

  // Pins `vertices` at `targets` (#pins by 3, the input's frame) from the next iteration on.
  // Every connected component without a pin keeps its default one, vertices no face uses stay
  // where they are. A new set of pins refactors the Laplacian; set_pin_targets() only moves them.
  // Throws InputError for an index out of range, a repeated index or a non-finite target.
  void set_pins(const std::vector<int>& vertices, const Vertices& targets);
  void set_pin_targets(const Vertices& targets);

  // Current positions in the input's frame, placed as options.anchor says; vertices no face uses
  // are copied through bit for bit, and under the pin anchor pinned vertices sit exactly at their
  // targets.
  Vertices positions() const;
  // Current positions in the normalised frame.
  const Vertices& normalised_positions() const { return U_; }
  const Vertices& normalised_rest() const { return V_; }
  const Frame& frame() const { return frame_; }
  const Faces& faces() const { return F_; }
  // The weights in use: their scheme, how many of the mesh's own cotangent weights are negative,
  // intrinsic edge flips.
  struct WeightsInUse {
    WeightScheme scheme = WeightScheme::cotan;
    int negative = 0, flips = 0;
  };
  const WeightsInUse& weights() const { return weights_; }
  const std::vector<int>& pinned() const { return pinned_; }
  // The anchor in effect: options.anchor, with automatic resolved.
  StylizeOptions::Anchor anchor() const;
  std::vector<Eigen::Matrix3d> rotations() const { return backend_->rotations(); }
  std::string backend_name() const { return backend_->name(); }

  // Energy of the current positions with rotations refitted tightly, as `cubist energy` does
  // (evaluate_energy); the solver's state is not touched.
  EnergyTerms energy() const;

private:
  // A coarse level: V, F in the finer level's normalised frame.
  Stylizer(const Vertices& V, const Faces& F, const StylizeOptions& options,
           const BackendFactory& backend, int depth);
  void build_coarse_levels(const BackendFactory& backend);
  // The coarse level has stopped: its rotations, carried to this mesh, start this level.
  void take_coarse_solution();
  void pin_coarse_level();
  void check_pin_targets(const Vertices& targets) const;
  Vertices pin_targets(const std::vector<int>& pinned) const;
  // The problem changed (lambda, axes, pins): past steps no longer predict the next.
  void restart_acceleration();

  StylizeOptions options_;
  Vertices V_input_, V_, U_, b_;
  Eigen::RowVector3d rest_centroid_;  // area-weighted, normalised frame
  double rest_lowest_ = 0.0;          // along options.up_axis, normalised frame
  double lowest_along_up(const Vertices& U) const;
  Faces F_;
  Faces Fw_;  // the intrinsic triangles the weights are on; empty: F_
  const Faces& weight_faces() const { return Fw_.rows() > 0 ? Fw_ : F_; }
  WeightsInUse weights_;
  Frame frame_;
  Eigen::Array<bool, Eigen::Dynamic, 1> referenced_;
  Eigen::SparseMatrix<double> L_;
  FaceWeights C_;
  std::vector<int> user_pins_;
  Vertices user_targets_;  // input frame
  Eigen::VectorXd areas_;
  LocalStepData data_;
  RhsGather rhs_;
  // The factorised Laplacian, built when first needed: where coarse levels run first, on a
  // thread of its own while they iterate (a factorisation is one thread's work, and at a million
  // vertices takes longer than all the coarse levels together).
  std::vector<int> pinned_;  // the user's pins, then the default ones (pinned_vertices)
  std::unique_ptr<GlobalSolver> solver_;
  std::future<std::unique_ptr<GlobalSolver>> solver_build_;
  double solver_build_s_ = 0.0;
  GlobalSolver& solver();
  void start_solver_build();
  std::unique_ptr<StepBackend> backend_;
  std::optional<AndersonAcceleration> anderson_;
  Vertices anderson_x_;             // x_k while the global step writes G(x_k) into U_
  bool extrapolated_ = false;       // U_ came from Anderson, not yet checked against the energy
  double accepted_energy_ = 0.0;    // the energy of the last iterate kept
  std::vector<IterationRecord> history_;
  int depth_ = 0;             // this Stylizer's level: 0 for the input mesh
  int level_iterations_ = 0;  // of this level only
  double previous_energy_ = std::nan("");  // of this level's last iteration
  std::unique_ptr<Stylizer> coarse_;       // the next coarser level while it runs
  CoarseLevel coarse_link_;
  std::vector<LevelSummary> finished_levels_;  // coarser levels that have stopped
  double setup_s_ = 0.0, level_seconds_ = 0.0;
  StopReason stop_ = StopReason::running;
  double elapsed_s_ = 0.0;
};

struct StylizeResult {
  Vertices U;  // input frame
  std::vector<IterationRecord> history;
  bool converged = false;
  EnergyTerms energy;  // of U, normalised frame
};

// Runs a Stylizer to the end.
StylizeResult stylize(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
                      const BackendFactory& backend = make_cpu_backend);

}  // namespace cubist
