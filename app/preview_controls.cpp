#include "preview_controls.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Geometry>

#include "io/atomic_file.h"
#include "cubist/style.h"

namespace cubist::cli {

namespace {
constexpr double kDegree = std::numbers::pi / 180.0;

// Doubles as text that reads back to the same bits.
std::string exact(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string extension_of(const std::string& path) {
  const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return ".obj";
  return path.substr(dot);
}
}  // namespace

bool PreviewControls::operator==(const PreviewControls& other) const {
  return handles == other.handles && targets.rows() == other.targets.rows() && targets == other.targets &&
         lambda.size() == other.lambda.size() && lambda == other.lambda && turn == other.turn;
}

double PreviewControls::turn_degrees() const { return Eigen::AngleAxisd(turn).angle() / kDegree; }

VertexControls PreviewControls::vertex_controls(const std::vector<Eigen::Matrix3d>& base,
                                                const Eigen::Matrix3d& global) const {
  VertexControls controls;
  controls.lambda = lambda;
  controls.pins = handles;
  controls.targets = targets;
  if (turn.isIdentity(0.0)) {
    controls.axes = base;  // as the command line gave them
  } else {
    // Through the Euler angles that save_controls writes, so that its command reads the same bits.
    controls.axes = base.empty() ? std::vector<Eigen::Matrix3d>(lambda.size(), global) : base;
    for (Eigen::Matrix3d& A : controls.axes) {
      const Eigen::Vector3d angles = euler_angles_degrees(turn * A);
      A = euler_degrees(angles(0), angles(1), angles(2));
    }
  }
  return controls;
}

PreviewControls initial_controls(const VertexControls& given, Eigen::Index vertices, double lambda) {
  PreviewControls controls;
  controls.handles = given.pins;
  controls.targets = given.targets;
  controls.lambda = given.lambda ? *given.lambda : Eigen::VectorXd::Constant(vertices, lambda);
  return controls;
}

void ControlHistory::record(const PreviewControls& before) {
  undo_.push_back(before);
  redo_.clear();
}

std::optional<PreviewControls> ControlHistory::step(std::vector<PreviewControls>& from, std::vector<PreviewControls>& to,
                                                    const PreviewControls& current) {
  if (from.empty()) return std::nullopt;
  PreviewControls next = std::move(from.back());
  from.pop_back();
  to.push_back(current);
  return next;
}

Eigen::Vector3d euler_angles_degrees(const Eigen::Matrix3d& R) {
  // R = Rz(c) Ry(b) Rx(a): R(2,0) = -sin b, R(2,1) = cos b sin a, R(1,0) = sin c cos b.
  const double b = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double a = 0.0, c = 0.0;
  if (std::abs(R(2, 0)) < 1.0 - 1e-12) {
    a = std::atan2(R(2, 1), R(2, 2));
    c = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: only a - c (or a + c) is defined; a = 0
    c = std::atan2(-R(0, 1), R(1, 1));
  }
  return Eigen::Vector3d(a, b, c) / kDegree;
}

std::string shell_quoted(const std::string& word) {
  const bool safe = !word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                            "0123456789_-+=.,/:@%") == std::string::npos;
  if (safe) return word;
  std::string quoted = "'";
  for (char c : word) quoted.append(c == '\'' ? std::string("'\\''") : std::string(1, c));
  return quoted.append("'");
}

std::string save_controls(const std::string& prefix, const PreviewControls& controls, const std::string& input,
                          const CommandOptions& options, const std::vector<Eigen::Matrix3d>& base,
                          const Eigen::Matrix3d& global) {
  std::string pins;
  for (size_t k = 0; k < controls.handles.size(); ++k) {
    pins.append(std::to_string(controls.handles[k]));
    for (int c = 0; c < 3; ++c) pins.append(" ").append(exact(controls.targets(static_cast<Eigen::Index>(k), c)));
    pins.append("\n");
  }
  std::string lambda;
  for (Eigen::Index v = 0; v < controls.lambda.size(); ++v) lambda.append(exact(controls.lambda(v))).append("\n");
  write_file_atomically(prefix + ".pins", pins);
  write_file_atomically(prefix + ".lambda", lambda);

  std::string command = "cubist stylize " + shell_quoted(input);
  command.append(" -o ").append(shell_quoted(prefix + "_result" + extension_of(input)));
  for (const std::string& option : options.solver) command.append(" ").append(shell_quoted(option));
  if (!controls.handles.empty()) command.append(" --pin ").append(shell_quoted(prefix + ".pins"));
  command.append(" --lambda-file ").append(shell_quoted(prefix + ".lambda"));
  if (controls.turn.isIdentity(0.0)) {
    for (const std::string& option : options.orientation) command.append(" ").append(shell_quoted(option));
  } else if (!base.empty()) {
    std::string orientation;
    for (const Eigen::Matrix3d& A : base) {
      const Eigen::Vector3d angles = euler_angles_degrees(controls.turn * A);
      orientation.append(exact(angles(0))).append(" ").append(exact(angles(1))).append(" ");
      orientation.append(exact(angles(2))).append("\n");
    }
    write_file_atomically(prefix + ".orientation", orientation);
    command.append(" --orientation-file ").append(shell_quoted(prefix + ".orientation"));
  } else {
    const Eigen::Vector3d angles = euler_angles_degrees(controls.turn * global);
    command.append(" --orientation ").append(exact(angles(0))).append(",");
    command.append(exact(angles(1))).append(",").append(exact(angles(2)));
  }
  write_file_atomically(prefix + ".cmd", command + "\n");
  return command;
}

}  // namespace cubist::cli
