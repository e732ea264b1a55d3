// Meshes cubist makes itself: samples for the README and test inputs with known properties.
#pragma once

#include <string>
#include <vector>

#include "subdivide.h"

namespace cubist {

// A unit sphere: the icosahedron subdivided `levels` times, vertices projected to the sphere.
// 10 * 4^levels + 2 vertices.
TriangleMesh icosphere(int levels);

// A torus around the z axis with tube radius `minor` and centre-line radius 1.
TriangleMesh torus(int segments_around, int segments_tube, double minor = 0.4);

// A deterministic lumpy sphere, an organic shape that cubifies visibly: an icosphere whose radius
// varies with a few low-frequency waves.
TriangleMesh blob(int levels);

// A flat n by n grid of squares in the z = 0 plane over [0, 1]^2, each split along a diagonal.
TriangleMesh grid(int n);

// The shapes above by name ("sphere", "torus", "blob", "grid") at a detail level; throws
// InputError for an unknown name.
TriangleMesh sample_mesh(const std::string& name, int detail);
std::vector<std::string> sample_mesh_names();

}  // namespace cubist
