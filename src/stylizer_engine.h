// The solver behind cubist::Stylizer (cubist/stylizer.h, whose comments say what each call
// does): the precomputation, the warm start, the coarse levels, Anderson acceleration.
#pragma once

#include <cmath>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "admm.h"
#include "anderson.h"
#include "coarsen.h"
#include "cubist/backend.h"
#include "cubist/mesh.h"
#include "cubist/options.h"
#include "global_step.h"
#include "intrinsic_delaunay.h"
#include "local_step.h"
#include "step_backend.h"

namespace cubist {

// Owns the precomputation (geometry, the factorised Laplacian) and the ADMM warm-start state, so
// a caller can run it one iteration at a time and change lambda between iterations.
class StylizerEngine {
public:
  // V: #V by 3 rest positions in the input's frame; F: #F by 3 triangles. Throws InputError for
  // a mesh it cannot work on.
  StylizerEngine(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
           const BackendFactory& backend = make_cpu_backend);
  // Not movable: a factorisation being built on its own thread holds this object's address.
  StylizerEngine(StylizerEngine&&) = delete;
  StylizerEngine& operator=(StylizerEngine&&) = delete;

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
  StylizerEngine(const Vertices& V, const Faces& F, const StylizeOptions& options,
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
  int depth_ = 0;             // this StylizerEngine's level: 0 for the input mesh
  int level_iterations_ = 0;  // of this level only
  double previous_energy_ = std::nan("");  // of this level's last iteration
  std::unique_ptr<StylizerEngine> coarse_;       // the next coarser level while it runs
  CoarseLevel coarse_link_;
  std::vector<LevelSummary> finished_levels_;  // coarser levels that have stopped
  double setup_s_ = 0.0, level_seconds_ = 0.0;
  StopReason stop_ = StopReason::running;
  double elapsed_s_ = 0.0;
};

}  // namespace cubist
