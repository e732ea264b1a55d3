#include "io/surface_stash.h"

#include <numeric>

namespace cubist {

SurfaceStash stash_surface(MeshFile& mesh) {
  SurfaceStash stash;
  const Vertices& V = mesh.V;
  bool exact = V.size() > 0;
  for (Eigen::Index k = 0; exact && k < V.size(); ++k)
    exact = static_cast<double>(static_cast<float>(V.data()[k])) == V.data()[k];
  if (exact) {
    stash.positions.assign(V.data(), V.data() + V.size());  // each exactly a float, checked above
    stash.float_positions = true;
    stash.vertices = V.rows();
    mesh.V = Vertices();
  }
  const std::vector<int>& offsets = mesh.polygon_offsets;
  bool triangles = !offsets.empty();
  for (std::size_t p = 0; triangles && p < offsets.size(); ++p)
    triangles = offsets[p] == static_cast<int>(3 * p);
  if (triangles) {
    stash.triangle_offsets = true;
    stash.polygons = offsets.size() - 1;
    mesh.polygon_offsets = std::vector<int>();
  }
  const std::vector<int>& corners = mesh.polygon_corners;
  bool identity = !corners.empty();
  for (std::size_t k = 0; identity && k < corners.size(); ++k) identity = corners[k] == static_cast<int>(k);
  if (identity) {
    stash.identity_corners = true;
    stash.corners = corners.size();
    mesh.polygon_corners = std::vector<int>();
  }
  return stash;
}

void restore_surface(MeshFile& mesh, SurfaceStash& stash) {
  if (stash.float_positions) {
    mesh.V.resize(stash.vertices, 3);
    std::copy(stash.positions.begin(), stash.positions.end(), mesh.V.data());
    stash.positions = std::vector<float>();
  }
  if (stash.triangle_offsets) {
    mesh.polygon_offsets.resize(stash.polygons + 1);
    for (std::size_t p = 0; p < mesh.polygon_offsets.size(); ++p)
      mesh.polygon_offsets[p] = static_cast<int>(3 * p);
  }
  if (stash.identity_corners) {
    mesh.polygon_corners.resize(stash.corners);
    std::iota(mesh.polygon_corners.begin(), mesh.polygon_corners.end(), 0);
  }
  stash = SurfaceStash();
}

}  // namespace cubist
