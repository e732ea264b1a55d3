#include "preview_solver.h"

#include <sys/resource.h>
#include <unistd.h>

#include <memory>
#include <optional>

#include "stylize_inputs.h"

namespace cubist::cli {

PreviewSolver::PreviewSolver(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
                             const BackendChoice& backend, const VertexControls& given,
                             const PreviewControls& controls, PreviewTimeline* timeline)
    : args_(args),
      mesh_(mesh),
      options_(options),
      backend_(backend),
      given_(given),
      timeline_(timeline),
      controls_(controls) {
  thread_ = std::thread([this] { run(); });
}
PreviewSolver::~PreviewSolver() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void PreviewSolver::send(PreviewCommand command) {
  {
    std::lock_guard lock(mutex_);
    commands_.push_back(command);
    ++commands_sent_;
  }
  wake_.notify_one();
}

long PreviewSolver::commands_sent() const {
  std::lock_guard lock(mutex_);
  return commands_sent_;
}

long PreviewSolver::set_controls(const PreviewControls& controls) {
  long number = 0;
  {
    std::lock_guard lock(mutex_);
    controls_ = controls;
    number = ++controls_sent_;
  }
  if (timeline_) timeline_->record("sent", number);
  wake_.notify_one();
  return number;
}

bool PreviewSolver::take_latest(Vertices& U, long* controls) {
  std::lock_guard lock(mutex_);
  if (!fresh_) return false;
  if (controls) *controls = latest_controls_;
  std::swap(U, latest_);  // the solver overwrites the slot next
  fresh_ = false;
  return true;
}

PreviewStatus PreviewSolver::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

void PreviewSolver::publish(Vertices U, int iteration, double reldV, long controls) {
  if (timeline_) timeline_->record("solved", controls, iteration);
  std::lock_guard lock(mutex_);
  latest_controls_ = controls;
  latest_ = std::move(U);
  fresh_ = true;
  status_.iteration = iteration;
  status_.reldV = reldV;
}

namespace {

// The solver thread's own state: the input prepared once, and the controls it runs with.
class Session {
public:
  Session(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
          const BackendChoice& backend, const VertexControls& given, const PreviewControls& controls)
      : args_(args.stylize),
        options_(options),
        backend_(backend),
        given_(given),
        prepared_(prepare_input(args.stylize, mesh)),
        controls_(controls),
        stylizer_(fresh_stylizer()) {}

  MeshStylizer& stylizer() { return *stylizer_; }
  bool paused = false;
  int steps = 0;  // single steps asked for while paused

  void apply(PreviewCommand command) {
    switch (command) {
      case PreviewCommand::toggle_pause:
        paused = !paused;
        break;
      case PreviewCommand::step:
        ++steps;
        break;
      case PreviewCommand::reset:
        stylizer_ = fresh_stylizer();
        break;
      case PreviewCommand::interaction_start:
      case PreviewCommand::interaction_end:
        stylizer_->set_interactive(command == PreviewCommand::interaction_start);
        break;
    }
  }

  // Only what changed, so that moving a handle moves the pins' targets without refactoring.
  void apply(const PreviewControls& controls) {
    if (controls.handles != controls_.handles)
      stylizer_->set_pins(controls.handles, controls.targets);
    else if (!(controls.targets == controls_.targets))
      stylizer_->set_pin_targets(controls.targets);
    if (!(controls.lambda == controls_.lambda)) stylizer_->set_lambda(controls.lambda);
    if (!(controls.turn == controls_.turn))
      stylizer_->set_vertex_axes(controls.vertex_controls(given_.axes, options_.style.axes).axes);
    controls_ = controls;
  }

private:
  std::unique_ptr<MeshStylizer> fresh_stylizer() const {
    return std::make_unique<MeshStylizer>(input_stylizer(args_, prepared_, options_,
                                                         controls_.vertex_controls(given_.axes, options_.style.axes),
                                                         backend_.factory));
  }

  const StylizeArgs& args_;
  const StylizeOptions& options_;
  const BackendChoice& backend_;
  const VertexControls& given_;
  const PreparedMesh prepared_;  // copied into each fresh solver
  PreviewControls controls_;     // what the solver runs with
  std::unique_ptr<MeshStylizer> stylizer_;
};

}  // namespace

void PreviewSolver::run() {
  // Below the window in the scheduler's eyes (Linux's nice is per thread, and the solver's
  // OpenMP team, made by this thread, inherits it): where the cores are short, as with a CPU
  // rasteriser drawing on them, the window keeps its frames and the solver takes what is left.
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  try {
    Session session(args_, mesh_, options_, backend_, given_, controls_);
    long controls_taken = 0, commands_taken = 0;
    bool proxy_prepared = false;
    for (;;) {
      std::deque<PreviewCommand> todo;
      std::optional<PreviewControls> controls;
      {
        std::unique_lock lock(mutex_);
        const Stylizer& s = session.stylizer().solver();
        status_.paused = session.paused;
        status_.finished = s.finished();
        // Idle at last: the interaction's proxy of a large mesh, before the first drag needs it.
        if (s.finished() && !proxy_prepared && commands_.empty() && controls_sent_ == controls_taken) {
          lock.unlock();
          session.stylizer().prepare_interactive();
          proxy_prepared = true;
          continue;
        }
        wake_.wait(lock, [&] {
          return quit_ || !commands_.empty() || controls_sent_ != controls_taken ||
                 (!s.finished() && (!session.paused || session.steps > 0));
        });
        if (quit_) return;
        todo.swap(commands_);
        commands_taken += static_cast<long>(todo.size());
        if (controls_sent_ != controls_taken) controls = controls_, controls_taken = controls_sent_;
      }
      // Commands first: a drag's start makes the proxy before the drag's first controls reach
      // it, its end leaves it before the last ones reach the mesh itself.
      for (PreviewCommand c : todo) session.apply(c);
      if (controls) session.apply(*controls);
      MeshStylizer& stylizer = session.stylizer();
      {
        // With the stopping state of the new controls, so that "converged" never speaks of old ones.
        std::lock_guard lock(mutex_);
        status_.controls = controls_taken;
        status_.commands = commands_taken;
        status_.finished = stylizer.finished();
      }
      if (!todo.empty() && stylizer.solver().iterations() == 0)  // a restart shows at once
        publish(stylizer.positions(), 0, 0.0, controls_taken);
      if (stylizer.finished() || (session.paused && session.steps == 0)) continue;
      if (session.paused) --session.steps;
      const double reldV = stylizer.step().reldV;
      publish(stylizer.positions(), stylizer.solver().iterations(), reldV, controls_taken);
      if (timeline_ && stylizer.finished()) timeline_->record("converged", controls_taken, stylizer.solver().iterations());
    }
  } catch (const std::exception& error) {
    std::lock_guard lock(mutex_);
    status_.error = error.what();
    status_.finished = true;
  }
}

}  // namespace cubist::cli
