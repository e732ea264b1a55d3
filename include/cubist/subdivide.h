// Midpoint subdivision: each triangle becomes four, the vertex count grows about fourfold.
#pragma once

#include <array>
#include <vector>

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

// A mesh refined for the solve by `levels` midpoint steps. Every original vertex keeps its index
// (they come first), so the positions of the refined solve's first rows are the original
// vertices'; each new vertex knows the edge it halves, level by level, so that per-vertex
// controls carry over.
struct Refinement {
  TriangleMesh mesh;
  std::vector<std::vector<std::array<int, 2>>> halved;  // per level, per new vertex of that level
  int levels() const { return static_cast<int>(halved.size()); }
};
Refinement refine(const Vertices& V, const Faces& F, int levels);
// Values per original vertex carried to the refined ones: a new vertex gets the mean of the ends
// of the edge it halves.
Eigen::VectorXd refined_values(const Refinement& refinement, const Eigen::VectorXd& values);
// Per original vertex to the refined ones: a new vertex gets its edge's first end's value.
std::vector<Eigen::Matrix3d> refined_copies(const Refinement& refinement, const std::vector<Eigen::Matrix3d>& values);

// How many midpoint steps `cubist stylize --refine auto` solves (V, F) on. The energy lives on
// vertex normals, which say little where a face has no vertex but its corners: a 12-triangle box
// went from cubeness 1.0000 to 1.0107 and coarse meshes got less cubic, not more. A mesh is
// coarse when it has fewer than kRefineBelowVertices vertices and its vertex normals lie more
// than kCoarseNormalDegrees (area-weighted mean) from the faces at them, or when they lie more
// than twice that from them at any size: then as many steps as bring it to about kRefinedFaces
// faces (at most 5). Every shared mesh of the authors' is below both (2.9-9.2 degrees), a
// 162-vertex sphere at 10.0, a box at 51.7.
inline constexpr int kRefineBelowVertices = 1000;
inline constexpr double kCoarseNormalDegrees = 9.5;
inline constexpr long long kRefinedFaces = 8000;
int automatic_refinement_levels(const Vertices& V, const Faces& F);
// The area-weighted mean angle, in degrees, between each face's normal and its corners' vertex
// normals.
double mean_normal_deviation_degrees(const Vertices& V, const Faces& F);

}  // namespace cubist
