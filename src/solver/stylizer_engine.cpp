#include "solver/stylizer_engine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include <omp.h>

#include "geometry/cotmatrix.h"
#include "cubist/error.h"
#include "util/free_memory.h"
#include "geometry/edge_weights.h"
#include "solver/option_checks.h"
#include "solver/solver_energy.h"
#include "util/timer.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

namespace {
void validate_mesh(const Vertices& V, const Faces& F) {
  if (F.rows() == 0) throw InputError("the mesh has no faces");
  if (!V.allFinite()) throw InputError("the mesh has non-finite vertex coordinates");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw InputError("a face index is out of range");
}
}  // namespace

StylizerEngine::StylizerEngine(const Vertices& V, const Faces& F, const StylizeOptions& options,
                               const BackendFactory& backend)
    : StylizerEngine(V, F, options, backend, 0) {}

StylizerEngine::StylizerEngine(const Vertices& V, const Faces& F, const StylizeOptions& options,
                               const BackendFactory& backend, int depth)
    : options_(options), F_(F), depth_(depth), backend_factory_(backend) {
  const auto setup_start = Clock::now();
  options_.validate();
  validate_mesh(V, F);
  frame_ = normalising_frame(V, F);
  referenced_ = referenced_vertices(static_cast<int>(V.rows()), F);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!referenced_(i)) unreferenced_input_.emplace_back(static_cast<int>(i), V.row(i));
  data_.edges.rest = frame_.to_normalised(V);  // V_
  // Without one triangle of area there is no normal, no weight and no energy: nothing to solve
  // (the run said "cubeness 0 -> 0" and wrote the mesh unchanged).
  bool any_area = false;
  for (Eigen::Index f = 0; f < F_.rows() && !any_area; ++f)
    any_area = !is_degenerate_triangle(V_.row(F_(f, 0)), V_.row(F_(f, 1)), V_.row(F_(f, 2)));
  if (!any_area) throw InputError("every face is degenerate (no triangle has an area): nothing to stylize");
  rest_centroid_ = area_weighted_centroid(V_, F_);
  rest_lowest_ = lowest_along_up(V_);
  pieces_ = connected_pieces(static_cast<int>(V_.rows()), F_);
  rest_piece_centroids_ = piece_centroids(V_, F_, pieces_);
  rest_piece_lowest_ = lowest_per_piece(V_);
  U_ = V_;

  // A simplified mesh is full of obtuse triangles, whose negative cotangent weights would leave
  // the coarse energy unbounded below: coarse levels always use non-negative weights.
  const Weights requested =
      depth_ > 0 && options_.weights == Weights::cotan ? Weights::clamped : options_.weights;
  weights_requested_ = requested;
  EdgeWeights weights = edge_weights(V_, F_, requested);
  weights_ = {weights.scheme, weights.negative, weights.flips};
  C_ = std::move(weights.C);
  if (weights.scheme == WeightScheme::intrinsic) Fw_ = std::move(weights.F);
  const Faces& Fw = weight_faces();
  L_ = cotangent_laplacian(static_cast<int>(V_.rows()), Fw, C_);
  // The ordering needs neither the pins nor the rest of the set-up, so it runs beside them on
  // the core the set-up leaves idle; the factorisation, which needs the pins, comes later.
  if (V_.rows() > GlobalSolver::nested_dissection_threshold)
    vertex_order_ = std::async(std::launch::async, vertex_order_task(L_)).share();
  // The edge sets and the right-hand side on the weights' triangles (the right-hand side's
  // rings serve the edge sets too); normals and areas, which belong to the surface, on the
  // mesh's own.
  rhs_ = rhs_gather(V_, Fw, C_);
  data_.edges = spokes_and_rims(std::move(data_.edges.rest), Fw, L_, rhs_.rings);  // V_ moves in and back
  data_.normals = area_weighted_vertex_normals(V_, F_);
  const Eigen::VectorXd areas = this->areas();
  data_.style_weight = options_.lambda * areas;
  data_.style = options_.style;
  if (options_.admm_per_vertex_area) {
    // A vertex of no area (degenerate faces) would get a tolerance it could never meet.
    const double mean_area = areas.sum() / static_cast<double>(referenced_.count());
    data_.admm_scale = areas.cwiseMax(1e-3 * mean_area);
  }
  set_pins({}, Vertices(0, 3));
  C_.resize(0, 3);  // the first factorisation builds on L_
  backend_ = backend(StepInput{data_, rhs_, options_.admm});
  history_.reserve(std::min(options_.max_iterations, 10000));  // the cap may be huge
  setup_s_ = seconds_since(setup_start);
  build_coarse_levels(backend);
}

