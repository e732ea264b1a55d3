// The one input pipeline of a stylization, as `cubist stylize`, the C++ API and the Python module
// all run it: a mesh as a file holds it (split at seams, an STL's soup, pieces, long triangles)
// welded into one surface, refined where it is coarse for the solve, the per-vertex controls
// carried to what is solved, and the result given back per vertex of the file. Stylizer alone
// solves the mesh it is given exactly as it is.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cubist/backend.h"
#include "cubist/mesh.h"
#include "cubist/options.h"
#include "cubist/stylizer.h"
#include "cubist/subdivide.h"
#include "cubist/weld.h"

namespace cubist {

// What happens to the input before the solve.
struct InputOptions {
  bool weld = true;                            // vertices that share a position become one
  double weld_fraction = kDefaultWeldFraction;  // of the used vertices' bounding-box diagonal, 0 .. 0.1
  // Midpoint steps the solve runs on (subdivide.h): automatic_refinement refines a mesh coarse
  // for the solve (automatic_refinement_levels), 0 solves it as it is, at most 5.
  static constexpr int automatic_refinement = -1;
  int refine = automatic_refinement;
  void validate() const;  // InputError for a value out of range

  // With StylizeOptions::plain(): the authors' iteration on the mesh as it is, welded (their
  // OBJ inputs have nothing to weld) but never refined.
  static InputOptions plain();
};

// Controls given per vertex of the input; each is optional.
struct VertexControls {
  std::optional<Eigen::VectorXd> lambda;  // none: the options' lambda everywhere
  std::vector<Eigen::Matrix3d> axes;      // local orientations; none: the style's axes
  std::vector<int> pins;                  // held at `targets` (#pins by 3, the input's frame)
  Vertices targets = Vertices(0, 3);
};

// What the pipeline made of the input, and what looks odd about it (`warnings`, one line each:
// non-manifold edges, pieces, a soup, a coarse mesh solved as it is).
struct InputSummary {
  int vertices = 0, faces = 0;
  int merged = 0, collapsed_faces = 0;  // the weld
  double weld_tolerance = 0.0;          // absolute, in the input's units; < 0 with no weld
  int pieces = 0;                       // connected parts of the welded surface
  int non_manifold_edges = 0;           // edges of the welded surface with more than two faces
  int refinement_levels = 0;            // midpoint steps the solve ran on
  int solved_vertices = 0;              // of the mesh the Stylizer solves
  double normal_deviation_degrees = 0.0;  // mean_normal_deviation_degrees of the welded surface
  std::vector<std::string> warnings;
};

// The input welded and refined, with the maps between its vertices and those solved. Built
// before the solver so a caller can size what runs it (a GPU, a batch worker) by what is solved.
class PreparedMesh {
public:
  // Throws InputError when every face collapses in the weld, or for bad options.
  PreparedMesh(const Vertices& V, const Faces& F, const InputOptions& options = {});

  const TriangleMesh& solved() const { return solved_; }
  const InputSummary& summary() const { return summary_; }

private:
  friend class MeshStylizer;
  Weld weld_;                    // its maps; its mesh moved into solved_ or welded_
  TriangleMesh welded_;          // kept only when refined: the solved mesh is the welded one otherwise
  Refinement refinement_;       // the edges its new vertices halve; its mesh moved into solved_
  TriangleMesh solved_;
  InputSummary summary_;
};

// A Stylizer on a prepared mesh, speaking the input's vertices: controls in and positions out
// per input vertex.
class MeshStylizer {
public:
  // Throws InputError for controls the input cannot take (a count that is not the input's
  // vertex count, two pins welded into one vertex with different targets, ...).
  MeshStylizer(PreparedMesh prepared, const StylizeOptions& options = {}, const VertexControls& controls = {},
               const BackendFactory& backend = {});
  MeshStylizer(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
               const VertexControls& controls = {}, const InputOptions& input = {},
               const BackendFactory& backend = {});

  // The solver of the solved mesh: its history, levels, stopping state.
  const Stylizer& solver() const { return solver_; }
  const IterationRecord& step() { return solver_.step(); }
  void run() { solver_.run(); }
  void release_factorisation() { solver_.release_factorisation(); }  // as Stylizer's
  bool finished() const { return solver_.finished(); }
  const InputSummary& summary() const { return prepared_.summary_; }

  // One position per input vertex: every copy of a welded vertex at its solved position.
  Vertices positions() const;
  // The energy of the input's own (welded) surface at positions(), as `cubist energy` measures
  // it, whether or not the solve ran on a refinement.
  EnergyTerms energy() const;

  // As Stylizer's, per input vertex (per-vertex lambda: the mean of a welded vertex's copies).
  void set_lambda(double lambda);
  void set_lambda(const Eigen::VectorXd& per_input_vertex);
  void set_vertex_axes(const std::vector<Eigen::Matrix3d>& per_input_vertex);
  void set_pins(const std::vector<int>& input_vertices, const Vertices& targets);
  // New targets for the pins of the last set_pins, in its order.
  void set_pin_targets(const Vertices& targets);
  // As Stylizer's: a coarse proxy while a user drags or paints (large meshes only).
  void set_interactive(bool on) { solver_.set_interactive(on); }
  void prepare_interactive() { solver_.prepare_interactive(); }

  // Per input vertex, as Stylizer's: the rotations of the last local step, the positions in
  // the normalised frame; the input vertices that are pinned (each welded pin's first copy).
  std::vector<Eigen::Matrix3d> rotations() const;
  Vertices normalised_positions() const;
  std::vector<int> pinned() const;

private:
  int welded_count() const { return static_cast<int>(prepared_.weld_.first_copy.size()); }
  PreparedMesh prepared_;
  StylizeOptions options_;
  Stylizer solver_;
  // What the solver was given, per welded vertex, for energy(): empty for the options' own.
  Eigen::VectorXd welded_lambda_;
  std::vector<Eigen::Matrix3d> welded_axes_;
  std::vector<int> welded_pins_;  // one per distinct welded vertex pinned
  std::vector<int> pin_slot_;     // for each pin of set_pins, its entry in welded_pins_
};

// Runs the whole pipeline to the end; U has one row per input vertex and `energy` is that of
// the input's own surface.
StylizeResult stylize_mesh(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
                           const VertexControls& controls = {}, const InputOptions& input = {},
                           const BackendFactory& backend = {});

}  // namespace cubist
