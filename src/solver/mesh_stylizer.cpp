// The input pipeline: weld, refine, carry the controls, solve, scatter back.
#include "cubist/mesh_stylizer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "cubist/energy.h"
#include "cubist/error.h"
#include "cubist/subdivide.h"
#include "util/sorted_buckets.h"
#include "util/thread_scope.h"

namespace cubist {

namespace {

std::string format(const char* pattern, auto... values) {
  char buffer[400];
  std::snprintf(buffer, sizeof buffer, pattern, values...);
  return buffer;
}

// Edges with more than two faces: each face edge's high end under its low end, sorted, counted
// in runs.
int non_manifold_edges(const Faces& F) {
  const int vertex_count = F.rows() > 0 ? F.maxCoeff() + 1 : 0;
  const SortedBuckets<int> high = sorted_buckets<int>(vertex_count, [&](auto add) {
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        add(std::min(a, b), std::max(a, b));
      }
  });
  int count = 0;
  for (int v = 0; v < vertex_count; ++v)
    for (std::size_t i = high.offsets[v]; i < high.offsets[v + 1];) {
      std::size_t j = i + 1;
      while (j < high.offsets[v + 1] && high.values[j] == high.values[i]) ++j;
      count += j - i > 2;
      i = j;
    }
  return count;
}

void check_count(Eigen::Index given, Eigen::Index vertices, const char* what) {
  if (given != vertices)
    throw InputError(format("%s: %lld values for the mesh's %lld vertices", what, static_cast<long long>(given),
                            static_cast<long long>(vertices)));
}

}  // namespace

void InputOptions::validate() const {
  if (!std::isfinite(weld_fraction) || weld_fraction < 0.0 || weld_fraction > 0.1)
    throw InputError("the weld tolerance is a fraction of the bounding-box diagonal, 0 .. 0.1");
  if (refine != automatic_refinement && (refine < 0 || refine > 5))
    throw InputError("refine: automatic or a number of midpoint steps 0 .. 5, got " + std::to_string(refine));
}

InputOptions InputOptions::plain() {
  InputOptions options;
  options.refine = 0;
  return options;
}

PreparedMesh::PreparedMesh(const Vertices& V, const Faces& F, const InputOptions& options) {
  options.validate();
  InputSummary& s = summary_;
  s.vertices = static_cast<int>(V.rows());
  s.faces = static_cast<int>(F.rows());
  // A box too large for doubles (refused later, with its own message) welds exact copies only.
  s.weld_tolerance = options.weld ? weld_tolerance(V, F, options.weld_fraction) : -1.0;
  weld_ = weld_vertices(V, F, std::max(s.weld_tolerance, 0.0), options.weld);
  if (weld_.F.rows() == 0 && F.rows() > 0)
    throw InputError("every face collapses: the vertices of each coincide (within the weld tolerance)");
  s.merged = weld_.merged;
  s.collapsed_faces = weld_.collapsed_faces;
  s.pieces = weld_.components;
  s.non_manifold_edges = non_manifold_edges(weld_.F);
  s.normal_deviation_degrees = mean_normal_deviation_degrees(weld_.V, weld_.F);
  const int automatic = automatic_refinement_levels(weld_.V, weld_.F);
  const int levels = options.refine == InputOptions::automatic_refinement ? automatic : options.refine;

  if (s.non_manifold_edges > 0)
    s.warnings.push_back(format("%d edges are shared by more than two faces (non-manifold): the surface is "
                                "solved as it is and may crease there",
                                s.non_manifold_edges));
  if (s.pieces > 1 && s.pieces * 50 > s.faces)  // far more pieces than a modelled object has
    s.warnings.push_back(format("%d separate pieces for %d faces: this looks like a triangle soup, each piece is "
                                "stylized on its own (%s)",
                                s.pieces, s.faces,
                                options.weld ? "a larger weld tolerance may join them" : "welding is off"));
  if (automatic > levels)
    s.warnings.push_back(format("the mesh is coarse for the solve (its vertex normals lie %.1f degrees from its "
                                "faces on average) and is solved as it is: refine it for a more cubic result (option "
                                "refine: --refine auto, or refine='auto' from Python)",
                                s.normal_deviation_degrees));

  refinement_ = refine(weld_.V, weld_.F, levels);
  s.refinement_levels = refinement_.levels();
  s.solved_vertices = static_cast<int>(refinement_.mesh.V.rows());
  if (s.refinement_levels > 0) {
    welded_ = {std::move(weld_.V), std::move(weld_.F)};
    solved_ = std::move(refinement_.mesh);
  } else {
    solved_ = {std::move(weld_.V), std::move(weld_.F)};
  }
  refinement_.mesh = TriangleMesh();  // only its edge lists are kept, for the controls
  weld_.V = Vertices();
  weld_.F = Faces();
}