void StylizerEngine::set_lambda(double lambda) {
  require_finite_nonnegative(lambda, "lambda");
  options_.lambda = lambda;
  data_.style_weight = lambda * areas();
  if (backend_) backend_->style_weight_changed();
  if (coarse_) coarse_->set_lambda(lambda);
  if (proxy_) proxy_->set_lambda(lambda);
  restart_acceleration();
  stop_ = StopReason::running;
}

void StylizerEngine::set_lambda(const Eigen::VectorXd& per_vertex_lambda) {
  if (per_vertex_lambda.size() != V_.rows())
    throw InputError("per-vertex lambda has " + std::to_string(per_vertex_lambda.size()) + " values for " +
                     std::to_string(V_.rows()) + " vertices");
  for (Eigen::Index i = 0; i < per_vertex_lambda.size(); ++i)
    require_finite_nonnegative(per_vertex_lambda(i), "lambda");
  const Eigen::VectorXd areas = this->areas();
  data_.style_weight = per_vertex_lambda.cwiseProduct(areas);
  backend_->style_weight_changed();
  if (coarse_) coarse_->set_lambda(restrict_values(coarse_link_, per_vertex_lambda, areas));
  if (proxy_) proxy_->set_lambda(restrict_values(proxy_link_, per_vertex_lambda, areas));
  restart_acceleration();
  stop_ = StopReason::running;
}

void StylizerEngine::start_solver_build() {
  if (solver_ || solver_build_.valid()) return;
  // The set-up's Laplacian goes to the first build and is freed with it (at 643k vertices it is
  // some 50 MB); a rebuild, when the pins change, makes it again from the weights.
  auto L = std::make_shared<Eigen::SparseMatrix<double>>();
  L->swap(L_);  // Eigen 3.4's SparseMatrix copies on a move
  solver_build_ = std::async(
      std::launch::async, [this, targets = pin_targets(pinned_), L, order = vertex_order_]() mutable {
        if (options_.threads > 0) omp_set_num_threads(options_.threads);  // a new thread has its own
        const auto start = Clock::now();
        if (L->rows() == 0 && V_.rows() > 0) {
          FaceWeights made;
          *L = cotangent_laplacian(static_cast<int>(V_.rows()), weight_faces(), face_weights(made));
        }
        auto solver = std::make_unique<GlobalSolver>(std::move(*L), pinned_, targets,
                                                     order.valid() ? order.get() : VertexOrder());
        return_free_memory();  // the factorisation's temporaries, while a coarse level still runs
        solver_build_s_ = seconds_since(start);
        return solver;
      });
}

GlobalSolver& StylizerEngine::solver() {
  if (!solver_) {
    start_solver_build();
    solver_ = solver_build_.get();
    solver_->set_targets(pin_targets(pinned_));  // targets may have moved meanwhile
    // A backend on the host's cores (lavapipe) keeps them; else the solve takes what the caller's
    // scope gives (options.threads, or all cores).
    solver_->set_threads(backend_->shares_host_cores() ? 1 : omp_get_max_threads());
  }
  return *solver_;
}

