// What a user steers in `cubist preview`, per vertex of the input: handles (pins with targets),
// the painted lambda and a turn of the style on top of --orientation; the history that undoes
// and redoes every change of them; and the files that hand them to `cubist stylize`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"
#include "cubist/mesh_stylizer.h"

namespace cubist::cli {

struct PreviewControls {
  std::vector<int> handles;           // input vertices, each held at its row of `targets`
  Vertices targets = Vertices(0, 3);  // the input's frame
  Eigen::VectorXd lambda;             // one per input vertex
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();  // applied to every vertex's axes
  bool operator==(const PreviewControls& other) const;

  // The turn's angle in degrees (about whichever axis), for the window's title.
  double turn_degrees() const;
  // As the library takes them, over `base`: the orientations the command line gave per vertex
  // (empty: every vertex has `global`, the style's axes). Turned axes go through the Euler
  // angles save_controls writes, as its command will read them.
  VertexControls vertex_controls(const std::vector<Eigen::Matrix3d>& base, const Eigen::Matrix3d& global) const;
};

// The controls the command line gave, as the preview starts from them.
PreviewControls initial_controls(const VertexControls& given, Eigen::Index vertices, double lambda);

// Undo and redo of whole control states: each change records the state before it.
class ControlHistory {
public:
  void record(const PreviewControls& before);  // a new change: the redo list is dropped
  // The state to go back (or forward) to from `current`, which the other list keeps; none when
  // there is nothing to undo (redo).
  std::optional<PreviewControls> undo(const PreviewControls& current) { return step(undo_, redo_, current); }
  std::optional<PreviewControls> redo(const PreviewControls& current) { return step(redo_, undo_, current); }

private:
  static std::optional<PreviewControls> step(std::vector<PreviewControls>& from, std::vector<PreviewControls>& to,
                                             const PreviewControls& current);
  std::vector<PreviewControls> undo_, redo_;
};

// The options the preview was given, as `cubist stylize` arguments: the solver's, and the
// orientation's, which a turn replaces.
struct CommandOptions {
  std::vector<std::string> solver, orientation;
};

// The controls as files `cubist stylize` reads: PREFIX.pins ("index x y z" per handle),
// PREFIX.lambda (one value per vertex), PREFIX.orientation (per vertex, only for a turn of
// per-vertex orientations) and PREFIX.cmd, the command line that solves the input with them
// into PREFIX_result.EXT; a turn of the global orientation goes in as --orientation. Returns the
// command line. Throws InputError when a file cannot be written.
std::string save_controls(const std::string& prefix, const PreviewControls& controls, const std::string& input,
                          const CommandOptions& options, const std::vector<Eigen::Matrix3d>& base,
                          const Eigen::Matrix3d& global);

// Euler angles in degrees (RX, RY, RZ, with R = Rz Ry Rx) of a rotation: euler_degrees' inverse.
Eigen::Vector3d euler_angles_degrees(const Eigen::Matrix3d& R);

// One shell word: quoted where it holds anything but safe characters.
std::string shell_quoted(const std::string& word);

}  // namespace cubist::cli
