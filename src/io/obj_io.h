// The OBJ reader and writer behind read_mesh and write_mesh. Internal to the library.
#pragma once

#include <string>

#include "io/atomic_file.h"
#include "cubist/mesh_io.h"

namespace cubist {

// Every line kept, for write_obj to write back; the polygons but not yet their triangulation.
MeshFile read_obj(const std::string& path);

// `mesh` with positions U as OBJ, to `sink` a megabyte at a time: line for line when it was read
// from OBJ (normals recomputed), else its vertices and polygons.
void write_obj(const MeshFile& mesh, const Vertices& U, const ContentSink& sink);

}  // namespace cubist