MeshStylizer::MeshStylizer(PreparedMesh prepared, const StylizeOptions& options, const VertexControls& controls,
                           const BackendFactory& backend)
    : prepared_(std::move(prepared)),
      options_(options),
      solver_(prepared_.solved_.V, prepared_.solved_.F, options, backend) {
  // The solver holds its own copy. Unrefined, the solved mesh is the welded one and energy() asks
  // the solver; refined, welded_ keeps the file's surface for it.
  prepared_.solved_ = TriangleMesh();
  if (controls.lambda) set_lambda(*controls.lambda);
  if (!controls.axes.empty()) set_vertex_axes(controls.axes);
  if (!controls.pins.empty() || controls.targets.rows() > 0) set_pins(controls.pins, controls.targets);

  InputSummary& s = prepared_.summary_;
  if (s.pieces > 1 && s.pieces * 50 <= s.faces) {
    const StylizeOptions::Anchor anchor = solver_.anchor();
    s.warnings.push_back(format(
        "%d pieces (connected parts), %s", s.pieces,
        anchor == StylizeOptions::Anchor::centroid ? "each kept at its own centroid (option anchor)"
        : anchor == StylizeOptions::Anchor::bottom ? "each kept over its centroid on its own lowest point (option anchor)"
        : anchor == StylizeOptions::Anchor::whole  ? "placed as one (anchor whole): they may drift apart"
                                                   : "each held by its pins (anchor pin)"));
  }
}

MeshStylizer::MeshStylizer(const Vertices& V, const Faces& F, const StylizeOptions& options,
                           const VertexControls& controls, const InputOptions& input, const BackendFactory& backend)
    : MeshStylizer(PreparedMesh(V, F, input), options, controls, backend) {}

Vertices MeshStylizer::positions() const {
  return prepared_.weld_.scatter(solver_.positions().topRows(welded_count()));  // a refinement's originals first
}

Vertices MeshStylizer::normalised_positions() const {
  return prepared_.weld_.scatter(solver_.normalised_positions().topRows(welded_count()));
}

std::vector<Eigen::Matrix3d> MeshStylizer::rotations() const {
  const std::vector<Eigen::Matrix3d> solved = solver_.rotations();
  std::vector<Eigen::Matrix3d> out;
  out.reserve(prepared_.weld_.of_input.size());
  for (const int w : prepared_.weld_.of_input) out.push_back(solved[static_cast<size_t>(w)]);
  return out;
}

std::vector<int> MeshStylizer::pinned() const {
  std::vector<int> out;
  for (const int v : solver_.pinned())
    if (v < welded_count()) out.push_back(prepared_.weld_.first_copy[static_cast<size_t>(v)]);
  return out;
}

EnergyTerms MeshStylizer::energy() const {
  if (prepared_.summary_.refinement_levels == 0) return solver_.energy();
  // The file's own surface, as `cubist energy` measures it, not the refinement's.
  ThreadScope scope(options_.threads);
  const TriangleMesh& m = prepared_.welded_;
  const Frame frame = normalising_frame(m.V, m.F);
  const Vertices U = solver_.positions().topRows(welded_count());
  const Eigen::VectorXd lambda = welded_lambda_.size() > 0
                                     ? Eigen::VectorXd(welded_lambda_.head(welded_count()))
                                     : Eigen::VectorXd::Constant(welded_count(), options_.lambda);
  const std::vector<Eigen::Matrix3d> axes(welded_axes_.begin(),
                                          welded_axes_.begin() + std::min<std::ptrdiff_t>(
                                                                     std::ssize(welded_axes_), welded_count()));
  const EnergyEvaluation e = evaluate_energy(frame.to_normalised(m.V), m.F, frame.to_normalised(U), lambda,
                                             evaluation_admm(), options_.style, axes, options_.weights);
  return {e.arap, e.style_term};
}

void MeshStylizer::set_lambda(double lambda) {
  solver_.set_lambda(lambda);
  options_.lambda = lambda;
  welded_lambda_ = Eigen::VectorXd();
}

