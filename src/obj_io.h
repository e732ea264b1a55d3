// The OBJ reader and writer behind read_mesh and write_mesh. Internal to the library.
#pragma once

#include <string>

#include "cubist/mesh_io.h"

namespace cubist {

// Every line kept, for obj_text to write back; the polygons but not yet their triangulation.
MeshFile read_obj(const std::string& path);

// `mesh` with positions U as OBJ: line for line when it was read from OBJ (normals recomputed),
// else its vertices and polygons.
std::string obj_text(const MeshFile& mesh, const Vertices& U);

}  // namespace cubist
