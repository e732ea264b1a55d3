// Midpoint subdivision: each triangle becomes four, the vertex count grows about fourfold.
#pragma once

#include "cubist/mesh.h"

namespace cubist {

// One step: a new vertex at the midpoint of every edge (shared by the faces of that edge), each
// face split into its three corner triangles and the middle one, orientation kept. The shape does
// not change, which makes it the way to grow a test mesh for scaling work.
TriangleMesh subdivide_midpoint(const Vertices& V, const Faces& F);

// Per-vertex values (texture coordinates, colours; one row per vertex of F's mesh) carried
// through the same step: the rows of subdivide_midpoint(V, F).V's vertices, each new one the
// mean of the two at the ends of the edge it halves.
Eigen::MatrixXd subdivide_values(const Faces& F, const Eigen::MatrixXd& values);

}  // namespace cubist
