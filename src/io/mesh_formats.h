// The registry of mesh formats: each format's file defines one MeshFormatCodec (what the format
// is, how it is read and written, what of a file of it another format loses), and
// mesh_formats.cpp lists them. read_mesh, write_mesh, lost_in_conversion and the help texts go
// through it; adding a format is its file, its MeshFormat value and its line in the list.
#pragma once

#include <string>
#include <vector>

#include "cubist/mesh_io.h"

namespace cubist {

struct MeshFormatCodec {
  MeshFormatInfo info;
  // Fills `mesh` (path and format already set) from the file: V, the polygons, the attributes
  // every format reads alike and the format's own data; not the triangulation. Throws
  // InputError naming the file, and the line where there is one.
  void (*read)(const std::string& path, const ReadOptions& options, MeshFile& mesh) = nullptr;
  // Writes `source` with positions U to `path`, whole or not at all.
  void (*write)(const std::string& path, const MeshFile& source, const Vertices& U) = nullptr;
  // What of a source read in this format a file of `target` lacks: its own data (an OBJ's
  // groups, a PLY's other elements, ...). `same_family`: the target keeps the source's own form.
  void (*lost)(const MeshFile& source, const MeshFormatInfo& target, bool same_family,
               std::vector<std::string>& lost) = nullptr;
  // Files besides `path` that reading `source` took, or that writing `path` may write.
  std::vector<std::string> (*more_files_read)(const MeshFile& source) = nullptr;
  std::vector<std::string> (*more_files_written)(const std::string& path) = nullptr;
};

const MeshFormatCodec& codec_of(MeshFormat format);
// The codec of a path's extension; throws InputError naming the path and the extensions there are.
const MeshFormatCodec& codec_for_path(const std::string& path);

}  // namespace cubist
