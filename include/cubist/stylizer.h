// Cubic stylization (Liu and Jacobson 2019): the stateful solver and the one-call function.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cubist/backend.h"
#include "cubist/mesh.h"
#include "cubist/options.h"

namespace cubist {

class StylizerEngine;     // src/solver/stylizer_engine.h, internal
class VertexRenumbering;  // src/geometry/vertex_renumbering.h, internal

// Owns the precomputation (geometry, the factorised Laplacian) and the ADMM warm-start state, so
// a caller can run it one iteration at a time and change lambda between iterations. Every call
// that computes runs on options.threads threads (0: OpenMP's default, all cores).
class Stylizer {
public:
  // V: #V by 3 rest positions in the input's frame; F: #F by 3 triangles. Throws InputError for
  // a mesh it cannot work on, or for options that options.validate() refuses.
  Stylizer(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
           const BackendFactory& backend = {});
  Stylizer(Stylizer&&) noexcept;
  Stylizer& operator=(Stylizer&&) noexcept;
  ~Stylizer();

  // One local-global iteration; returns its record (also appended to history()).
  const IterationRecord& step();
  // Steps until finished().
  void run();
  // Frees the global step's factorisation (at a million vertices a few hundred MB) for a caller
  // done stepping, so that writing the result does not hold it too; a later step() makes it
  // again.
  void release_factorisation();

  // The input mesh's level met the reldV or the energy rule.
  bool converged() const;
  // The input mesh's level has stopped (coarse levels, if any, stopped before it).
  bool finished() const;
  StopReason stop_reason() const;
  double elapsed_s() const;  // in step(), all levels
  // Iterations of all levels; history() holds their records, coarsest level first.
  int iterations() const;
  const std::vector<IterationRecord>& history() const;
  // The levels of a coarse-to-fine solve, coarsest first, ending with the input mesh's; one
  // entry without it.
  std::vector<LevelSummary> levels() const;

  // Changes the cubeness for the following iterations; the warm start is kept. Throws
  // InputError for a negative or non-finite value, or a per-vertex vector of the wrong size.
  void set_lambda(double lambda);
  void set_lambda(const Eigen::VectorXd& per_vertex_lambda);

  // Local orientations: one rotation of the cube's axes per vertex (columns are the axes),
  // replacing options.style.axes; an empty vector goes back to the global axes. Restarts the ADMM
  // warm start, whose split variable lives in the cube's frame. Throws InputError for a wrong
  // count or a matrix that is not a rotation.
  void set_vertex_axes(const std::vector<Eigen::Matrix3d>& axes);

  // Pins `vertices` at `targets` (#pins by 3, the input's frame) from the next iteration on.
  // Every connected component without a pin keeps its default one, vertices no face uses stay
  // where they are. A new set of pins refactors the Laplacian; set_pin_targets() only moves them.
  // Throws InputError for an index out of range, a repeated index or a non-finite target.
  void set_pins(const std::vector<int>& vertices, const Vertices& targets);
  void set_pin_targets(const Vertices& targets);

  // Interaction (a user dragging pins or painting lambda, after Manson and Schaefer 2011): on a
  // mesh of options.interactive_proxy_vertices or more (200,000), step() then iterates a coarse
  // proxy (a sixteenth of the vertices, 2,000 .. 40,000), which refactors and iterates in
  // milliseconds, and positions() shows it carried to every vertex (each moved rigidly with the
  // coarse vertex of its cell; pinned vertices at their targets); a new set of pins refactors
  // the mesh itself beside it. Off again, the mesh's own iterations go on from that shape (once
  // its factorisation for new pins is there: until then step() still iterates the proxy).
  // finished() speaks of the proxy while on. Smaller meshes, or a solve whose coarse levels
  // still run, iterate as they are. prepare_interactive() makes the proxy now (643k vertices:
  // some 2 s), where the first set_interactive(true) would.
  void set_interactive(bool on);
  void prepare_interactive();

  // Current positions in the input's frame, placed as options.anchor says; vertices no face uses
  // are copied through bit for bit, and under the pin anchor pinned vertices sit exactly at their
  // targets.
  Vertices positions() const;
  // Current positions and the rest mesh in the normalised frame (DESIGN.md), and that frame.
  Vertices normalised_positions() const;
  Vertices normalised_rest() const;
  const Frame& frame() const;
  Faces faces() const;
  const WeightsInUse& weights() const;
  // The user's pins, then the default one of each component without a pin.
  std::vector<int> pinned() const;
  // The anchor in effect: options.anchor, with automatic resolved.
  StylizeOptions::Anchor anchor() const;
  // One rotation per vertex, as the last local step fitted them.
  std::vector<Eigen::Matrix3d> rotations() const;
  std::string backend_name() const;  // "cpu", or the GPU's name

  // Energy of the current positions with rotations refitted tightly, as `cubist energy` does
  // (evaluate_energy); the solver's state is not touched.
  EnergyTerms energy() const;

private:
  // The engine keeps the vertices in an order of its own (vertex_renumbering.h); everything
  // here speaks the caller's.
  std::unique_ptr<VertexRenumbering> order_;
  std::unique_ptr<StylizerEngine> engine_;
  int threads_ = 0;
};

struct StylizeResult {
  Vertices U;  // input frame
  std::vector<IterationRecord> history;
  bool converged = false;
  EnergyTerms energy;  // of U, normalised frame
};

// Runs a Stylizer to the end.
StylizeResult stylize(const Vertices& V, const Faces& F, const StylizeOptions& options = {},
                      const BackendFactory& backend = {});

}  // namespace cubist
