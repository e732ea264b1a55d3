// STL, ASCII and binary: the format of 3D printing. Every triangle has its own three vertices,
// so an STL is a triangle soup that welding (weld.h) makes one surface again. Internal to the
// library: read_mesh and write_mesh call these.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cubist/mesh.h"

namespace cubist {

struct MeshFile;

// What an STL holds besides its triangles, kept for writing it back.
struct StlData {
  bool binary = true;
  std::string header;                // binary: the 80-byte header
  std::vector<uint16_t> attributes;  // binary: each triangle's attribute word (colour, in some tools)
  std::string name;                  // ASCII: the solid's name
};

// Fills V (three vertices a triangle, in the file's order), the polygons and mesh.stl. Binary
// when the size is exactly 84 + 50 times the header's triangle count, else ASCII; throws
// InputError naming the file (and line) otherwise.
void read_stl(const std::string& path, MeshFile& mesh);

// The STL bytes of `source`'s triangles with positions U and normals recomputed from them:
// ASCII when the source was an ASCII STL, else binary (keeping a binary source's header and
// attribute words).
std::string stl_bytes(const MeshFile& source, const Vertices& U);

}  // namespace cubist
