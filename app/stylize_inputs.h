// What `cubist stylize` reads besides the mesh, from its arguments; the control files themselves
// are read by the library (cubist/control_files.h), whose errors name the file and line.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "commands.h"
#include "cubist/mesh_io.h"
#include "cubist/mesh_stylizer.h"
#include "cubist/stylizer.h"
#include "geometry/polyhedral_style.h"

namespace cubist::cli {

// The solver options of `cubist stylize` (and `cubist preview`), validated; InputError otherwise.
StylizeOptions stylize_options(const StylizeArgs& args);

// --weights: cotan, clamped, intrinsic or auto.
Weights weights_option(const std::string& text);
StylizeOptions::Anchor anchor_option(const std::string& text);
// --up, or the input format's convention: z for STL (3D printing), y for the rest.
int up_axis(const std::string& up, const std::string& input);

// --coarse-levels: auto, off or N.
int coarse_levels_option(const std::string& text);

// What the command line gives per input vertex beyond the options, read once: per-vertex
// lambda, local orientations, pins.
using StylizeControls = VertexControls;
StylizeControls read_controls(const StylizeArgs& args, const MeshFile& mesh, const StylizeOptions& options);

// --weld-tolerance, --no-weld and --refine (auto: off under --plain) as the library's options.
InputOptions input_options(const StylizeArgs& args);
// The input prepared for the solve; the library's errors name the input file.
PreparedMesh prepare_input(const StylizeArgs& args, const MeshFile& mesh);
// A MeshStylizer on it, the library's errors naming the input file.
MeshStylizer input_stylizer(const StylizeArgs& args, PreparedMesh prepared, const StylizeOptions& options,
                            const StylizeControls& controls, const BackendFactory& backend);

// The per-vertex lambda of --lambda-colour, --lambda-file and --lambda-region over --lambda, or
// nothing when none of them is given.
std::optional<Eigen::VectorXd> vertex_lambdas(const StylizeArgs& args, const MeshFile& mesh);

// --style: cube (nullptr, solved in closed form), octahedron, dodecahedron, or a file of face
// directions, one "x y z [distance]" line per pair of opposite faces (distance 1 by default).
std::shared_ptr<const PolyhedralStyle> style_polyhedron(const std::string& style);

// The cube's axes from --orientation (Euler, degrees) or --orientation-axis; the identity.
Eigen::Matrix3d cube_axes(const StylizeArgs& args);

// Local orientations from --orientation-file (one 'RX RY RZ' line per vertex) and each
// --orientation-region (slerped from what was there by the region's weight), starting from
// `global`; empty when neither is given.
std::vector<Eigen::Matrix3d> vertex_axes(const StylizeArgs& args, const MeshFile& mesh,
                                         const Eigen::Matrix3d& global);

}  // namespace cubist::cli
