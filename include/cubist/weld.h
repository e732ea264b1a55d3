// Welding: vertices that share a position become one vertex for the solve. Files split vertices
// at UV and normal seams (glTF always, most DCC exports of OBJ and PLY), and STL stores every
// triangle with its own three; unwelded, each piece is stylized on its own and the surface
// comes apart. The welded mesh is solved; every copy then gets its vertex's solved position, so
// a file keeps its own vertex layout.
#pragma once

#include <vector>

#include "cubist/mesh.h"

namespace cubist {

struct Weld {
  Vertices V;                   // one row per welded vertex: its first copy's position
  Faces F;                      // the faces over welded vertices, less those that collapsed
  std::vector<int> of_input;    // the welded vertex of each input vertex
  std::vector<int> first_copy;  // the first input vertex of each welded vertex
  int merged = 0;               // input vertices that joined an earlier one
  int collapsed_faces = 0;      // faces with two corners welded together: left out of the solve
  int components = 0;           // connected components of F

  // Per input vertex, the row of its welded vertex.
  Vertices scatter(const Vertices& welded) const;
  // Per welded vertex, the mean of its copies' values.
  Eigen::VectorXd mean_over_copies(const Eigen::VectorXd& per_input) const;
};

// Welds the vertices of (V, F) that lie within `tolerance` of an earlier vertex that starts a
// welded vertex (exactly equal positions for 0), in the input's order, so the same file always
// welds the same way. `tolerance` is absolute, in V's units; see default_weld_tolerance. With
// weld = false nothing is merged (every field is still filled, as the identity). Vertices no face
// uses are never merged: each is a welded vertex of its own, numbered after the others.
Weld weld_vertices(const Vertices& V, const Faces& F, double tolerance, bool weld = true);

// `fraction` of the bounding-box diagonal of the vertices F uses (a stray vertex no face uses
// does not count), as an absolute tolerance for weld_vertices; 0 (exact copies only) for a box
// too large for doubles. The default fraction, a millionth, is well above
// the rounding of positions written in single precision or with six decimals, far below any edge
// of a mesh worth stylizing.
inline constexpr double kDefaultWeldFraction = 1e-6;
double weld_tolerance(const Vertices& V, const Faces& F, double fraction = kDefaultWeldFraction);

}  // namespace cubist
