// PLY (ASCII, binary little- and big-endian) reading and faithful writing: every element and property
// is kept; only positions change, and vertex normals (nx, ny, nz) are recomputed.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cubist/mesh.h"
#include "io/atomic_file.h"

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
  // Every record's values back to back in file order (a list as its count then its items), each
  // in the type ply::stored_type gives it, in this host's byte order: a binary triangle with a
  // uchar count and int indices keeps its 13 bytes (one vector per record cost 60-80 bytes more,
  // a quarter of a gigabyte at a million vertices). A record with a list has no fixed size, so
  // records are read in order (PlyValues). The vertex element, once read, keeps no values for
  // the properties that are written anew (ply::rewritten).
  std::vector<unsigned char> values;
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

// The PLY text (or bytes) of `source` with positions U, handed to `sink` a piece at a time: in the
// source's own PLY form when it was read from PLY, else a plain ASCII PLY of vertices and faces.
void write_ply_contents(const MeshFile& source, const Vertices& U, const ContentSink& sink);

// The vertex properties among x, y, z, nx, ny, nz whose integer type cannot hold new positions:
// write_ply_contents writes them as double.
std::vector<std::string> ply_widened_properties(const PlyData& data);

}  // namespace cubist
