#include "cubist/mesh_io.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <filesystem>

#include "io/atomic_file.h"
#include "cubist/error.h"
#include "io/gltf_io.h"
#include "io/obj_io.h"
#include "io/ply_io.h"
#include "io/stl_io.h"
#include "io/text_reader.h"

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
  split.F = triangulate(split.polygon_offsets, split.polygon_corners);
  split.texcoords_at_seams = false;
  split.corner_texcoord.clear();
  split.seam_copy_of = std::move(copy_of);
  return split;
}

// OFF, with the COFF/NOFF/CNOFF variants whose extra vertex values are ignored.
MeshFile read_off(const std::string& path) {
  const TextReader reader(path);
  MeshFile mesh;
  mesh.path = path;
  mesh.format = MeshFormat::off;
  const std::vector<std::string> lines = split_lines(read_whole_file(path));
  // The data lines, without comments and blank lines, with their line numbers.
  std::vector<std::pair<int, std::vector<std::string_view>>> rows;
  for (size_t l = 0; l < lines.size(); ++l) {
    std::string_view text = lines[l];
    if (const size_t hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    auto tokens = tokens_of(text);
    if (!tokens.empty()) rows.emplace_back(static_cast<int>(l) + 1, std::move(tokens));
  }
  if (rows.empty()) reader.fail("empty file");
  size_t r = 0;
  auto header = rows[0].second;
  const std::string_view magic = header[0];
  if (magic != "OFF" && magic != "COFF" && magic != "NOFF" && magic != "CNOFF")
    reader.fail(rows[0].first, "not an OFF file (expected 'OFF', 'COFF', 'NOFF' or 'CNOFF', got '" +
                                   std::string(magic) + "')");
  std::vector<std::string_view> counts(header.begin() + 1, header.end());
  int counts_line = rows[0].first;
  if (counts.empty()) {
    if (rows.size() < 2) reader.fail("missing vertex and face counts");
    counts = rows[1].second;
    counts_line = rows[1].first;
    r = 2;
  } else {
    r = 1;
  }
  if (counts.size() < 2) reader.fail(counts_line, "expected vertex and face counts");
  const long n = reader.integer(counts[0], counts_line, "vertex count");
  const long m = reader.integer(counts[1], counts_line, "face count");
  if (n < 0 || m < 0) reader.fail(counts_line, "negative count");
  // Each compared alone first: n + m could wrap.
  const size_t available = rows.size() - r;
  if (static_cast<size_t>(n) > available || static_cast<size_t>(m) > available - static_cast<size_t>(n))
    reader.fail("the header promises " + std::to_string(n) + " vertices and " + std::to_string(m) +
                " faces, the file ends before that");
  mesh.V.resize(n, 3);
  for (long i = 0; i < n; ++i, ++r) {
    const auto& [line, tokens] = rows[r];
    if (tokens.size() < 3) reader.fail(line, "a vertex needs three coordinates");
    for (int c = 0; c < 3; ++c) mesh.V(i, c) = reader.number(tokens[c], line, "coordinate");
  }
  mesh.polygon_offsets.push_back(0);
  for (long f = 0; f < m; ++f, ++r) {
    const auto& [line, tokens] = rows[r];
    const long k = reader.integer(tokens[0], line, "corner count");
    if (k < 3) reader.fail(line, "a face needs at least 3 vertices, this one has " + std::to_string(k));
    if (static_cast<long>(tokens.size()) < k + 1) reader.fail(line, "face has fewer indices than its count");
    for (long c = 1; c <= k; ++c) {
      const long v = reader.integer(tokens[c], line, "vertex index");
      if (v < 0 || v >= n)
        reader.fail(line, "vertex index " + std::to_string(v) + " out of range (the file has " +
                              std::to_string(n) + " vertices)");
      mesh.polygon_corners.push_back(static_cast<int>(v));
    }
    mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
  }
  if (m == 0) reader.fail("no faces");
  return mesh;
}

std::string off_text(const MeshFile& mesh, const Vertices& U) {
  return "OFF\n" + std::to_string(U.rows()) + ' ' + std::to_string(mesh.polygon_count()) + " 0\n" +
         vertex_and_polygon_lines(mesh, U);
}

}  // namespace