const IterationRecord& StylizerEngine::step() {
  if (interactive_ || (proxy_ && !proxy_->finished() && fine_factorisation_pending())) return interactive_step();
  if (coarse_) {
    start_solver_build();
    history_.push_back(coarse_->step());
    if (coarse_->finished()) take_coarse_solution();
    return history_.back();
  }
  // Made with the level's first step, once its coarse levels are gone: it holds 2m + 2 copies of
  // the positions.
  if (!anderson_ && options_.anderson_history > 0) anderson_.emplace(options_.anderson_history, U_.size());
  IterationRecord record;
  record.iteration = ++level_iterations_;
  record.level = depth_;

  const auto step_start = Clock::now();
  auto start = step_start;
  // The factorisation (ordering included) needs only the pins, so the first one is built beside
  // the first local step rather than after it: on a mesh of a few thousand vertices each takes
  // a few milliseconds.
  if (!solver_) start_solver_build();
  if (!options_.warm_start) backend_->reset_warm_start();
  // With Anderson the right-hand side is written where G(x_k) goes, the history's free column,
  // and solved there: no array of its own (24 MB at a million vertices).
  if (!anderson_ && b_.rows() != U_.rows()) b_.resize(U_.rows(), 3);
  Eigen::Map<Vertices> b(anderson_ ? anderson_->plain_target() : b_.data(), U_.rows(), 3);
  LocalStepSums local = backend_->run(U_, b);
  if (extrapolated_ && !(local.arap + local.style_term < accepted_energy_)) {
    // Peng et al.'s safeguard: the accelerated iterate did not lower the energy, so the plain
    // step G(x_k) is taken instead, whose energy is no higher than x_k's. The history stays:
    // (G(x_k), G(G(x_k))) is as good a secant pair as any, and starting it again after every
    // refusal would leave the tail of a run alternating refused and plain steps.
    U_ = Eigen::Map<const Vertices>(anderson_->last_plain(), U_.rows(), 3);
    const double first_transfer_ms = local.transfer_ms;
    local = backend_->run(U_, b);
    local.transfer_ms += first_transfer_ms;
    record.rejected = true;
  }
  record.accelerated = extrapolated_ && !record.rejected;
  extrapolated_ = false;
  record.local_ms = milliseconds_since(start);
  static_cast<LocalStepSums&>(record) = local;
  record.energy = local.arap + local.style_term;
  accepted_energy_ = record.energy;
  record.energy_change = std::abs(record.energy - previous_energy_) / std::abs(previous_energy_);
  previous_energy_ = record.energy;

  start = Clock::now();
  // With Anderson, G(x_k) goes into its history and x_k stays in U_ for it.
  const GlobalSolver::Movement moved = anderson_ ? solver().solve(b, U_, b, V_) : solver().solve(b, U_, V_);
  record.global_ms = milliseconds_since(start);

  // Nothing has moved from rest beyond rounding (lambda 0, say): the rest shape is the answer.
  // The frame is normalised, so the threshold is absolute. With Anderson acceleration this is
  // still the plain step's movement, |G(x_k) - x_k|, so the rule means what it means without.
  record.reldV = moved.displacement > 1e-12 ? moved.change / moved.displacement : 0.0;
  if (!std::isfinite(record.reldV) || !std::isfinite(record.energy))
    throw InternalError("the solve produced non-finite values at iteration " +
                        std::to_string(record.iteration));
  elapsed_s_ += seconds_since(step_start);
  if (record.reldV < options_.tolerance)
    stop_ = StopReason::reldV;
  else if (options_.energy_tolerance > 0.0 && record.energy_change < options_.energy_tolerance)
    stop_ = StopReason::energy;
  else if (options_.time_budget_s > 0.0 && elapsed_s_ >= options_.time_budget_s)
    stop_ = StopReason::time_budget;
  else if (record.iteration >= options_.max_iterations)
    stop_ = StopReason::max_iterations;
  // A run that stops ends on the plain step G(x_k); one that goes on takes the extrapolation.
  if (anderson_ && stop_ == StopReason::running) {
    start = Clock::now();
    anderson_->extrapolate(U_.data());  // x_k in, x_k+1 out
    extrapolated_ = anderson_->columns() > 0;
    const double ms = milliseconds_since(start);
    record.global_ms += ms;
    elapsed_s_ += ms / 1e3;
  }
  // A level that stops lets Anderson's history go (2m + 2 copies of the positions: at 643k
  // vertices 123 MB, resident while the result is written and measured), once G(x_k) is taken
  // from it. Should the caller step on, the first step makes it again, empty, as after any
  // change of lambda, axes or pins.
  if (stop_ != StopReason::running && anderson_) {
    U_ = Eigen::Map<const Vertices>(anderson_->plain_target(), U_.rows(), 3);
    anderson_.reset();
  }
  level_seconds_ += (record.local_ms + record.global_ms) / 1e3;
  history_.push_back(record);
  return history_.back();
}