void MeshStylizer::set_lambda(const Eigen::VectorXd& per_input_vertex) {
  check_count(per_input_vertex.size(), std::ssize(prepared_.weld_.of_input), "per-vertex lambda");
  Eigen::VectorXd welded = prepared_.weld_.mean_over_copies(per_input_vertex);
  // A new vertex of the refinement takes the mean of the ends of the edge it halves.
  if (prepared_.refinement_.levels() > 0) welded = refined_values(prepared_.refinement_, welded);
  solver_.set_lambda(welded);
  welded_lambda_ = std::move(welded);
}

void MeshStylizer::set_vertex_axes(const std::vector<Eigen::Matrix3d>& per_input_vertex) {
  if (per_input_vertex.empty()) {
    solver_.set_vertex_axes({});
    welded_axes_.clear();
    return;
  }
  check_count(std::ssize(per_input_vertex), std::ssize(prepared_.weld_.of_input), "orientations");
  std::vector<Eigen::Matrix3d> welded;
  welded.reserve(prepared_.weld_.first_copy.size());
  for (const int first : prepared_.weld_.first_copy) welded.push_back(per_input_vertex[static_cast<size_t>(first)]);
  if (prepared_.refinement_.levels() > 0) welded = refined_copies(prepared_.refinement_, welded);
  solver_.set_vertex_axes(welded);
  welded_axes_ = std::move(welded);
}

void MeshStylizer::set_pins(const std::vector<int>& input_vertices, const Vertices& targets) {
  const auto n = std::ssize(prepared_.weld_.of_input);
  if (targets.rows() != std::ssize(input_vertices) || (targets.rows() > 0 && targets.cols() != 3))
    throw InputError(format("pins: %lld targets for %lld pinned vertices", static_cast<long long>(targets.rows()),
                            static_cast<long long>(input_vertices.size())));
  std::vector<int> pins, from, slot;
  std::vector<Eigen::RowVector3d> welded_targets;
  for (size_t k = 0; k < input_vertices.size(); ++k) {
    const int v = input_vertices[k];
    if (v < 0 || v >= n)
      throw InputError(format("pins: vertex %d is out of range (%lld vertices)", v, static_cast<long long>(n)));
    const int w = prepared_.weld_.of_input[static_cast<size_t>(v)];
    const Eigen::RowVector3d target = targets.row(static_cast<Eigen::Index>(k));
    const auto same = std::find(pins.begin(), pins.end(), w);
    if (same == pins.end()) {
      slot.push_back(static_cast<int>(pins.size()));
      pins.push_back(w);
      from.push_back(v);
      welded_targets.push_back(target);
      continue;
    }
    const auto at = same - pins.begin();
    if (from[static_cast<size_t>(at)] == v) throw InputError(format("pins: vertex %d is pinned twice", v));
    if (welded_targets[static_cast<size_t>(at)] != target)
      throw InputError(format("pinned vertices %d and %d share a position and are welded into one, with different "
                              "targets (pin one of them, or turn welding off: --no-weld, or weld=False from Python)",
                              from[static_cast<size_t>(at)], v));
    slot.push_back(static_cast<int>(at));
  }
  Vertices welded(std::ssize(welded_targets), 3);
  for (size_t k = 0; k < welded_targets.size(); ++k) welded.row(static_cast<Eigen::Index>(k)) = welded_targets[k];
  solver_.set_pins(pins, welded);
  welded_pins_ = std::move(pins);
  pin_slot_ = std::move(slot);
}

void MeshStylizer::set_pin_targets(const Vertices& targets) {
  if (targets.rows() != std::ssize(pin_slot_))
    throw InputError(format("pin targets: %lld rows for %lld pins", static_cast<long long>(targets.rows()),
                            static_cast<long long>(pin_slot_.size())));
  Vertices welded(std::ssize(welded_pins_), 3);
  std::vector<bool> given(welded_pins_.size(), false);
  for (size_t k = 0; k < pin_slot_.size(); ++k) {
    const auto at = static_cast<Eigen::Index>(pin_slot_[k]);
    if (given[static_cast<size_t>(at)] && welded.row(at) != targets.row(static_cast<Eigen::Index>(k)))
      throw InputError(format("pin targets: pins %zu and another share a welded vertex with different targets", k));
    welded.row(at) = targets.row(static_cast<Eigen::Index>(k));
    given[static_cast<size_t>(at)] = true;
  }
  solver_.set_pin_targets(welded);
}

StylizeResult stylize_mesh(const Vertices& V, const Faces& F, const StylizeOptions& options,
                           const VertexControls& controls, const InputOptions& input, const BackendFactory& backend) {
  MeshStylizer s(V, F, options, controls, input, backend);
  s.run();
  return {s.positions(), s.solver().history(), s.solver().converged(), s.energy()};
}

}  // namespace cubist
