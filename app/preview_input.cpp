#include "preview_input.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "preview_picking.h"

namespace cubist::cli {

const char* const kPreviewHelp =
    "cubist preview keys: space pause/run, N one iteration while paused, R restart from the input, "
    "Up/Down lambda x1.25 or /1.25 everywhere, Left/Right turn the style 15 degrees about z, "
    "X/Y/Z turn it 15 degrees about x/y/z (Shift: back), B the cubeness brush on/off, "
    "Ctrl-Z undo, Ctrl-Shift-Z (or Ctrl-Y) redo, Delete remove the handle under the cursor, "
    "E save the controls (pins, lambda, the cubist stylize command), S save the mesh, W edges, "
    "F flat/smooth, C orthographic/perspective, H this help, Q or Esc close.\n"
    "mouse: left-drag on the shape places a handle there (or takes the one under the cursor) and "
    "drags it; left-drag on the background or middle-drag orbits; wheel zooms; right-click "
    "removes a handle; Ctrl-left-drag turns the style (trackball); in the brush mode left-drag "
    "raises lambda, Shift-left-drag lowers it, Ctrl-wheel sizes the brush";

namespace {
constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kGrabPixels = 12.0;   // how near the cursor a handle's marker takes a click
constexpr double kOrbitPerPixel = 0.4;  // degrees, as the turn's trackball
}  // namespace

PreviewInput::PreviewInput(vk::RenderOptions& view, const MeshFile& mesh, const Eigen::AlignedBox3d& framing,
                           PreviewInputSettings settings, PreviewControls controls)
    : view_(view),
      mesh_(mesh),
      framing_(framing),
      diagonal_(std::max(framing.diagonal().norm(), 1e-300)),
      settings_(std::move(settings)),
      controls_(std::move(controls)) {}

void PreviewInput::attach(PreviewSolver& solver, const Vertices& shown) {
  solver_ = &solver;
  shown_ = &shown;
}

Eigen::Matrix4d PreviewInput::camera() const {
  vk::RenderOptions sized = view_;
  sized.width = width_;
  sized.height = height_;
  return vk::view_projection(framing_, sized);
}

void PreviewInput::change(const PreviewControls& controls) {
  controls_ = controls;
  sent_ = solver_->set_controls(controls_);
  ++revision_;
}

void PreviewInput::record_and_change(const PreviewControls& controls) {
  if (controls == controls_) return;
  history_.record(controls_);
  change(controls);
}

void PreviewInput::restore(const std::optional<PreviewControls>& controls) {
  if (controls) change(*controls);
}

double PreviewInput::max_lambda() const { return std::max(1.0, 4.0 * settings_.lambda); }

Eigen::VectorXf PreviewInput::paint() const {
  if (!brush_) return {};
  // The options' lambda in the middle of the ramp (the plain colour), its double at the cubic end.
  const double top = settings_.lambda > 0.0 ? 2.0 * settings_.lambda : 1.0;
  return (controls_.lambda / top).cast<float>();
}

std::string PreviewInput::state() const {
  char text[160];
  const double lambda = under_cursor_ >= 0 ? controls_.lambda(under_cursor_) : std::nan("");
  std::snprintf(text, sizeof text, "%s%s | lambda here %.3g | turn %.0f deg | %zu handles",
                brush_ ? "brush r " : "handles", brush_ ? std::to_string(radius_fraction_).substr(0, 4).c_str() : "",
                lambda, controls_.turn_degrees(), controls_.handles.size());
  return text;
}

int PreviewInput::handle_near(double x, double y) const {
  const Eigen::Matrix4d vp = camera();
  int nearest = -1;
  double best = kGrabPixels;
  for (size_t k = 0; k < controls_.handles.size(); ++k) {
    const Eigen::Vector3d at =
        pixel_of(vp, controls_.targets.row(static_cast<Eigen::Index>(k)).transpose(), width_, height_);
    const double d = std::hypot(at(0) - x, at(1) - y);
    if (d <= best) best = d, nearest = static_cast<int>(k);
  }
  return nearest;
}

// A left press off the brush: the handle under the cursor, else a new one on the vertex picked
// (held where it is drawn, so the shape does not jump), else the background: an orbit.
void PreviewInput::grab(double x, double y) {
  const Eigen::Matrix4d vp = camera();
  int handle = handle_near(x, y);
  if (handle < 0) {
    const std::optional<SurfaceHit> hit = first_hit(pixel_ray(vp, x, y, width_, height_), *shown_, mesh_.F);
    if (!hit) {
      drag_ = Drag::orbit;
      return;
    }
    const auto existing = std::find(controls_.handles.begin(), controls_.handles.end(), hit->nearest_vertex);
    if (existing != controls_.handles.end()) {
      handle = static_cast<int>(existing - controls_.handles.begin());
    } else {
      PreviewControls added = controls_;
      added.handles.push_back(hit->nearest_vertex);
      added.targets.conservativeResize(added.targets.rows() + 1, 3);
      added.targets.bottomRows<1>() = shown_->row(hit->nearest_vertex);
      change(added);
      handle = static_cast<int>(added.handles.size()) - 1;
    }
  }
  drag_ = Drag::handle;
  grabbed_ = handle;
  plane_point_ = controls_.targets.row(handle).transpose();
  plane_normal_ = view_axes(vp).forward;
}

void PreviewInput::paint_at(double x, double y) {
  const std::optional<SurfaceHit> hit = first_hit(pixel_ray(camera(), x, y, width_, height_), *shown_, mesh_.F);
  if (!hit) return;
  // A smooth falloff, (1 - (d/r)^2)^2, a tenth of the range per event at the centre.
  const double radius = radius_fraction_ * diagonal_, rate = (lowering_ ? -0.1 : 0.1) * max_lambda();
  PreviewControls painted = controls_;
  for (Eigen::Index v = 0; v < shown_->rows(); ++v) {
    const double d2 = (shown_->row(v).transpose() - hit->point).squaredNorm() / (radius * radius);
    if (d2 >= 1.0) continue;
    const double weight = (1.0 - d2) * (1.0 - d2);
    painted.lambda(v) = std::clamp(painted.lambda(v) + rate * weight, 0.0, max_lambda());
  }
  change(painted);
}

void PreviewInput::turn_style(const Eigen::Matrix3d& turn) {
  PreviewControls turned = controls_;
  turned.turn = turn * controls_.turn;
  record_and_change(turned);
}

void PreviewInput::scale_lambda(double factor) {
  PreviewControls scaled = controls_;
  scaled.lambda *= factor;
  record_and_change(scaled);
}

void PreviewInput::key(int key, int mods) {
  const bool ctrl = mods & GLFW_MOD_CONTROL, shift = mods & GLFW_MOD_SHIFT;
  const double step = (shift ? -15.0 : 15.0) * kDegree;
  switch (key) {
    case GLFW_KEY_SPACE:
      return solver_->send(PreviewCommand::toggle_pause);
    case GLFW_KEY_N:
      return solver_->send(PreviewCommand::step);
    case GLFW_KEY_R:
      return solver_->send(PreviewCommand::reset);
    case GLFW_KEY_UP:
      return scale_lambda(1.25);
    case GLFW_KEY_DOWN:
      return scale_lambda(1.0 / 1.25);
    case GLFW_KEY_LEFT:
    case GLFW_KEY_RIGHT:
      return turn_style(
          Eigen::AngleAxisd((key == GLFW_KEY_LEFT ? -15.0 : 15.0) * kDegree, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    case GLFW_KEY_X:
      return turn_style(Eigen::AngleAxisd(step, Eigen::Vector3d::UnitX()).toRotationMatrix());
    case GLFW_KEY_Y:
      if (ctrl) return restore(history_.redo(controls_));
      return turn_style(Eigen::AngleAxisd(step, Eigen::Vector3d::UnitY()).toRotationMatrix());
    case GLFW_KEY_Z:
      if (ctrl) return restore(shift ? history_.redo(controls_) : history_.undo(controls_));
      return turn_style(Eigen::AngleAxisd(step, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    case GLFW_KEY_B:
      brush_ = !brush_;
      ++revision_;
      return;
    case GLFW_KEY_DELETE:
    case GLFW_KEY_BACKSPACE:
      return button(GLFW_MOUSE_BUTTON_RIGHT, true, 0, cursor_x_, cursor_y_);
    case GLFW_KEY_E:
      save_controls(settings_.controls_prefix);
      return;
    case GLFW_KEY_S:
      save_mesh(settings_.save_path);
      return;
    case GLFW_KEY_W:
      view_.edges = !view_.edges;
      return;
    case GLFW_KEY_F:
      view_.shading = view_.shading == vk::Shading::flat ? vk::Shading::smooth : vk::Shading::flat;
      return;
    case GLFW_KEY_C:
      view_.projection = view_.projection == vk::Projection::orthographic ? vk::Projection::perspective
                                                                          : vk::Projection::orthographic;
      return;
    case GLFW_KEY_H:
      std::puts(kPreviewHelp);
      return;
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE:
      closing_ = true;
      return;
    default:
      return;
  }
}

void PreviewInput::button(int button, bool pressed, int mods, double x, double y) {
  move(x, y);
  if (!pressed) {
    if (drag_ == Drag::handle || drag_ == Drag::brush || drag_ == Drag::turn) {
      // One undo step per drag or stroke: the state before it.
      if (!(before_drag_ == controls_)) history_.record(before_drag_);
      solver_->send(PreviewCommand::interaction_end);
    }
    drag_ = Drag::none;
    return;
  }
  if (drag_ != Drag::none) return;  // a second button during a drag changes nothing
  before_drag_ = controls_;
  if (button == GLFW_MOUSE_BUTTON_MIDDLE) {
    drag_ = Drag::orbit;
  } else if (button == GLFW_MOUSE_BUTTON_RIGHT) {
    if (const int handle = handle_near(cursor_x_, cursor_y_); handle >= 0) {
      PreviewControls removed = controls_;
      removed.handles.erase(removed.handles.begin() + handle);
      const Eigen::Index n = removed.targets.rows();
      if (handle < n - 1) removed.targets.middleRows(handle, n - 1 - handle) = controls_.targets.bottomRows(n - 1 - handle);
      removed.targets.conservativeResize(n - 1, 3);
      record_and_change(removed);
    }
  } else if (button == GLFW_MOUSE_BUTTON_LEFT) {
    if (mods & GLFW_MOD_CONTROL) {
      drag_ = Drag::turn;
    } else if (brush_) {
      drag_ = Drag::brush;
      lowering_ = mods & GLFW_MOD_SHIFT;
      paint_at(cursor_x_, cursor_y_);
    } else {
      grab(cursor_x_, cursor_y_);
    }
    if (drag_ == Drag::handle || drag_ == Drag::brush || drag_ == Drag::turn)
      solver_->send(PreviewCommand::interaction_start);
  }
}

void PreviewInput::move(double x, double y) {
  // A drag that leaves the window goes on along its border.
  x = std::clamp(x, 0.0, width_ - 1.0);
  y = std::clamp(y, 0.0, height_ - 1.0);
  const double dx = x - cursor_x_, dy = y - cursor_y_;
  cursor_x_ = x, cursor_y_ = y;
  switch (drag_) {
    case Drag::orbit:
      view_.azimuth_deg -= kOrbitPerPixel * dx;
      view_.elevation_deg = std::clamp(view_.elevation_deg + kOrbitPerPixel * dy, -89.0, 89.0);
      break;
    case Drag::handle:
      if (const std::optional<Eigen::Vector3d> target =
              on_plane(pixel_ray(camera(), x, y, width_, height_), plane_point_, plane_normal_)) {
        PreviewControls moved = controls_;
        moved.targets.row(grabbed_) = target->transpose();
        change(moved);
      }
      break;
    case Drag::brush:
      paint_at(x, y);
      break;
    case Drag::turn: {
      // Trackball: across the screen turns about its up axis, along it about its right axis.
      const ViewAxes axes = view_axes(camera());
      controls_.turn = (Eigen::AngleAxisd(kOrbitPerPixel * dx * kDegree, axes.up) *
                        Eigen::AngleAxisd(kOrbitPerPixel * dy * kDegree, axes.right))
                           .toRotationMatrix() *
                       controls_.turn;
      change(controls_);
      break;
    }
    case Drag::none:
      break;
  }
  if (drag_ == Drag::none || drag_ == Drag::brush) {
    const std::optional<SurfaceHit> hit = first_hit(pixel_ray(camera(), x, y, width_, height_), *shown_, mesh_.F);
    under_cursor_ = hit ? hit->nearest_vertex : -1;
  }
}

void PreviewInput::scroll(double notches, int mods) {
  if (mods & GLFW_MOD_CONTROL) {
    radius_fraction_ = std::clamp(radius_fraction_ * std::pow(1.1, notches), 0.005, 1.0);
    ++revision_;
  } else {
    view_.zoom = std::clamp(view_.zoom * std::pow(1.1, notches), 0.1, 20.0);
  }
}

bool PreviewInput::save_mesh(const std::string& path) const {
  // Called from inside GLFW's C event loop too, which an exception must not cross.
  try {
    write_mesh(path, mesh_, *shown_);
    if (!settings_.quiet) std::printf("saved %s\n", path.c_str());
    return true;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cubist: error: %s (the preview goes on)\n", error.what());
    return false;
  }
}

bool PreviewInput::save_controls(const std::string& prefix) const {
  try {
    const std::string command = cli::save_controls(prefix, controls_, mesh_.path, settings_.command_options,
                                                   settings_.base_axes, settings_.global_axes);
    if (!settings_.quiet) std::printf("saved %s.pins and %s.lambda; the same result: %s\n", prefix.c_str(),
                                      prefix.c_str(), command.c_str());
    return true;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cubist: error: %s (the preview goes on)\n", error.what());
    return false;
  }
}

}  // namespace cubist::cli