const FaceWeights& StylizerEngine::face_weights(FaceWeights& made) const {
  if (C_.rows() > 0) return C_;
  made = edge_weights(V_, F_, weights_requested_).C;
  return made;
}

void StylizerEngine::restart_acceleration() {
  if (!anderson_) return;
  if (extrapolated_) U_ = Eigen::Map<const Vertices>(anderson_->last_plain(), U_.rows(), 3);
  extrapolated_ = false;
  anderson_->reset();
}

void StylizerEngine::run() {
  while (!finished()) step();
}

// The factorisation, built or being built, let go; solver() builds it again, from the weights
// (the set-up's Laplacian went to the first build).
void StylizerEngine::drop_solver() {
  if (solver_build_.valid()) solver_build_.wait();  // it reads pinned_
  solver_build_ = {};
  solver_.reset();
}

void StylizerEngine::release_factorisation() {
  drop_solver();
  if (coarse_) coarse_->release_factorisation();
  if (proxy_) proxy_->release_factorisation();
  return_free_memory();
}

void StylizerEngine::set_vertex_axes(const std::vector<Eigen::Matrix3d>& axes) {
  data_.vertex_axes = axes;
  backend_->vertex_axes_changed();
  if (coarse_) {
    std::vector<Eigen::Matrix3d> coarse;
    for (int v : coarse_link_.fine_vertex)
      if (!axes.empty()) coarse.push_back(axes[v]);
    coarse_->set_vertex_axes(coarse);
  }
  if (proxy_) proxy_vertex_axes();
  restart_acceleration();
  stop_ = StopReason::running;
}

void StylizerEngine::set_pins(const std::vector<int>& vertices, const Vertices& targets) {
  const int n = static_cast<int>(V_.rows());
  if (targets.rows() != static_cast<Eigen::Index>(vertices.size()))
    throw InputError("one target per pinned vertex");
  check_pin_targets(targets);
  user_pins_ = vertices;
  user_targets_ = targets;
  drop_solver();
  FaceWeights made;
  pinned_ = pinned_vertices(n, weight_faces(), face_weights(made), user_pins_);
  if (coarse_) pin_coarse_level();
  if (proxy_) pin_level(*proxy_, proxy_link_, false);
  // Where there is a proxy, the factorisation is rebuilt beside it while it shows the shape.
  if (proxy_) start_solver_build();
  restart_acceleration();
  stop_ = StopReason::running;
}

void StylizerEngine::set_pin_targets(const Vertices& targets) {
  if (targets.rows() != static_cast<Eigen::Index>(user_pins_.size()))
    throw InputError("set_pin_targets: " + std::to_string(targets.rows()) + " targets for " +
                     std::to_string(user_pins_.size()) + " pins");
  check_pin_targets(targets);
  user_targets_ = targets;
  if (solver_) solver_->set_targets(pin_targets(pinned_));  // else solver() does, once built
  if (coarse_) pin_coarse_level();
  if (proxy_) pin_level(*proxy_, proxy_link_, true);
  restart_acceleration();
  stop_ = StopReason::running;
}

