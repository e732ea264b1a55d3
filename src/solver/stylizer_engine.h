// The solver behind cubist::Stylizer (cubist/stylizer.h, whose comments say what each call
// does): the precomputation, the warm start, the coarse levels, Anderson acceleration.
#pragma once

#include <cmath>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "solver/admm.h"
#include "solver/anderson.h"
#include "geometry/coarsen.h"
#include "cubist/backend.h"
#include "cubist/mesh.h"
#include "cubist/options.h"
#include "solver/global_step.h"
#include "geometry/edge_weights.h"
#include "solver/local_step.h"
#include "solver/step_backend.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

// The public calls' implementation: each is documented where Stylizer declares it. The engine
// of the input mesh owns the engine of its next coarser level, and so on down.
class StylizerEngine {
public:
  StylizerEngine(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
                 const BackendFactory& backend = make_cpu_backend);
  // Not movable: a factorisation being built on its own thread holds this object's address
  // (the public Stylizer, a pointer to it, moves).
  StylizerEngine(StylizerEngine&&) = delete;
  StylizerEngine& operator=(StylizerEngine&&) = delete;

  const IterationRecord& step();
  void run();
  void release_factorisation();

  bool converged() const { return stop_ == StopReason::reldV || stop_ == StopReason::energy; }
  bool finished() const {
    if (interactive_) return proxy_->finished();
    return !coarse_ && (stop_ != StopReason::running || level_iterations_ >= options_.max_iterations);
  }
  StopReason stop_reason() const {
    return stop_ == StopReason::running && level_iterations_ >= options_.max_iterations
               ? StopReason::max_iterations
               : stop_;
  }
  double elapsed_s() const { return coarse_ ? coarse_->elapsed_s() : elapsed_s_; }
  int iterations() const { return static_cast<int>(history_.size()); }
  const std::vector<IterationRecord>& history() const { return history_; }
  std::vector<LevelSummary> levels() const;

  void set_lambda(double lambda);
  void set_lambda(const Eigen::VectorXd& per_vertex_lambda);
  // The axes (count, rotations) and the pins' indices come checked: the Stylizer checks them in
  // its caller's numbering before it renames them, and the coarse levels get theirs from these.
  void set_vertex_axes(const std::vector<Eigen::Matrix3d>& axes);
  void set_pins(const std::vector<int>& vertices, const Vertices& targets);
  void set_pin_targets(const Vertices& targets);
  void set_interactive(bool on);
  void prepare_interactive();  // the proxy made now, not at the first set_interactive(true)
  bool interactive() const { return interactive_; }

  Vertices positions() const;
  const Vertices& normalised_positions() const { return U_; }
  const Vertices& normalised_rest() const { return V_; }
  const Frame& frame() const { return frame_; }
  const Faces& faces() const { return F_; }
  const WeightsInUse& weights() const { return weights_; }
  const std::vector<int>& pinned() const { return pinned_; }
  StylizeOptions::Anchor anchor() const;
  std::vector<Eigen::Matrix3d> rotations() const { return backend_->rotations(); }
  std::string backend_name() const { return backend_->name(); }
  EnergyTerms energy() const;

private:
  // A coarse level: V, F in the finer level's normalised frame.
  StylizerEngine(const Vertices& V, const Faces& F, const StylizeOptions& options,
                 const BackendFactory& backend, int depth);
  void build_coarse_levels(const BackendFactory& backend);
  // The coarse level has stopped: its rotations, carried to this mesh, start this level.
  void take_coarse_solution();
  void pin_coarse_level() { pin_level(*coarse_, coarse_link_, false); }
  void pin_level(StylizerEngine& level, const CoarseLevel& link, bool targets_only) const;
  // While interactive (stylizer_interaction.cpp): a step of the proxy, shown on this mesh.
  const IterationRecord& interactive_step();
  void proxy_vertex_axes();
  // Released while the mesh's own factorisation (new pins) is still being built: the proxy goes
  // on showing the shape until it is there.
  bool fine_factorisation_pending() const;
  void check_pin_targets(const Vertices& targets) const;
  Vertices pin_targets(const std::vector<int>& pinned) const;
  // The problem changed (lambda, axes, pins): past steps no longer predict the next.
  void restart_acceleration();

