// What the preview window shows: the newest positions as triangle corners, framed on the input
// (so the shape's changes show against it), with the handles' markers and, in the brush mode,
// the lambda overlay.
//
// Two things keep a large mesh's window turning at the display's rate on a CPU rasteriser
// (lavapipe draws some 200k triangles in 200 ms on two busy cores): new positions become new
// corners at most every four times what that took, and while anything moves (a drag, an orbit,
// the solver running) a mesh whose full draw is slow is drawn through a simplified display
// level whose vertices are some of the mesh's own, at their current positions. The full mesh
// comes back once everything rests.
#pragma once

#include <chrono>
#include <future>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "cubist/mesh_io.h"
#include "preview_input.h"
#include "preview_solver.h"
#include "preview_timeline.h"
#include "vulkan_window.h"

namespace cubist::cli {

class Shown {
public:
  Shown(vk::PreviewWindow& window, const MeshFile& mesh, const PreviewInput& input, PreviewTimeline* timeline);
  ~Shown();
  Shown(const Shown&) = delete;
  Shown& operator=(const Shown&) = delete;

  const Vertices& positions() const { return U_; }  // the newest taken from the solver
  void take(PreviewSolver& solver) { unshown_ |= solver.take_latest(U_, &controls_); }
  // New corners when there is something new to show (at most every four upload times for
  // positions, at once for handles and overlay), at full detail or through the display level
  // while `moving`. True when it uploaded.
  bool update(bool moving);
  void draw(const vk::RenderOptions& view, std::vector<uint8_t>* screenshot = nullptr);
  bool detailed() const { return detailed_; }

private:
  using Clock = std::chrono::steady_clock;
  struct DisplayLevel {
    Faces F;                        // over the level's own vertices
    std::vector<int> mesh_vertex;  // each of those: the mesh vertex it is
  };
  void upload(bool detailed);
  const DisplayLevel* display_level();  // once built, if the mesh needs one

  vk::PreviewWindow& window_;
  const MeshFile& mesh_;
  const PreviewInput& input_;
  PreviewTimeline* timeline_;
  Vertices U_;
  long controls_ = 0;  // the number of the controls U_ was solved with
  Eigen::AlignedBox3d framing_;
  bool unshown_ = false;   // positions newer than the corners the window has
  bool detailed_ = true;   // the corners are the full mesh's
  long revision_ = -1;     // of the input's handles and overlay in those corners
  Clock::time_point uploaded_;
  Clock::duration upload_cost_{};
  double full_draw_ms_ = 0.0;  // the last full-detail frame's
  std::future<DisplayLevel> building_;
  std::optional<DisplayLevel> level_;
};

}  // namespace cubist::cli