// Finite and within a million mesh sizes of the mesh: farther, the solve's sums overflow or
// lose every digit of the shape.
void StylizerEngine::check_pin_targets(const Vertices& targets) const {
  if (!targets.allFinite()) throw InputError("a pin target is not finite");
  if (targets.rows() > 0 && !(frame_.to_normalised(targets).cwiseAbs().maxCoeff() <= 1e6))
    throw InputError("a pin target lies more than a million times the mesh's size away from it");
}

// Where each of `pinned` (the user's pins first, then the default ones) is held, normalised frame.
Vertices StylizerEngine::pin_targets(const std::vector<int>& pinned) const {
  Vertices targets(pinned.size(), 3);
  for (size_t k = 0; k < pinned.size(); ++k)
    targets.row(k) = k < user_pins_.size()
                         ? Eigen::RowVector3d(frame_.to_normalised(user_targets_.row(k)).row(0))
                         : Eigen::RowVector3d(V_.row(pinned[k]));
  return targets;
}

StylizeOptions::Anchor StylizerEngine::anchor() const {
  if (options_.anchor != StylizeOptions::Anchor::automatic) return options_.anchor;
  return StylizeOptions::Anchor::centroid;
}

double StylizerEngine::lowest_along_up(const Vertices& U) const {
  double lowest = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < U.rows(); ++i)
    if (referenced_(i)) lowest = std::min(lowest, U(i, options_.up_axis));
  return lowest;
}

Eigen::VectorXd StylizerEngine::lowest_per_piece(const Vertices& U) const {
  Eigen::VectorXd lowest = Eigen::VectorXd::Constant(pieces_.count, std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < U.rows(); ++i)
    if (const int p = pieces_.of_vertex[i]; p >= 0) lowest(p) = std::min(lowest(p), U(i, options_.up_axis));
  return lowest;
}

Vertices StylizerEngine::positions() const {
  const StylizeOptions::Anchor a = anchor();
  Vertices U;
  // Moved in the normalised frame, where sums cannot overflow whatever the input's size.
  if (a == StylizeOptions::Anchor::pin) {
    U = frame_.to_input(U_);
  } else if (a == StylizeOptions::Anchor::whole) {
    U = frame_.to_input(U_.rowwise() + (rest_centroid_ - area_weighted_centroid(U_, F_)));
  } else {
    Vertices shift = rest_piece_centroids_ - piece_centroids(U_, F_, pieces_);
    if (a == StylizeOptions::Anchor::bottom) shift.col(options_.up_axis) = rest_piece_lowest_ - lowest_per_piece(U_);
    for (const int pinned : user_pins_)  // a piece with a user pin stays where its pins hold it
      if (const int p = pieces_.of_vertex[pinned]; p >= 0) shift.row(p).setZero();
    Vertices moved = U_;
    for (Eigen::Index i = 0; i < moved.rows(); ++i)
      if (const int p = pieces_.of_vertex[i]; p >= 0) moved.row(i) += shift.row(p);
    U = frame_.to_input(moved);
  }
  for (const auto& [i, position] : unreferenced_input_) U.row(i) = position;
  if (a != StylizeOptions::Anchor::whole)  // every piece with user pins is held by them
    for (size_t k = 0; k < user_pins_.size(); ++k) U.row(user_pins_[k]) = user_targets_.row(k);
  return U;
}

EnergyTerms StylizerEngine::energy() const {
  // Started from this solver's ADMM state once it has run: at a million vertices that is a
  // few seconds less than refitting from the pure-ARAP rotations, for the same optimum.
  if (history_.empty() || coarse_) {
    const EnergyEvaluation e = evaluate_energy(data_, V_, F_, U_, evaluation_admm());
    return {e.arap, e.style_term};
  }
  // Not `held ? *held : warm_start()`, whose result is a copy either way.
  const std::vector<AdmmState>* held = backend_->host_warm_start();
  const EnergyEvaluation e =
      held ? evaluate_energy(data_, V_, F_, U_, evaluation_admm(), *held)
           : evaluate_energy(data_, V_, F_, U_, evaluation_admm(), backend_->warm_start());
  return {e.arap, e.style_term};
}

}  // namespace cubist