  StylizeOptions options_;
  Vertices U_;
  Vertices b_;  // the right-hand side without Anderson; with it, that is in Anderson's history
  // The input positions of the vertices no face uses, written back as they came (not a copy of
  // every position: at a million vertices that is 24 MB).
  std::vector<std::pair<int, Eigen::RowVector3d>> unreferenced_input_;
  Eigen::RowVector3d rest_centroid_;  // area-weighted, normalised frame
  double rest_lowest_ = 0.0;          // along options.up_axis, normalised frame
  // The connected pieces, each placed on its own (StylizeOptions::Anchor), and their rest
  // centroids and lowest points in the normalised frame.
  Pieces pieces_;
  Vertices rest_piece_centroids_;
  Eigen::VectorXd rest_piece_lowest_;
  Eigen::VectorXd lowest_per_piece(const Vertices& U) const;
  double lowest_along_up(const Vertices& U) const;
  Faces F_;
  Faces Fw_;  // the intrinsic triangles the weights are on; empty: F_
  const Faces& weight_faces() const { return Fw_.rows() > 0 ? Fw_ : F_; }
  WeightsInUse weights_;
  Frame frame_;
  Eigen::Array<bool, Eigen::Dynamic, 1> referenced_;
  Eigen::SparseMatrix<double> L_;  // until the first solver build takes it
  // The face weights, held through the set-up only: a change of pins makes them again from the
  // rest mesh (the same bits), so that they are not resident through the iterations (48 MB at a
  // million vertices). face_weights() gives C_ while it is held, else fills `made`.
  FaceWeights C_;
  Weights weights_requested_ = Weights::automatic;
  const FaceWeights& face_weights(FaceWeights& made) const;
  std::vector<int> user_pins_;
  Vertices user_targets_;  // input frame
  // The vertices' barycentric areas, made again where a change of lambda needs them rather than
  // kept (8 MB at a million vertices): the same bits each time.
  Eigen::VectorXd areas() const { return barycentric_areas(V_, F_); }
  LocalStepData data_;
  // The rest positions in the normalised frame, held once: by the local step's edge sets, which
  // read them (a copy of its own was 24 MB at a million vertices).
  const Vertices& V_ = data_.edges.rest;
  RhsGather rhs_;
  // The factorised Laplacian, built when first needed: where coarse levels run first, on a
  // thread of its own while they iterate (a factorisation is one thread's work, and at a million
  // vertices takes longer than all the coarse levels together).
  std::vector<int> pinned_;  // the user's pins, then the default ones (pinned_vertices)
  std::unique_ptr<GlobalSolver> solver_;
  std::shared_future<VertexOrder> vertex_order_;  // above nested_dissection_threshold vertices
  std::future<std::unique_ptr<GlobalSolver>> solver_build_;
  double solver_build_s_ = 0.0;
  GlobalSolver& solver();
  void start_solver_build();
  void drop_solver();
  std::unique_ptr<StepBackend> backend_;
  std::optional<AndersonAcceleration> anderson_;
  bool extrapolated_ = false;     // U_ came from Anderson, not yet checked against the energy
  double accepted_energy_ = 0.0;  // the energy of the last iterate kept
  std::vector<IterationRecord> history_;
  int depth_ = 0;                           // this StylizerEngine's level: 0 for the input mesh
  int level_iterations_ = 0;                // of this level only
  double previous_energy_ = std::nan("");   // of this level's last iteration
  std::unique_ptr<StylizerEngine> coarse_;  // the next coarser level while it runs
  // The coarse proxy of interaction, kept from one drag to the next, and what makes backends.
  std::unique_ptr<StylizerEngine> proxy_;
  CoarseLevel proxy_link_;
  bool interactive_ = false;
  BackendFactory backend_factory_;
  CoarseLevel coarse_link_;
  std::vector<LevelSummary> finished_levels_;  // coarser levels that have stopped
  double setup_s_ = 0.0, level_seconds_ = 0.0;
  StopReason stop_ = StopReason::running;
  double elapsed_s_ = 0.0;
};

}  // namespace cubist
