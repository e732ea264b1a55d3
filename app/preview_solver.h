// The solver half of `cubist preview`: the Stylizer on a thread of its own, one iteration after
// another. It publishes each iteration's positions into a slot under a mutex held only for a
// swap, and takes the window's controls as commands that it applies between iterations; it
// sleeps while paused or converged until a command comes.
#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "backend_choice.h"
#include "commands.h"
#include "cubist/mesh_io.h"
#include "cubist/stylizer.h"

namespace cubist::cli {

enum class PreviewCommand { toggle_pause, step, reset, lambda_up, lambda_down, turn_left, turn_right };

// What the window shows of the solver in its title.
struct PreviewStatus {
  int iteration = 0;
  double reldV = 0.0, lambda = 0.0, turn_deg = 0.0;
  bool paused = false, finished = false;
  std::string error;  // what stopped the solver, if anything did
};

class PreviewSolver {
public:
  // Starts the thread; everything passed in must outlive the PreviewSolver.
  PreviewSolver(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
                const BackendChoice& backend);
  ~PreviewSolver();  // stops the thread after its current iteration and joins it
  PreviewSolver(const PreviewSolver&) = delete;
  PreviewSolver& operator=(const PreviewSolver&) = delete;

  void send(PreviewCommand command);
  // Swaps the newest positions (in the input's vertex order) into U when there are any since
  // the last call: no copy under the lock.
  bool take_latest(Vertices& U);
  PreviewStatus status() const;

private:
  void run();
  void publish(Vertices U, int iteration, double reldV);

  const PreviewArgs& args_;
  const MeshFile& mesh_;
  const StylizeOptions& options_;
  const BackendChoice& backend_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<PreviewCommand> commands_;
  bool quit_ = false;
  Vertices latest_;
  bool fresh_ = false;
  PreviewStatus status_;
  std::thread thread_;  // last: started once everything above is
};

}  // namespace cubist::cli