std::string vertex_and_polygon_lines(const MeshFile& mesh, const Vertices& U, const Eigen::MatrixXd& more) {
  std::string out;
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (c > 0) out += ' ';
      append_number(out, U(i, c));
    }
    for (Eigen::Index c = 0; c < more.cols(); ++c) {
      out += ' ';
      append_number(out, more(i, c));
    }
    out += '\n';
  }
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    out += std::to_string(mesh.polygon_offsets[p + 1] - mesh.polygon_offsets[p]);
    for (int k = mesh.polygon_offsets[p]; k < mesh.polygon_offsets[p + 1]; ++k)
      out += ' ' + std::to_string(mesh.polygon_corners[k]);
    out += '\n';
  }
  return out;
}

MeshFormat format_from_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".stl") return MeshFormat::stl;
  if (ext == ".gltf") return MeshFormat::gltf;
  if (ext == ".glb") return MeshFormat::glb;
  throw InputError(path + ": unknown mesh format '" + ext +
                   "' (cubist reads and writes .obj, .off, .ply, .stl, .gltf and .glb)");
}

MeshFile read_mesh(const std::string& path) { return read_mesh(path, ReadOptions{}); }

MeshFile read_mesh(const std::string& path, const ReadOptions& options) {
  MeshFile mesh;
  switch (format_from_extension(path)) {
    case MeshFormat::obj:
      mesh = read_obj(path);
      break;
    case MeshFormat::off:
      mesh = read_off(path);
      break;
    case MeshFormat::ply:
      mesh.path = path;
      mesh.format = MeshFormat::ply;
      read_ply(path, mesh);
      break;
    case MeshFormat::stl:
      mesh.path = path;
      mesh.format = MeshFormat::stl;
      read_stl(path, mesh);
      break;
    case MeshFormat::gltf:
    case MeshFormat::glb:
      mesh.path = path;
      mesh.format = format_from_extension(path);
      check_regular_file(path);
      read_gltf(path, mesh, options.gltf_mesh);
      break;
  }
  mesh.F = triangulate(mesh.polygon_offsets, mesh.polygon_corners);
  return mesh;
}

std::vector<std::string> files_read(const MeshFile& source) {
  std::vector<std::string> files = {source.path};
  if (source.gltf) files.insert(files.end(), source.gltf->buffer_files.begin(), source.gltf->buffer_files.end());
  return files;
}

std::vector<std::string> files_written(const std::string& path) {
  std::vector<std::string> files = {path};
  if (format_from_extension(path) == MeshFormat::gltf) {
    const std::vector<std::string> buffers = gltf_buffer_names(path);
    files.insert(files.end(), buffers.begin(), buffers.end());
  }
  return files;
}

void write_mesh(const std::string& path, const MeshFile& source, const Vertices& U) {
  if (U.rows() != source.V.rows()) throw InternalError("positions do not match the mesh");
  if (!U.allFinite()) throw InternalError("refusing to write non-finite positions");
  const MeshFormat format = format_from_extension(path);
  // A per-vertex format from an OBJ with UV seams: a vertex per distinct (vertex, UV) corner.
  const bool splits = !source.corner_texcoord.empty() && !source.gltf &&
                      (format == MeshFormat::ply || format == MeshFormat::gltf || format == MeshFormat::glb);
  if (splits) {
    Vertices split_U;
    const MeshFile split = split_at_texture_seams(source, U, split_U);
    return format == MeshFormat::ply ? write_file_atomically(path, ply_bytes(split, split_U))
                                     : write_gltf(path, split, split_U);
  }
  if (format == MeshFormat::gltf || format == MeshFormat::glb) return write_gltf(path, source, U);
  if (format == MeshFormat::obj)
    return write_file_atomically(path, [&](const ContentSink& sink) { write_obj(source, U, sink); });
  write_file_atomically(path, format == MeshFormat::off   ? off_text(source, U)
                              : format == MeshFormat::stl ? stl_bytes(source, U)
                                                          : ply_bytes(source, U));
}

