// The per-vertex control files a stylization reads besides the mesh: text, one record a line,
// blank lines and # comments skipped. Every reader throws InputError naming the file, the line
// and what is wrong with it, and reads nothing beyond the file it is given.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"
#include "cubist/style.h"

namespace cubist {

// One value per line, one line per vertex: per-vertex lambda (finite, >= 0).
Eigen::VectorXd read_vertex_values(const std::string& path, int vertex_count);

// Pins: lines "index" (held where V has it) or "index x y z" (moved there, the input's frame),
// indices from 0 into V, each vertex at most once.
struct PinList {
  std::vector<int> vertices;
  Vertices targets = Vertices(0, 3);  // one row per pin
};
PinList read_pins(const std::string& path, const Vertices& V);

// Local orientations: one line "RX RY RZ" (Euler angles in degrees, R = Rz Ry Rx) per vertex.
std::vector<Eigen::Matrix3d> read_orientations(const std::string& path, int vertex_count);

// A style polyhedron: one line "x y z [distance]" per pair of opposite faces (distance 1 by
// default); the directions must bound a polyhedron (PolyhedralStyle says what it refuses).
std::shared_ptr<const PolyhedralStyle> read_style_file(const std::string& path);

}  // namespace cubist
