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

void PreviewSolver::run() {
  try {
    const Weld weld = weld_input(args_.stylize, mesh_);
    const StylizeControls controls = welded_controls(read_controls(args_.stylize, mesh_, options_), weld,
                                                     args_.stylize.input);  // files read once
    double scale = 1.0, turn_deg = 0.0;
    bool paused = false;
    int steps = 0;
    auto fresh_stylizer = [&] {
      auto s = std::make_unique<Stylizer>(weld.V, weld.F, options_, backend_.factory);
      apply_controls(controls, *s);
      return s;
    };
    std::unique_ptr<Stylizer> stylizer = fresh_stylizer();
    auto apply_lambda = [&] {
      if (controls.lambda)
        stylizer->set_lambda(Eigen::VectorXd(scale * *controls.lambda));
      else
        stylizer->set_lambda(scale * options_.lambda);
    };
    auto apply_turn = [&] {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(turn_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      std::vector<Eigen::Matrix3d> axes =
          controls.axes.empty() ? std::vector<Eigen::Matrix3d>(weld.V.rows(), options_.style.axes)
                                : controls.axes;
      for (Eigen::Matrix3d& A : axes) A = turn * A;
      stylizer->set_vertex_axes(axes);
    };
    for (;;) {
      std::deque<PreviewCommand> todo;
      {
        std::unique_lock lock(mutex_);
        status_.paused = paused;
        status_.finished = stylizer->finished();
        wake_.wait(lock, [&] {
          return quit_ || !commands_.empty() || (!stylizer->finished() && (!paused || steps > 0));
        });
        if (quit_) return;
        todo.swap(commands_);
      }
      for (PreviewCommand c : todo) {
        switch (c) {
          case PreviewCommand::toggle_pause:
            paused = !paused;
            break;
          case PreviewCommand::step:
            ++steps;
            break;
          case PreviewCommand::reset:
            stylizer = fresh_stylizer();
            if (scale != 1.0) apply_lambda();
            if (turn_deg != 0.0) apply_turn();
            break;
          case PreviewCommand::lambda_up:
            scale *= 1.25, apply_lambda();
            break;
          case PreviewCommand::lambda_down:
            scale /= 1.25, apply_lambda();
            break;
          case PreviewCommand::turn_left:
            turn_deg -= 15.0, apply_turn();
            break;
          case PreviewCommand::turn_right:
            turn_deg += 15.0, apply_turn();
            break;
        }
      }
      {
        std::lock_guard lock(mutex_);
        status_.lambda = scale * options_.lambda;
        status_.turn_deg = turn_deg;
      }
      if (!todo.empty() && stylizer->iterations() == 0)  // a restart shows at once
        publish(weld.scatter(stylizer->positions()), 0, 0.0);
      if (stylizer->finished() || (paused && steps == 0)) continue;
      if (paused) --steps;
      const double reldV = stylizer->step().reldV;
      publish(weld.scatter(stylizer->positions()), stylizer->iterations(), reldV);
    }
  } catch (const std::exception& error) {
    std::lock_guard lock(mutex_);
    status_.error = error.what();
    status_.finished = true;
  }
}

}  // namespace cubist::cli
