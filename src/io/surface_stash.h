// A read mesh's positions and polygons held compactly while the solver runs, and given back
// exactly for the writing. Internal to the library.
#pragma once

#include <vector>

#include "cubist/mesh_io.h"

namespace cubist {

// What stash_surface took out of a MeshFile. Positions that are all exactly floats (STL, glTF,
// binary PLY) are kept as floats; polygon offsets that are all triangles' (0, 3, 6, ...), and
// corners that are 0, 1, 2, ... (a triangle soup: STL) are kept as their counts alone.
struct SurfaceStash {
  std::vector<float> positions;  // row by row, where V was taken (`float_positions`)
  bool float_positions = false;
  Eigen::Index vertices = 0;
  bool triangle_offsets = false, identity_corners = false;
  std::size_t polygons = 0, corners = 0;
};

// Empties what of mesh.V, mesh.polygon_offsets and mesh.polygon_corners can be given back
// exactly; restore_surface gives it back. At a million-triangle STL soup some 100 MB.
SurfaceStash stash_surface(MeshFile& mesh);
void restore_surface(MeshFile& mesh, SurfaceStash& stash);

}  // namespace cubist
