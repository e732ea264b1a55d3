// glTF's two encodings, .gltf (JSON beside its buffer files) and .glb (one binary file), as
// formats of the registry: one data model, read and written by gltf_read.cpp and gltf_write.cpp.
#include <string>
#include <vector>

#include "io/gltf_io.h"
#include "io/mesh_formats.h"
#include "io/text_reader.h"

namespace cubist {

namespace {

void read_gltf_file(const std::string& path, const ReadOptions& options, MeshFile& mesh) {
  check_regular_file(path);
  read_gltf(path, mesh, options.gltf_mesh);
}

// Tangents are lost even by a glTF target: they would be stale once the positions move.
void lost_from_gltf_file(const MeshFile& source, const MeshFormatInfo& target, bool same_family,
                         std::vector<std::string>& lost) {
  if (!source.gltf) return;
  if (source.gltf->tangents && target.family == MeshFormat::gltf)
    lost.push_back("tangents (stale once stylized: recompute them)");
  if (!same_family) lost_from_gltf(*source.gltf, lost);
}

std::vector<std::string> buffer_files_read(const MeshFile& source) {
  return source.gltf ? source.gltf->buffer_files : std::vector<std::string>{};
}

}  // namespace

extern const MeshFormatCodec gltf_format{
    .info = {MeshFormat::gltf, "gltf", {".gltf"}, "glTF 2.0, JSON with its buffers", MeshFormat::gltf, true, true, false},
    .read = read_gltf_file,
    .write = write_gltf,
    .lost = lost_from_gltf_file,
    .more_files_read = buffer_files_read,
    .more_files_written = gltf_buffer_names};

extern const MeshFormatCodec glb_format{
    .info = {MeshFormat::glb, "glb", {".glb"}, "glTF 2.0, binary", MeshFormat::gltf, true, true, false},
    .read = read_gltf_file,
    .write = write_gltf,
    .lost = lost_from_gltf_file,
    .more_files_read = buffer_files_read};

}  // namespace cubist
