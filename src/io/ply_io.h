// PLY (ASCII, binary little- and big-endian) reading and faithful writing: every element and property
// is kept; only positions change, and vertex normals (nx, ny, nz) are recomputed.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cubist/mesh.h"

namespace cubist {

struct MeshFile;

struct PlyProperty {
  std::string name;
  int type = 0;         // index into the scalar types (see ply_io.cpp)
  int count_type = -1;  // for a list property: the type of its count, else -1
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
  // Each record's values in file order (a list as its count then its items), as doubles.
  std::vector<std::vector<double>> records;
};

struct PlyData {
  bool binary = false;
  bool big_endian = false;                // binary_big_endian (read and written back as such)
  std::vector<std::string> header_lines;  // between "ply" and "end_header", comments included
  std::vector<PlyElement> elements;
  int vertex_element = -1;
  int x = -1, y = -1, z = -1;     // property indices in the vertex element
  int nx = -1, ny = -1, nz = -1;  // vertex normals, -1 where absent
};

// Fills V, the polygons, F and the vertex attributes of `mesh`, keeping the rest in mesh.ply.
// Throws InputError naming the file (and header line) for anything it cannot read.
void read_ply(const std::string& path, MeshFile& mesh);

// The PLY text (or bytes) of `source` with positions U: in the source's own PLY form when it
// was read from PLY, else a plain ASCII PLY of vertices and faces.
std::string ply_bytes(const MeshFile& source, const Vertices& U);

// The vertex properties among x, y, z, nx, ny, nz whose integer type cannot hold new positions:
// ply_bytes writes them as double.
std::vector<std::string> ply_widened_properties(const PlyData& data);

}  // namespace cubist
