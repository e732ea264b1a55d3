// The triangle mesh the solver works on, in libigl's conventions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cubist {

// #V by 3 vertex positions, one row per vertex. Row-major so that a vertex is 3 contiguous
// doubles: the hot loops index vertices, never coordinates.
using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
// #F by 3 triangle corner indices into Vertices, counter-clockwise seen from outside.
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct TriangleMesh {
  Vertices V;
  Faces F;
};

// A uniform scale and translation. The solver works in the normalised frame of DESIGN.md (unit
// largest bounding-box extent, centred at the vertex mean) so that lambda and every tolerance
// mean the same on any input size; results go back to the input's frame.
struct Frame {
  double scale = 1.0;                  // input length = scale * normalised length
  Eigen::RowVector3d origin{0, 0, 0};  // input position of the normalised origin

  Vertices to_normalised(const Vertices& V) const;
  Vertices to_input(const Vertices& U) const;
};

// The frame that normalises V, computed over the vertices referenced by F only, so a stray
// unreferenced vertex cannot change what lambda means. Throws InputError for a flat-zero extent.
Frame normalising_frame(const Vertices& V, const Faces& F);

// true for each vertex that some face references.
Eigen::Array<bool, Eigen::Dynamic, 1> referenced_vertices(int vertex_count, const Faces& F);

}  // namespace cubist
