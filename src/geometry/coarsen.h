// The coarse levels of the coarse-to-fine solve (after Manson and Schaefer, "Hierarchical
// deformation of locally rigid meshes", 2011): a simplified mesh whose vertices are a subset of the
// fine mesh's, each fine vertex assigned to the coarse vertex nearest to it along the surface, and
// the carrying of rotations from the coarse vertices to the fine ones.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"
#include "cubist/subdivide.h"

namespace cubist {

struct CoarseLevel {
  TriangleMesh mesh;             // the coarse mesh: its own compact vertices and faces
  std::vector<int> fine_vertex;  // coarse vertex -> the fine vertex it is
  std::vector<int> seed;         // fine vertex -> coarse vertex nearest along the fine mesh's
                                 // edges, or -1 where none is reachable (or no face uses it)
  int smoothing_rounds = 0;      // neighbour averages that blend the rotations of adjacent cells
};

// Simplifies (V, F) by quadric edge collapses (meshoptimizer) toward `target_vertices` and maps
// every fine vertex to its nearest coarse one (multi-source Dijkstra over edge lengths). Throws
// InputError when the simplified mesh has no faces left.
CoarseLevel coarsen(const Vertices& V, const Faces& F, int target_vertices);

// One rotation per fine vertex from one per coarse vertex: each fine vertex takes its seed's,
// then `level.smoothing_rounds` rounds average every vertex's matrix with its neighbours' and the
// result is projected back onto the rotations (the chordal mean). Vertices without a seed get
// the identity.
// The neighbours are given rather than found, because the caller already holds them (the
// right-hand side's gather lists every vertex that shares a face with v): at a million vertices
// finding them again took 84 MB at that moment, while the factorisation still runs beside it.
struct NeighbourLists {
  // Vertex v's neighbours are vertex[offsets[v] .. offsets[v+1]), ascending; v itself may be
  // among them and is skipped.
  const std::vector<int>& offsets;
  const std::vector<int>& vertex;
};
std::vector<Eigen::Matrix3d> prolong_rotations(const CoarseLevel& level, NeighbourLists fine_neighbours,
                                               const std::vector<Eigen::Matrix3d>& coarse);

// A per-vertex quantity restricted to the coarse vertices: the area-weighted mean over the fine
// vertices of each coarse vertex's cell.
Eigen::VectorXd restrict_values(const CoarseLevel& level, const Eigen::VectorXd& fine,
                                const Eigen::VectorXd& fine_areas);

}  // namespace cubist
