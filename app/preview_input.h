// The preview window's input, from the real mouse and keyboard or from a --script, through one
// path: orbit and zoom, handles placed on the shape as drawn and dragged in the plane facing the
// camera, the cubeness brush, turns of the style, undo and redo, saving the mesh and the controls.
// Every change of the controls goes to the solver at once (warm-started, never restarted).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cubist/mesh_io.h"
#include "preview_controls.h"
#include "preview_solver.h"
#include "vulkan_render.h"

namespace cubist::cli {

// What the input needs besides the window: where S and E save, the command line's controls and
// options for the saved command.
struct PreviewInputSettings {
  std::string save_path, controls_prefix;
  bool quiet = false;
  CommandOptions command_options;  // the options given, as `cubist stylize` arguments
  std::vector<Eigen::Matrix3d> base_axes;     // the command line's per-vertex orientations, if any
  Eigen::Matrix3d global_axes = Eigen::Matrix3d::Identity();  // the style's axes
  double lambda = 0.2;                        // the options' lambda: the brush's scale
};

class PreviewInput {
public:
  PreviewInput(vk::RenderOptions& view, const MeshFile& mesh, const Eigen::AlignedBox3d& framing,
               PreviewInputSettings settings, PreviewControls controls);

  // The solver and the positions drawn exist after the window (opening it is what fails
  // usually): attached before the first event.
  void attach(PreviewSolver& solver, const Vertices& shown);
  void set_window_size(int width, int height) { width_ = width, height_ = height; }

  void key(int key, int mods);
  void button(int button, bool pressed, int mods, double x, double y);
  void move(double x, double y);
  void scroll(double notches, int mods);

  bool closing() const { return closing_; }
  bool dragging() const { return drag_ != Drag::none; }
  // Changes whenever what is drawn besides the shape changes (handles, overlay).
  long revision() const { return revision_; }
  long controls_sent() const { return sent_; }
  const PreviewControls& controls() const { return controls_; }
  // Per vertex, the lambda overlay's colour ramp (0 .. 1); empty outside the brush mode.
  Eigen::VectorXf paint() const;
  double marker_size() const { return 0.025 * diagonal_; }
  std::string state() const;  // for the title: mode, lambda under the cursor, radius, handles

  // Both print what they wrote, or the error; false on an error (the preview goes on).
  bool save_mesh(const std::string& path) const;
  bool save_controls(const std::string& prefix) const;

private:
  enum class Drag { none, orbit, handle, brush, turn };
  Eigen::Matrix4d camera() const;
  void change(const PreviewControls& controls);  // sends them and redraws
  void record_and_change(const PreviewControls& controls);
  void restore(const std::optional<PreviewControls>& controls);
  int handle_near(double x, double y) const;  // index into controls_.handles, or -1
  void grab(double x, double y);
  void paint_at(double x, double y);
  void turn_style(const Eigen::Matrix3d& turn);
  void scale_lambda(double factor);
  double max_lambda() const;

  vk::RenderOptions& view_;
  const MeshFile& mesh_;
  const Eigen::AlignedBox3d framing_;
  const double diagonal_;
  const PreviewInputSettings settings_;
  PreviewSolver* solver_ = nullptr;
  const Vertices* shown_ = nullptr;
  int width_ = 1, height_ = 1;

  PreviewControls controls_;
  ControlHistory history_;
  PreviewControls before_drag_;
  long sent_ = 0, revision_ = 0;
  bool closing_ = false, brush_ = false;
  double radius_fraction_ = 0.08;  // the brush's, of the bounding-box diagonal
  double cursor_x_ = 0.0, cursor_y_ = 0.0;
  int under_cursor_ = -1;  // the vertex the cursor is over, or -1
  Drag drag_ = Drag::none;
  int grabbed_ = -1;       // the handle dragged
  Eigen::Vector3d plane_point_, plane_normal_;
  bool lowering_ = false;  // the brush stroke lowers lambda
};

// Every key and mouse action, as H prints it.
extern const char* const kPreviewHelp;

}  // namespace cubist::cli