namespace {

bool is_gltf(MeshFormat format) { return format == MeshFormat::gltf || format == MeshFormat::glb; }

// OBJ, PLY and glTF hold per-vertex colours, texture coordinates and normals; OFF and STL none.
bool holds_attributes(MeshFormat format) {
  return format == MeshFormat::obj || format == MeshFormat::ply || is_gltf(format);
}

void lost_attributes(const MeshFile& source, MeshFormat target, std::vector<std::string>& lost) {
  const bool holds = holds_attributes(target);
  const bool split_at_seams = !source.corner_texcoord.empty() && target != MeshFormat::obj;
  if (source.texcoords_at_seams && holds && !split_at_seams)
    lost.push_back("texture coordinates (not one per vertex: UV seams)");
  else if ((source.texcoords.rows() > 0 || source.texcoords_at_seams) && !holds)
    lost.push_back("texture coordinates");
  if (source.normals && !holds) lost.push_back("normals");
  if (source.colours.rows() > 0 && !holds) lost.push_back("vertex colours");
}

void lost_from_obj(const MeshFile& source, std::vector<std::string>& lost) {
  bool materials = false, groups = false, lines = false;
  for (std::size_t l = 0; l < source.lines.size(); ++l) {
    const auto tokens = tokens_of(source.lines[l]);
    if (tokens.empty()) continue;
    materials |= tokens[0] == "mtllib" || tokens[0] == "usemtl";
    groups |= tokens[0] == "g" || tokens[0] == "o";
    lines |= tokens[0] == "l";
  }
  if (materials) lost.push_back("materials");
  if (groups) lost.push_back("groups");
  if (lines) lost.push_back("line elements");
}

void lost_from_ply(const MeshFile& source, MeshFormat target, std::vector<std::string>& lost) {
  const PlyData& data = *source.ply;
  // The properties that became the neutral attributes go where the target holds those.
  const bool holds = holds_attributes(target);
  auto carried = [&](const std::string& name) {
    if (name == "x" || name == "y" || name == "z") return true;
    if (name == "nx" || name == "ny" || name == "nz") return holds && source.normals;
    if (name == "red" || name == "green" || name == "blue") return holds && source.colours.rows() > 0;
    for (const char* uv : {"s", "t", "u", "v", "texture_u", "texture_v", "texture_s", "texture_t"})
      if (name == uv) return holds && source.texcoords.rows() > 0;
    return false;
  };
  std::string properties;
  for (const PlyProperty& property : data.elements[data.vertex_element].properties)
    if (!carried(property.name)) properties += (properties.empty() ? "" : ", ") + property.name;
  if (!properties.empty()) lost.push_back("vertex properties " + properties);
  std::string elements;
  for (const PlyElement& element : data.elements)
    if (element.name != "vertex" && element.name != "face")
      elements += (elements.empty() ? "" : ", ") + element.name;
  for (const PlyElement& element : data.elements)
    if (element.name == "face" && element.properties.size() > 1) lost.push_back("face properties");
  if (!elements.empty()) lost.push_back("elements " + elements);
}

}  // namespace

std::vector<std::string> lost_in_conversion(const MeshFile& source, MeshFormat target, bool rewritten) {
  std::vector<std::string> lost;
  if (source.gltf && source.gltf->tangents && is_gltf(target))
    lost.push_back("tangents (stale once stylized: recompute them)");
  if (!rewritten && (target == source.format || (is_gltf(target) && is_gltf(source.format)))) return lost;
  lost_attributes(source, target, lost);
  if (source.gltf) lost_from_gltf(*source.gltf, lost);
  if (source.format == MeshFormat::obj) lost_from_obj(source, lost);
  if (source.ply && source.ply->vertex_element >= 0) lost_from_ply(source, target, lost);
  if (source.stl && std::any_of(source.stl->attributes.begin(), source.stl->attributes.end(),
                                [](uint16_t word) { return word != 0; }))
    lost.push_back("STL attribute words (colours, in some tools)");
  if (target == MeshFormat::stl && source.F.rows() > source.polygon_count())
    lost.push_back("polygons (split into triangles)");
  return lost;
}

MeshFile make_mesh_file(const Vertices& V, const Faces& F) {
  MeshFile mesh;
  mesh.format = MeshFormat::off;  // no OBJ lines to keep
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