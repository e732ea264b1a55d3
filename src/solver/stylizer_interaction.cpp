// The interactive part of the StylizerEngine (Stylizer::set_interactive), after Manson and
// Schaefer's "Hierarchical deformation of locally rigid meshes" (2011): while a user drags, a
// large mesh is solved on a coarse proxy, which refactors and iterates in milliseconds, and shown
// through it: each fine vertex carried rigidly by the rotation and displacement of the coarse
// vertex whose cell it is in. Released, the fine level iterates on from that shape.
#include <algorithm>

#include "solver/stylizer_engine.h"
#include "util/timer.h"

namespace cubist {

namespace {
// A proxy of about a sixteenth of the vertices, within these bounds: small enough to iterate
// many times a second on two cores, large enough to keep the shape's parts apart.
constexpr int kProxyMinVertices = 2000, kProxyMaxVertices = 40000;
}  // namespace

void StylizerEngine::set_interactive(bool on) {
  if (on == interactive_) return;
  if (!on) {
    interactive_ = false;
    restart_acceleration();
    stop_ = StopReason::running;
    return;
  }
  // Below the threshold a fine iteration is quick enough; while coarse levels still run, they
  // are the proxy.
  if (coarse_ || V_.rows() < options_.interactive_proxy_vertices) return;
  restart_acceleration();  // U_ is the plain iterate from here on, which the proxy takes
  prepare_interactive();
  // The fine level's controls and shape onto the proxy (its input frame is this level's
  // normalised frame).
  const Eigen::VectorXd areas = this->areas();
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(V_.rows());
  for (Eigen::Index v = 0; v < V_.rows(); ++v)
    if (areas(v) > 0.0) lambda(v) = data_.style_weight(v) / areas(v);
  proxy_->set_lambda(restrict_values(proxy_link_, lambda, areas));
  proxy_vertex_axes();
  pin_level(*proxy_, proxy_link_, false);
  Vertices shape(static_cast<Eigen::Index>(proxy_link_.fine_vertex.size()), 3);
  for (size_t c = 0; c < proxy_link_.fine_vertex.size(); ++c)
    shape.row(static_cast<Eigen::Index>(c)) = U_.row(proxy_link_.fine_vertex[c]);
  proxy_->U_ = proxy_->frame_.to_normalised(shape);
  proxy_->restart_acceleration();
  start_solver_build();  // where new pins reset it, ready by the release
  interactive_ = true;
}

void StylizerEngine::prepare_interactive() {
  if (proxy_ || coarse_ || V_.rows() < options_.interactive_proxy_vertices) return;
  const int n = static_cast<int>(V_.rows());
  proxy_link_ = coarsen(V_, F_, std::clamp(n / 16, kProxyMinVertices, kProxyMaxVertices));
  StylizeOptions proxy_options = options_;
  proxy_options.coarse_levels = 0;
  proxy_options.anderson_history = 0;  // its problem changes at every event
  proxy_options.max_iterations = 1'000'000'000;
  proxy_ = std::unique_ptr<StylizerEngine>(
      new StylizerEngine(proxy_link_.mesh.V, proxy_link_.mesh.F, proxy_options, backend_factory_, depth_ + 1));
  pin_level(*proxy_, proxy_link_, false);
}

bool StylizerEngine::fine_factorisation_pending() const {
  return !solver_ && solver_build_.valid() &&
         solver_build_.wait_for(std::chrono::seconds(0)) != std::future_status::ready;
}

void StylizerEngine::proxy_vertex_axes() {
  std::vector<Eigen::Matrix3d> axes;
  if (!data_.vertex_axes.empty())
    for (int v : proxy_link_.fine_vertex) axes.push_back(data_.vertex_axes[v]);
  proxy_->set_vertex_axes(axes);
}

const IterationRecord& StylizerEngine::interactive_step() {
  const auto start = Clock::now();
  IterationRecord record = proxy_->step();
  record.iteration = static_cast<int>(history_.size()) + 1;
  record.level = depth_ + 1;
  // Each fine vertex moves rigidly with its cell's coarse vertex: rotated about it, carried by
  // its displacement. The proxy's frame differs from this one by a scale and a shift only.
  const std::vector<Eigen::Matrix3d> R = proxy_->rotations();
  const Frame& to_here = proxy_->frame_;
  const std::vector<int>& seed = proxy_link_.seed;
  const std::vector<int>& fine_vertex = proxy_link_.fine_vertex;
  const Vertices& Uc = proxy_->U_;
  const Eigen::Index n = V_.rows();
#pragma omp parallel for schedule(static)
  for (Eigen::Index v = 0; v < n; ++v) {
    const int c = seed[static_cast<size_t>(v)];
    if (c < 0) continue;
    const Eigen::RowVector3d centre = to_here.origin + to_here.scale * Uc.row(c);
    const Eigen::Vector3d arm = (V_.row(v) - V_.row(fine_vertex[static_cast<size_t>(c)])).transpose();
    U_.row(v) = centre + (R[static_cast<size_t>(c)] * arm).transpose();
  }
  // The handles exactly where they are held, as the fine solve will put them.
  const Vertices targets = pin_targets(pinned_);
  for (size_t k = 0; k < user_pins_.size(); ++k) U_.row(pinned_[k]) = targets.row(static_cast<Eigen::Index>(k));
  record.global_ms += milliseconds_since(start) - record.local_ms - record.global_ms;
  elapsed_s_ += seconds_since(start);
  history_.push_back(record);
  return history_.back();
}

// The user's pins on a coarser level: each at the coarse vertex nearest the pinned one, its
// target moved by the pin's displacement (coarse vertex c is fine vertex fine_vertex[c], at the
// same rest position in this level's normalised frame, the coarse level's input frame). Pins
// that share a coarse vertex keep the first. `targets_only`: the same pins as before, moved.
void StylizerEngine::pin_level(StylizerEngine& level, const CoarseLevel& link, bool targets_only) const {
  std::vector<int> vertices;
  Vertices targets(static_cast<Eigen::Index>(user_pins_.size()), 3);
  for (size_t k = 0; k < user_pins_.size(); ++k) {
    const int v = user_pins_[k], c = link.seed[v];
    if (c < 0 || std::find(vertices.begin(), vertices.end(), c) != vertices.end()) continue;
    const Eigen::RowVector3d target = frame_.to_normalised(user_targets_.row(k)).row(0);
    targets.row(static_cast<Eigen::Index>(vertices.size())) = V_.row(link.fine_vertex[c]) + (target - V_.row(v));
    vertices.push_back(c);
  }
  const Vertices held = targets.topRows(static_cast<Eigen::Index>(vertices.size()));
  if (targets_only && vertices == level.user_pins_)
    level.set_pin_targets(held);
  else
    level.set_pins(vertices, held);
}

}  // namespace cubist
