#include "preview_solver.h"

#include <memory>
#include <numbers>

#include <Eigen/Geometry>

#include "stylize_inputs.h"

namespace cubist::cli {

PreviewSolver::PreviewSolver(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
                             const BackendChoice& backend)
    : args_(args), mesh_(mesh), options_(options), backend_(backend) {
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
  }
  wake_.notify_one();
}

bool PreviewSolver::take_latest(Vertices& U) {
  std::lock_guard lock(mutex_);
  if (!fresh_) return false;
  std::swap(U, latest_);  // the solver overwrites the slot next
  fresh_ = false;
  return true;
}

PreviewStatus PreviewSolver::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

void PreviewSolver::publish(Vertices U, int iteration, double reldV) {
  std::lock_guard lock(mutex_);
  latest_ = std::move(U);
  fresh_ = true;
  status_.iteration = iteration;
  status_.reldV = reldV;
}

namespace {

// The solver thread's own state: the input prepared once, its controls as read once, and what
// the keys changed of them.
class Session {
public:
  Session(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
          const BackendChoice& backend)
      : args_(args.stylize),
        options_(options),
        backend_(backend),
        vertices_(mesh.V.rows()),
        prepared_(prepare_input(args.stylize, mesh)),
        controls_(read_controls(args.stylize, mesh, options)),
        stylizer_(fresh_stylizer()) {}

  MeshStylizer& stylizer() { return *stylizer_; }
  double lambda() const { return scale_ * options_.lambda; }
  double turn_deg() const { return turn_deg_; }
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
        if (scale_ != 1.0) apply_lambda();
        if (turn_deg_ != 0.0) apply_turn();
        break;
      case PreviewCommand::lambda_up:
        scale_ *= 1.25, apply_lambda();
        break;
      case PreviewCommand::lambda_down:
        scale_ /= 1.25, apply_lambda();
        break;
      case PreviewCommand::turn_left:
        turn_deg_ -= 15.0, apply_turn();
        break;
      case PreviewCommand::turn_right:
        turn_deg_ += 15.0, apply_turn();
        break;
    }
  }

private:
  std::unique_ptr<MeshStylizer> fresh_stylizer() const {
    return std::make_unique<MeshStylizer>(input_stylizer(args_, prepared_, options_, controls_, backend_.factory));
  }
  void apply_lambda() {
    if (controls_.lambda)
      stylizer_->set_lambda(Eigen::VectorXd(scale_ * *controls_.lambda));
    else
      stylizer_->set_lambda(scale_ * options_.lambda);
  }
  void apply_turn() {
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(turn_deg_ * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    std::vector<Eigen::Matrix3d> axes =
        controls_.axes.empty() ? std::vector<Eigen::Matrix3d>(vertices_, options_.style.axes)
                               : controls_.axes;
    for (Eigen::Matrix3d& A : axes) A = turn * A;
    stylizer_->set_vertex_axes(axes);
  }

  const StylizeArgs& args_;
  const StylizeOptions& options_;
  const BackendChoice& backend_;
  const Eigen::Index vertices_;   // of the input
  const PreparedMesh prepared_;   // copied into each fresh solver
  const StylizeControls controls_;  // files read once
  std::unique_ptr<MeshStylizer> stylizer_;
  double scale_ = 1.0, turn_deg_ = 0.0;
};

}  // namespace

void PreviewSolver::run() {
  try {
    Session session(args_, mesh_, options_, backend_);
    for (;;) {
      std::deque<PreviewCommand> todo;
      {
        std::unique_lock lock(mutex_);
        const Stylizer& s = session.stylizer().solver();
        status_.paused = session.paused;
        status_.finished = s.finished();
        wake_.wait(lock, [&] {
          return quit_ || !commands_.empty() || (!s.finished() && (!session.paused || session.steps > 0));
        });
        if (quit_) return;
        todo.swap(commands_);
      }
      for (PreviewCommand c : todo) session.apply(c);
      {
        std::lock_guard lock(mutex_);
        status_.lambda = session.lambda();
        status_.turn_deg = session.turn_deg();
      }
      MeshStylizer& stylizer = session.stylizer();
      if (!todo.empty() && stylizer.solver().iterations() == 0)  // a restart shows at once
        publish(stylizer.positions(), 0, 0.0);
      if (stylizer.finished() || (session.paused && session.steps == 0)) continue;
      if (session.paused) --session.steps;
      const double reldV = stylizer.step().reldV;
      publish(stylizer.positions(), stylizer.solver().iterations(), reldV);
    }
  } catch (const std::exception& error) {
    std::lock_guard lock(mutex_);
    status_.error = error.what();
    status_.finished = true;
  }
}

}  // namespace cubist::cli
