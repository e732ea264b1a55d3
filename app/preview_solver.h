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
#include "preview_controls.h"
#include "preview_timeline.h"
#include "cubist/mesh_io.h"
#include "cubist/stylizer.h"

namespace cubist::cli {

// interaction_start/end: a drag or a stroke begins, ends (MeshStylizer::set_interactive).
enum class PreviewCommand { toggle_pause, step, reset, interaction_start, interaction_end };

// What the window shows of the solver in its title.
struct PreviewStatus {
  int iteration = 0;
  double reldV = 0.0;
  bool paused = false, finished = false;
  long controls = 0;  // the number of the last set_controls the solver runs with
  long commands = 0;  // how many commands it has applied
  std::string error;  // what stopped the solver, if anything did
};

class PreviewSolver {
public:
  // Starts the thread; everything passed in must outlive the PreviewSolver.
  // `given`: the controls of the command line, whose orientations the turn applies to.
  PreviewSolver(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
                const BackendChoice& backend, const VertexControls& given, const PreviewControls& controls,
                PreviewTimeline* timeline = nullptr);
  ~PreviewSolver();  // stops the thread after its current iteration and joins it
  PreviewSolver(const PreviewSolver&) = delete;
  PreviewSolver& operator=(const PreviewSolver&) = delete;

  void send(PreviewCommand command);
  long commands_sent() const;  // so far: status().commands reaches it once all are applied
  // The controls for the following iterations, warm-started from the current shape; returns
  // their number, which status().controls reaches once the solver runs with them.
  long set_controls(const PreviewControls& controls);
  // Swaps the newest positions (in the input's vertex order) into U when there are any since
  // the last call: no copy under the lock. `controls`: the number of the controls they were solved with.
  bool take_latest(Vertices& U, long* controls = nullptr);
  PreviewStatus status() const;

private:
  void run();
  void publish(Vertices U, int iteration, double reldV, long controls);

  const PreviewArgs& args_;
  const MeshFile& mesh_;
  const StylizeOptions& options_;
  const BackendChoice& backend_;
  const VertexControls& given_;
  PreviewTimeline* timeline_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<PreviewCommand> commands_;
  long commands_sent_ = 0;
  PreviewControls controls_;  // the newest set, taken by the solver when controls_sent_ moves
  long controls_sent_ = 0;
  bool quit_ = false;
  Vertices latest_;
  long latest_controls_ = 0;
  bool fresh_ = false;
  PreviewStatus status_;
  std::thread thread_;  // last: started once everything above is
};

}  // namespace cubist::cli
