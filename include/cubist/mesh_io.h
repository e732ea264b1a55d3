// Reading and writing OBJ, OFF, PLY, STL and glTF (.gltf, .glb) meshes. An OBJ is kept line by line (and a PLY or an
// STL with everything it holds) so that writing it back changes only what the solver changed:
// positions, and the normals that depend on them.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cubist/mesh.h"

namespace cubist {

struct ObjData;   // obj_io.h: an OBJ's lines, kept for writing it back line for line
struct PlyData;   // ply_io.h: a PLY's elements and properties as read
struct StlData;   // stl_io.h: an STL's encoding, header and attribute words
struct GltfData;  // gltf_io.h: the whole glTF model, and where its position accessors are

// Every format of the registry (src/io/mesh_formats.cpp). `generated`: a mesh a generator or a
// caller made, read from no file and so with nothing of a file's own to keep.
enum class MeshFormat { obj, off, ply, stl, gltf, glb, generated };

// What a format is and what a file of it holds.
struct MeshFormatInfo {
  MeshFormat format;
  const char* name;                     // "obj", "glb", ...: as Python's MeshFile.format says it
  std::vector<std::string> extensions;  // with the dot, lower case; empty for `generated`
  const char* description;              // for help texts: "Wavefront OBJ"
  MeshFormat family;                    // formats of one data model (glTF's two encodings) share one
  bool holds_attributes;                // per-vertex colours, texture coordinates and normals
  bool texcoords_per_vertex;            // one texture coordinate a vertex: an OBJ's UV seams are split
  bool holds_polygons;                  // polygons of more than three corners
};

const MeshFormatInfo& format_info(MeshFormat format);
// The formats read and written as files, in the registry's order (`generated` is not one).
std::vector<MeshFormat> file_formats();
// The file formats' extensions for a help text: ".obj, .off, .ply, .stl, .gltf or .glb".
std::string file_format_list();

// The format named by a path's extension (case-insensitive); throws InputError for others.
MeshFormat format_from_extension(const std::string& path);

struct MeshFile {
  std::string path;
  MeshFormat format = MeshFormat::generated;
  Vertices V;                        // positions as read
  std::vector<int> polygon_offsets;  // polygon p has corners [offsets[p], offsets[p+1])
  std::vector<int> polygon_corners;  // 0-based vertex index of each corner
  Faces F;                           // fan triangulation of the polygons, for the solver

  // What every format reader gives in one form, so that a file of another format gets it too:
  // per-vertex colours in [0, 1] (OBJ `v x y z r g b`, PLY red/green/blue, glTF COLOR_0) and
  // texture coordinates (OBJ `vt`, PLY s/t or u/v, glTF TEXCOORD_0), #V rows each or empty
  // where a vertex lacks them; and whether the file has normals (written recomputed from the new
  // positions wherever the target holds normals).
  Vertices colours;
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> texcoords;
  bool texcoords_at_seams = false;  // there are texture coordinates, but not one per vertex
  // An OBJ whose texture coordinates are not one per vertex (UV seams): its `vt` table and each
  // polygon corner's entry in it (-1: none), so that a file of a per-vertex format gets a vertex
  // per distinct (vertex, texture coordinate) corner, as every exporter writes them.
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> texcoord_table;
  std::vector<int> corner_texcoord;
  // A mesh split at its seams: per vertex, the vertex of the file it is a copy of (empty
  // otherwise), so that normals are recomputed across the seams as over one surface.
  std::vector<int> seam_copy_of;
  bool normals = false;

  // Per-vertex values by name: PLY vertex properties (x, red, quality, ...), and for an OBJ with
  // vertex colours "red", "green", "blue".
  std::map<std::string, Eigen::VectorXd> vertex_attributes;
  std::shared_ptr<const ObjData> obj;    // OBJ only: every line, kept for writing back
  std::shared_ptr<const PlyData> ply;    // PLY only: every element, kept for writing back
  std::shared_ptr<const StlData> stl;    // STL only: binary or ASCII, header, attribute words
  std::shared_ptr<const GltfData> gltf;  // glTF only: the model, kept for writing back

  int polygon_count() const { return static_cast<int>(polygon_offsets.size()) - 1; }
};

// Throws InputError naming the file (and the line, where there is one) for anything it cannot
// read: a missing file, a malformed line, an index out of range, a face with fewer than three
// corners, a non-finite coordinate, no faces at all.
MeshFile read_mesh(const std::string& path);

struct ReadOptions {
  // glTF: only the meshes of this name are read (and written back changed; the rest of the
  // file is kept as it was); empty: every mesh. InputError, naming the meshes there are, when
  // none has the name.
  std::string gltf_mesh;
};
MeshFile read_mesh(const std::string& path, const ReadOptions& options);
// The triangles read_mesh gives a file in F: each polygon fanned from its first corner. For
// a caller that lets F go while it has the mesh elsewhere and wants it back (the command line
// through the iterations: 24 MB at a million vertices).
Faces fan_triangles(const MeshFile& mesh);

// Writes `source` with positions U to `path` in the format of its extension. An OBJ source
// written as OBJ keeps every line but `v` and `vn`; vertex normals are recomputed from U as the
// area-weighted normals of the polygons whose corners use them. Every file is put in place whole
// (src/io/atomic_file.h), so `path` is either untouched or complete.
void write_mesh(const std::string& path, const MeshFile& source, const Vertices& U);

// Every file `source` was read from: its path and, for a glTF, the buffer files it names.
std::vector<std::string> files_read(const MeshFile& source);

// Every file write_mesh(path, ...) may write: `path` and, for a .gltf, the buffer files beside it.
std::vector<std::string> files_written(const std::string& path);

// What of `source` a file of format `target` written by write_mesh does not hold (texture
// coordinates, normals, materials, groups, vertex properties by name, other PLY elements, STL
// attribute words, polygons that STL splits into triangles): empty when nothing is lost.
// With `rewritten` the target is a new file of positions, faces and the attributes every format
// reads alike (colours, texture coordinates, normals), as `cubist subdivide` writes it: the
// source's own format then loses its other data too.
std::vector<std::string> lost_in_conversion(const MeshFile& source, MeshFormat target,
                                            bool rewritten = false);

// A mesh with only vertices and triangles, as a generator makes it.
MeshFile make_mesh_file(const Vertices& V, const Faces& F);

}  // namespace cubist
