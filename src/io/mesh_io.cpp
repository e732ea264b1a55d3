#include "cubist/mesh_io.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "cubist/error.h"
#include "io/mesh_formats.h"

namespace cubist {

namespace {

// Fan triangulation from each polygon's first corner.
Faces triangulate(const std::vector<int>& offsets, const std::vector<int>& corners) {
  Eigen::Index count = 0;
  for (size_t p = 0; p + 1 < offsets.size(); ++p) count += offsets[p + 1] - offsets[p] - 2;
  Faces F(count, 3);
  Eigen::Index t = 0;
  for (size_t p = 0; p + 1 < offsets.size(); ++p)
    for (int k = offsets[p] + 1; k + 1 < offsets[p + 1]; ++k, ++t)
      F.row(t) << corners[offsets[p]], corners[k], corners[k + 1];
  return F;
}

// `source` with a vertex per distinct (vertex, texture coordinate) corner, as exporters write a
// per-vertex format: vertex v's first such corner keeps index v, further ones are appended;
// `split_U` gets every copy its vertex's position (the seam stays closed) and normals are
// recomputed across the copies. Corners without a texture coordinate get (0, 0).
MeshFile split_at_texture_seams(const MeshFile& source, const Vertices& U, Vertices& split_U) {
  MeshFile split = source;
  const Eigen::Index n = source.V.rows();
  std::vector<int> first_texcoord(static_cast<size_t>(n), -2);  // -2: no corner yet
  std::vector<int> copy_of(static_cast<size_t>(n));
  std::iota(copy_of.begin(), copy_of.end(), 0);
  std::vector<int> extra_texcoord;
  // Corners in order; a (vertex, texcoord) pair not seen before becomes a vertex. The lookup of
  // the extra copies is a hash of the pair (a mesh has about as many as its seams' corners).
  std::unordered_map<std::uint64_t, int> copies;
  for (size_t k = 0; k < source.polygon_corners.size(); ++k) {
    const int v = source.polygon_corners[k], t = source.corner_texcoord[k];
    if (first_texcoord[v] == -2) first_texcoord[v] = t;
    if (t == first_texcoord[v]) continue;
    const std::uint64_t key = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) << 32 |
                              static_cast<std::uint32_t>(t);
    const auto [at, added] = copies.emplace(key, static_cast<int>(copy_of.size()));
    if (added) {
      copy_of.push_back(v);
      extra_texcoord.push_back(t);
    }
    split.polygon_corners[k] = at->second;
  }
  const auto count = static_cast<Eigen::Index>(copy_of.size());
  split_U.resize(count, 3);
  split.V.resize(count, 3);
  split.texcoords.resize(count, 2);
  const auto texcoord = [&](int t) {
    return t >= 0 ? Eigen::RowVector2d(source.texcoord_table.row(t)) : Eigen::RowVector2d::Zero();
  };
  for (Eigen::Index i = 0; i < count; ++i) {
    const int v = copy_of[static_cast<size_t>(i)];
    split_U.row(i) = U.row(v);
    split.V.row(i) = source.V.row(v);
    split.texcoords.row(i) = i < n ? texcoord(first_texcoord[v]) : texcoord(extra_texcoord[static_cast<size_t>(i - n)]);
  }
  if (source.colours.rows() == n) {
    split.colours.resize(count, 3);
    for (Eigen::Index i = 0; i < count; ++i) split.colours.row(i) = source.colours.row(copy_of[static_cast<size_t>(i)]);
  }
  for (auto& [name, values] : split.vertex_attributes) {
    Eigen::VectorXd copied(count);
    for (Eigen::Index i = 0; i < count; ++i) copied(i) = values(copy_of[static_cast<size_t>(i)]);
    values = std::move(copied);
  }
  split.F = fan_triangles(split);
  split.texcoords_at_seams = false;
  split.corner_texcoord.clear();
  split.seam_copy_of = std::move(copy_of);
  return split;
}

}  // namespace

MeshFile read_mesh(const std::string& path) { return read_mesh(path, ReadOptions{}); }

Faces fan_triangles(const MeshFile& mesh) { return triangulate(mesh.polygon_offsets, mesh.polygon_corners); }

MeshFile read_mesh(const std::string& path, const ReadOptions& options) {
  const MeshFormatCodec& codec = codec_for_path(path);
  MeshFile mesh;
  mesh.path = path;
  mesh.format = codec.info.format;
  codec.read(path, options, mesh);
  mesh.F = fan_triangles(mesh);
  return mesh;
}

std::vector<std::string> files_read(const MeshFile& source) {
  std::vector<std::string> files = {source.path};
  if (const auto more = codec_of(source.format).more_files_read) {
    const std::vector<std::string> beside = more(source);
    files.insert(files.end(), beside.begin(), beside.end());
  }
  return files;
}

std::vector<std::string> files_written(const std::string& path) {
  std::vector<std::string> files = {path};
  if (const auto more = codec_for_path(path).more_files_written) {
    const std::vector<std::string> beside = more(path);
    files.insert(files.end(), beside.begin(), beside.end());
  }
  return files;
}

namespace {

// An OBJ with UV seams written in a format of one texture coordinate a vertex is split at them.
bool splits_at_seams(const MeshFile& source, const MeshFormatInfo& target) {
  return !source.corner_texcoord.empty() && target.holds_attributes && target.texcoords_per_vertex;
}

}  // namespace

void write_mesh(const std::string& path, const MeshFile& source, const Vertices& U) {
  if (U.rows() != source.V.rows()) throw InternalError("positions do not match the mesh");
  if (!U.allFinite()) throw InternalError("refusing to write non-finite positions");
  const MeshFormatCodec& codec = codec_for_path(path);
  if (!splits_at_seams(source, codec.info)) return codec.write(path, source, U);
  Vertices split_U;
  const MeshFile split = split_at_texture_seams(source, U, split_U);
  codec.write(path, split, split_U);
}

namespace {

// What the attributes every format reads alike become in `target`.
void lost_attributes(const MeshFile& source, const MeshFormatInfo& target, std::vector<std::string>& lost) {
  const bool holds = target.holds_attributes;
  if (source.texcoords_at_seams && holds && !splits_at_seams(source, target))
    lost.push_back("texture coordinates (not one per vertex: UV seams)");
  else if ((source.texcoords.rows() > 0 || source.texcoords_at_seams) && !holds)
    lost.push_back("texture coordinates");
  if (source.normals && !holds) lost.push_back("normals");
  if (source.colours.rows() > 0 && !holds) lost.push_back("vertex colours");
}

}  // namespace

std::vector<std::string> lost_in_conversion(const MeshFile& source, MeshFormat target, bool rewritten) {
  const MeshFormatCodec& from = codec_of(source.format);
  const MeshFormatInfo& to = format_info(target);
  const bool same_family = !rewritten && from.info.family == to.family;
  std::vector<std::string> lost;
  if (!same_family) lost_attributes(source, to, lost);
  if (from.lost) from.lost(source, to, same_family, lost);
  if (!same_family && !to.holds_polygons && source.F.rows() > source.polygon_count())
    lost.push_back("polygons (split into triangles)");
  return lost;
}

MeshFile make_mesh_file(const Vertices& V, const Faces& F) {
  MeshFile mesh;
  mesh.format = MeshFormat::generated;
  mesh.V = V;
  mesh.F = F;
  mesh.polygon_offsets.push_back(0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      mesh.polygon_corners.push_back(F(f, k));
    }
    mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
  }
  return mesh;
}

}  // namespace cubist