// Per-vertex quantities of the rest mesh that the cubic term needs.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"
#include "geometry/polyhedral_style.h"

namespace cubist {

// #V by 3 unit vertex normals, each the normalised sum of its faces' area-weighted normals
// (libigl's PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA). A vertex whose faces all have zero area,
// or that no face references, gets the zero vector: its cubic term then vanishes instead of
// becoming NaN.
Vertices area_weighted_vertex_normals(const Vertices& V, const Faces& F);
// The same where vertex i is a copy of vertex copy_of[i] (a mesh split at its UV seams): every
// copy gets the normal of all the faces at any copy, so the seam is shaded as it was unsplit.
// An empty copy_of: the plain normals.
Vertices area_weighted_vertex_normals(const Vertices& V, const Faces& F, const std::vector<int>& copy_of);

// #V barycentric areas: one third of the areas of the faces incident to each vertex
// (libigl's massmatrix with MASSMATRIX_TYPE_BARYCENTRIC, diagonal).
Eigen::VectorXd barycentric_areas(const Vertices& V, const Faces& F);

// #F unit face normals (zero for degenerate faces) and #F face areas.
Vertices face_normals(const Vertices& V, const Faces& F);
Eigen::VectorXd face_areas(const Vertices& V, const Faces& F);

// The centroid of the surface (each face's centroid weighted by its area); the mean of the faces'
// corners when the faces have no area.
Eigen::RowVector3d area_weighted_centroid(const Vertices& V, const Faces& F);

// The connected pieces of F (faces that share a vertex are in one piece): each vertex's piece,
// -1 for a vertex no face uses, numbered in the order of their first vertices.
struct Pieces {
  std::vector<int> of_vertex;
  int count = 0;
};
Pieces connected_pieces(int vertex_count, const Faces& F);

// Each piece's area-weighted centroid (the mean of its faces' centroids where it has no area),
// pieces.count x 3.
Vertices piece_centroids(const Vertices& V, const Faces& F, const Pieces& pieces);

// Faces of `deformed` that face away from where they faced on `rest` (normals at more than 90
// degrees); degenerate faces, on either, do not count.
int flipped_faces(const Vertices& rest, const Vertices& deformed, const Faces& F);

// Area-weighted mean over faces of |n_f|_1: 1 when every face faces an axis, sqrt(3) at most.
// `axes` (columns) measures it against a rotated cube; with a polyhedral style, the mean of
// h_P(A^T n_f), 1 when every face faces one of P's.
double cubeness(const Vertices& V, const Faces& F, const Eigen::Matrix3d& axes = Eigen::Matrix3d::Identity(),
                const PolyhedralStyle* style = nullptr);

}  // namespace cubist
