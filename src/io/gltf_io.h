// glTF 2.0, as .gltf (JSON with its buffers) or .glb, through tinygltf (Debian: libtinygltf-dev).
// Every triangle primitive of the file is one mesh for the solve, in world space (the node
// transforms applied); writing back puts the new positions into the primitives' own position
// accessors in their own frames, recomputes their normals, drops tangents (they would be stale)
// and keeps everything else: nodes, materials, textures, UVs, skins, animations, extras.
// Internal to the library: read_mesh and write_mesh call these.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <tiny_gltf.h>

#include "cubist/mesh.h"

namespace cubist {

struct MeshFile;

// One position accessor of the file as a run of the mesh's vertices.
struct GltfSpan {
  int accessor = -1;     // the POSITION accessor
  int first_vertex = 0;  // its vertices are mesh rows [first_vertex, first_vertex + count)
  int count = 0;
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();  // of the node the mesh is first drawn by
  std::vector<int> normal_accessors;                    // NORMAL accessors of primitives that use this one
};

struct GltfData {
  tinygltf::Model model;
  std::vector<GltfSpan> spans;
  std::vector<int> meshes;  // the meshes read: all, or those `--mesh` named
  bool tangents = false;    // a primitive of theirs has TANGENT, which writing drops
  std::vector<std::string> buffer_files;  // the files its buffers were read from
};

// How much a node transform can stretch rounding errors when it is undone: the ratio of the
// largest to the smallest singular value of its linear part (infinite for a singular one). The
// reader refuses transforms over 1e8.
double transform_condition(const Eigen::Matrix4d& world);

// Fills V, the triangles and mesh.gltf; throws InputError naming the file and what is wrong
// (a missing buffer, an accessor out of its buffer, a primitive that is not triangles, ...).
// Only the meshes named `only` where that is not empty.
void read_gltf(const std::string& path, MeshFile& mesh, const std::string& only = {});

// What a file of another format does not get of `data` (UVs, materials, node transforms, ...).
void lost_from_gltf(const GltfData& data, std::vector<std::string>& lost);

// Writes `source` with positions U as `path` (.gltf with its one buffer beside it, or .glb), each
// file whole or not at all, and a .gltf and its buffer as a pair (the buffer under whichever of
// gltf_buffer_names the old file there does not use, the old one removed after): into the
// source's own glTF when it was one, else a new glTF of one mesh. Image files a .gltf refers to
// are referred to from the new folder.
void write_gltf(const std::string& path, const MeshFile& source, const Vertices& U);

// The files beside a .gltf that writing it may create: OUT.bin and OUT.1.bin.
std::vector<std::string> gltf_buffer_names(const std::string& gltf_path);

}  // namespace cubist
