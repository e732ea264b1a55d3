// The public Stylizer: the engine behind a pointer, so that the solver's internals stay out of
// the installed headers, and every call that computes on the caller's thread count.
#include "cubist/stylizer.h"

#include "solver/option_checks.h"
#include "solver/stylizer_engine.h"
#include "util/thread_scope.h"
#include "geometry/vertex_renumbering.h"

namespace cubist {

namespace {

// A mesh the engine will refuse keeps its numbering, so that the engine's message is about it.
VertexRenumbering solver_order(const Vertices& V, const Faces& F) {
  const bool indices_valid = F.size() == 0 || (F.minCoeff() >= 0 && F.maxCoeff() < V.rows());
  return indices_valid ? spatial_order(V) : VertexRenumbering();
}

}  // namespace

Stylizer::Stylizer(const Vertices& V, const Faces& F, const StylizeOptions& options,
                   const BackendFactory& backend)
    : order_(std::make_unique<VertexRenumbering>(solver_order(V, F))), threads_(options.threads) {
  ThreadScope scope(threads_);
  engine_ = std::make_unique<StylizerEngine>(order_->to_internal(V), order_->faces_to_internal(F), options,
                                             backend ? backend : BackendFactory(make_cpu_backend));
}

Stylizer::Stylizer(Stylizer&&) noexcept = default;
Stylizer& Stylizer::operator=(Stylizer&&) noexcept = default;
Stylizer::~Stylizer() = default;

const IterationRecord& Stylizer::step() {
  ThreadScope scope(threads_);
  return engine_->step();
}

void Stylizer::run() {
  ThreadScope scope(threads_);
  engine_->run();
}

void Stylizer::release_factorisation() { engine_->release_factorisation(); }

bool Stylizer::converged() const { return engine_->converged(); }
bool Stylizer::finished() const { return engine_->finished(); }
StopReason Stylizer::stop_reason() const { return engine_->stop_reason(); }
double Stylizer::elapsed_s() const { return engine_->elapsed_s(); }
int Stylizer::iterations() const { return engine_->iterations(); }
const std::vector<IterationRecord>& Stylizer::history() const { return engine_->history(); }
std::vector<LevelSummary> Stylizer::levels() const { return engine_->levels(); }

void Stylizer::set_lambda(double lambda) { engine_->set_lambda(lambda); }
void Stylizer::set_interactive(bool on) {
  ThreadScope scope(threads_);
  engine_->set_interactive(on);
}
void Stylizer::prepare_interactive() {
  ThreadScope scope(threads_);
  engine_->prepare_interactive();
}
void Stylizer::set_lambda(const Eigen::VectorXd& per_vertex_lambda) {
  const bool one_per_vertex = per_vertex_lambda.size() == engine_->normalised_rest().rows();
  engine_->set_lambda(one_per_vertex ? order_->to_internal(per_vertex_lambda) : per_vertex_lambda);
}

void Stylizer::set_vertex_axes(const std::vector<Eigen::Matrix3d>& axes) {
  ThreadScope scope(threads_);
  check_vertex_axes(axes, static_cast<int>(engine_->normalised_rest().rows()));
  engine_->set_vertex_axes(order_->to_internal(axes));
}

void Stylizer::set_pins(const std::vector<int>& vertices, const Vertices& targets) {
  ThreadScope scope(threads_);
  check_pin_indices(vertices, static_cast<int>(engine_->normalised_rest().rows()));
  std::vector<int> internal(vertices.size());
  for (size_t k = 0; k < vertices.size(); ++k) internal[k] = order_->internal(vertices[k]);
  engine_->set_pins(internal, targets);
}
void Stylizer::set_pin_targets(const Vertices& targets) { engine_->set_pin_targets(targets); }

Vertices Stylizer::positions() const { return order_->to_input(engine_->positions()); }
Vertices Stylizer::normalised_positions() const { return order_->to_input(engine_->normalised_positions()); }
Vertices Stylizer::normalised_rest() const { return order_->to_input(engine_->normalised_rest()); }
const Frame& Stylizer::frame() const { return engine_->frame(); }
Faces Stylizer::faces() const { return order_->faces_to_input(engine_->faces()); }
const WeightsInUse& Stylizer::weights() const { return engine_->weights(); }
std::vector<int> Stylizer::pinned() const {
  std::vector<int> pinned = engine_->pinned();
  for (int& v : pinned) v = order_->input(v);
  return pinned;
}
StylizeOptions::Anchor Stylizer::anchor() const { return engine_->anchor(); }
std::vector<Eigen::Matrix3d> Stylizer::rotations() const { return order_->to_input(engine_->rotations()); }
std::string Stylizer::backend_name() const { return engine_->backend_name(); }

EnergyTerms Stylizer::energy() const {
  ThreadScope scope(threads_);
  return engine_->energy();
}

StylizeOptions StylizeOptions::plain() {
  StylizeOptions options;
  options.anderson_history = 0;
  options.coarse_levels = 0;
  options.admm = AdmmParameters{};
  options.admm_per_vertex_area = false;
  options.weights = Weights::cotan;
  options.anchor = Anchor::pin;
  return options;
}

StylizeResult stylize(const Vertices& V, const Faces& F, const StylizeOptions& options,
                      const BackendFactory& backend) {
  Stylizer stylizer(V, F, options, backend);
  stylizer.run();
  return {stylizer.positions(), stylizer.history(), stylizer.converged(), stylizer.energy()};
}

}  // namespace cubist
