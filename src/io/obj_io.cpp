#include "io/obj_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "io/atomic_file.h"
#include "io/mesh_formats.h"
#include "io/text_reader.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

namespace {

// Resolves a 1-based or negative (relative) OBJ index against `count` elements so far.
long resolve_index(long index, long count) { return index < 0 ? count + index : index - 1; }

// Area-weighted normals of the polygons (Newell's method) summed into the normals their corners
// name; a normal no corner names is written as it was read.
Vertices recomputed_normals(const MeshFile& mesh, const ObjData& obj, const Vertices& U) {
  Vertices N = Vertices::Zero(obj.normal_count, 3);
  if (obj.corner_normal.empty()) return N;
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    Eigen::RowVector3d area_normal = Eigen::RowVector3d::Zero();
    const int begin = mesh.polygon_offsets[p], end = mesh.polygon_offsets[p + 1];
    for (int k = begin; k < end; ++k) {
      const int next = k + 1 < end ? k + 1 : begin;
      area_normal += U.row(mesh.polygon_corners[k]).cross(U.row(mesh.polygon_corners[next]));
    }
    for (int k = begin; k < end; ++k)
      if (obj.corner_normal[k] >= 0) N.row(obj.corner_normal[k]) += area_normal;
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double length = N.row(i).norm();
    if (length > 0.0) N.row(i) /= length;
  }
  return N;
}

// "f v v v" or "f v//n v//n v//n" (1-based), as the polygon's corners have normals or not.
void face_text(std::string& out, const MeshFile& mesh, const ObjData& obj, int polygon) {
  out += 'f';
  char digits[16];
  auto append_index = [&](int zero_based) {
    const auto end = std::to_chars(digits, digits + sizeof digits, zero_based + 1).ptr;
    out.append(digits, end);
  };
  for (int k = mesh.polygon_offsets[polygon]; k < mesh.polygon_offsets[polygon + 1]; ++k) {
    out += ' ';
    append_index(mesh.polygon_corners[k]);
    if (!obj.corner_normal.empty() && obj.corner_normal[k] >= 0) {
      out += "//";
      append_index(obj.corner_normal[k]);
    }
  }
}

std::vector<bool> named_normals(const ObjData& obj) {
  std::vector<bool> named(obj.normal_count, false);
  for (int k : obj.corner_normal)
    if (k >= 0) named[k] = true;
  return named;
}

// The text of a `vn` line that a corner names is never written (its normal is recomputed), so
// it is not kept either; at 643k vertices with one normal each that is 26 MB.
void drop_named_normal_text(ObjData& obj) {
  if (obj.corner_normal.empty()) return;
  const std::vector<bool> named = named_normals(obj);
  TextLines kept;
  kept.reserve(obj.lines.size(), obj.lines.characters());
  int normal = 0;
  for (size_t l = 0; l < obj.lines.size(); ++l)
    kept.push_back(obj.line_kind[l] == ObjData::Line::normal && named[normal++] ? std::string_view() : obj.lines[l]);
  obj.lines = std::move(kept);
}

// An OBJ's texture coordinates are per corner; other formats hold one per vertex, which they
// are when every corner of a vertex names the same coordinates (no UV seam through it).
void per_vertex_texcoords(MeshFile& mesh, const std::vector<double>& uv,
                          const std::vector<long>& corner_texcoord) {
  if (uv.empty()) return;
  const Eigen::Index n = mesh.V.rows();
  mesh.texcoords.setConstant(n, 2, std::nan(""));
  std::vector<bool> cornered(n, false);
  for (const int v : mesh.polygon_corners) cornered[v] = true;
  for (Eigen::Index v = 0; v < n; ++v)
    if (!cornered[v]) mesh.texcoords.row(v).setZero();  // no face uses it: nothing to look up
  for (size_t k = 0; k < corner_texcoord.size(); ++k) {
    const long t = corner_texcoord[k];
    const int v = mesh.polygon_corners[k];
    if (t < 0) {
      mesh.texcoords_at_seams = true;  // a corner without: not every vertex has one
      continue;
    }
    const Eigen::RowVector2d value(uv[2 * t], uv[2 * t + 1]);
    if (std::isnan(mesh.texcoords(v, 0)))
      mesh.texcoords.row(v) = value;
    else if (mesh.texcoords.row(v) != value)
      mesh.texcoords_at_seams = true;
  }
  if (mesh.texcoords_at_seams || mesh.texcoords.hasNaN()) {
    mesh.texcoords_at_seams = true;
    mesh.texcoords.resize(0, 2);
    mesh.texcoord_table = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(
        uv.data(), static_cast<Eigen::Index>(uv.size() / 2), 2);
    mesh.corner_texcoord.assign(corner_texcoord.begin(), corner_texcoord.end());
  }
}

// An OBJ of what another format gave: positions with their colours (`v x y z r g b`), one
// texture coordinate and one normal (recomputed) per vertex where the source had them.
void write_converted_obj(const MeshFile& mesh, const Vertices& U, const ContentSink& sink) {
  const bool colours = mesh.colours.rows() == U.rows(), texcoords = mesh.texcoords.rows() == U.rows();
  PieceBuffer pieces(sink);
  std::string& out = pieces.text;
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    append_xyz(out, "v", U.row(i));
    if (colours)
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        append_number(out, mesh.colours(i, c));
      }
    out += '\n';
    pieces.pass_on();
  }
  for (Eigen::Index i = 0; texcoords && i < U.rows(); ++i) {
    out += "vt ";
    append_number(out, mesh.texcoords(i, 0));
    out += ' ';
    append_number(out, mesh.texcoords(i, 1));
    out += '\n';
    pieces.pass_on();
  }
  if (mesh.normals) {
    const Vertices N = area_weighted_vertex_normals(U, mesh.F);
    for (Eigen::Index i = 0; i < U.rows(); ++i) {
      append_xyz(out, "vn", N.row(i));
      out += '\n';
      pieces.pass_on();
    }
  }
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    out += 'f';
    for (int k = mesh.polygon_offsets[p]; k < mesh.polygon_offsets[p + 1]; ++k) {
      const std::string index = std::to_string(mesh.polygon_corners[k] + 1);
      out += ' ' + index;
      if (texcoords) out += '/' + index;
      if (mesh.normals) out += (texcoords ? "/" : "//") + index;
    }
    out += '\n';
    pieces.pass_on();
  }
  pieces.finish();
}

// The corners of one 'f' line (v, v/vt, v//vn or v/vt/vn), each index resolved and checked
// against what the file has defined so far.
void read_face(const TextReader& reader, const std::vector<std::string_view>& tokens, int line,
               long vertex_count, long texcoord_count, MeshFile& mesh, ObjData& obj,
               std::vector<long>& corner_texcoord) {
  for (size_t c = 1; c < tokens.size(); ++c) {
    const std::string_view corner = tokens[c];
    const size_t slash = corner.find('/');
    const long v = reader.integer(corner.substr(0, slash), line, "vertex index");
    if (v == 0) reader.fail(line, "vertex index 0 (OBJ indices start at 1)");
    const long resolved = resolve_index(v, vertex_count);
    if (resolved < 0 || resolved > std::numeric_limits<int>::max())  // before any narrowing
      reader.fail(line, "vertex index " + std::string(corner.substr(0, slash)) + " out of range (" +
                            std::to_string(vertex_count) + " vertices so far)");
    mesh.polygon_corners.push_back(static_cast<int>(resolved));
    long normal = -1, texcoord = -1;
    if (slash != std::string_view::npos) {
      const std::string_view rest = corner.substr(slash + 1);
      const size_t slash2 = rest.find('/');
      const std::string_view vt = rest.substr(0, slash2);
      if (!vt.empty()) {
        texcoord = resolve_index(reader.integer(vt, line, "texture index"), texcoord_count);
        if (texcoord < 0 || texcoord >= texcoord_count)
          reader.fail(line, "texture coordinate index " + std::string(vt) + " out of range (" +
                                std::to_string(texcoord_count) + " so far)");
      }
      if (slash2 != std::string_view::npos) {
        const std::string_view vn = rest.substr(slash2 + 1);
        normal = resolve_index(reader.integer(vn, line, "normal index"), obj.normal_count);
        if (normal < 0 || normal >= obj.normal_count)
          reader.fail(line, "normal index " + std::string(vn) + " out of range (" +
                                std::to_string(obj.normal_count) + " so far)");
      }
    }
    if (normal >= 0 || !obj.corner_normal.empty()) {  // -1 for the corners before the first
      obj.corner_normal.resize(mesh.polygon_corners.size() - 1, -1);
      obj.corner_normal.push_back(static_cast<int>(normal));
    }
    corner_texcoord.push_back(texcoord);
  }
}

void read_obj(const std::string& path, const ReadOptions&, MeshFile& mesh) {
  const TextReader reader(path);
  auto kept = std::make_shared<ObjData>();
  ObjData& obj = *kept;
  const std::string file = read_whole_file(path);
  const std::vector<std::string_view> lines = line_views(file);
  std::vector<double> xyz, rgb, uv;
  std::vector<long> corner_texcoord;  // per polygon corner, -1 for none
  bool all_coloured = true;
  std::vector<int> polygon_line;  // for error messages found after the whole file is read
  long texcoord_count = 0;
  std::string face_scratch;
  std::vector<std::string_view> tokens;
  mesh.polygon_offsets.push_back(0);
  obj.line_kind.assign(lines.size(), ObjData::Line::other);
  obj.lines.reserve(lines.size(), 0);
  for (size_t l = 0; l < lines.size(); ++l) {
    const int line = static_cast<int>(l) + 1;
    std::string_view text = lines[l];
    if (const size_t hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    split_tokens(text, tokens);
    const bool face = !tokens.empty() && tokens[0] == "f";  // its text comes once it is read
    if (!face) obj.lines.push_back(!tokens.empty() && tokens[0] == "v" ? std::string_view() : lines[l]);
    if (tokens.empty()) continue;
    if (text.back() == '\\') reader.fail(line, "line continuation ('\\') is not supported");
    const std::string_view keyword = tokens[0];
    if (keyword == "v") {
      if (tokens.size() < 4) reader.fail(line, "a vertex needs three coordinates");
      for (int c = 1; c <= 3; ++c) xyz.push_back(reader.number(tokens[c], line, "coordinate"));
      for (size_t c = 4; c < tokens.size(); ++c) reader.number(tokens[c], line, "vertex value");
      if (tokens.size() == 7)
        for (int c = 4; c <= 6; ++c) rgb.push_back(reader.number(tokens[c], line, "colour"));
      else
        all_coloured = false;
      const size_t tail = tokens[3].data() + tokens[3].size() - lines[l].data();
      obj.line_kind[l] = ObjData::Line::vertex;
      obj.vertex_tail.push_back(lines[l].substr(tail));
    } else if (keyword == "vn") {
      if (tokens.size() < 4) reader.fail(line, "a normal needs three coordinates");
      obj.line_kind[l] = ObjData::Line::normal;
      ++obj.normal_count;
    } else if (keyword == "vt") {
      if (tokens.size() < 2) reader.fail(line, "a texture coordinate needs a value");
      uv.push_back(reader.number(tokens[1], line, "texture coordinate"));
      uv.push_back(tokens.size() > 2 ? reader.number(tokens[2], line, "texture coordinate") : 0.0);
      ++texcoord_count;
    } else if (keyword == "f") {
      if (tokens.size() < 4)
        reader.fail(line,
                    "a face needs at least 3 vertices, this one has " + std::to_string(tokens.size() - 1));
      read_face(reader, tokens, line, static_cast<long>(xyz.size() / 3), texcoord_count, mesh, obj,
                corner_texcoord);
      mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
      polygon_line.push_back(line);
      // A face that face_text() writes again to the byte is not kept as text: in a large mesh
      // the `f` lines are most of what is kept (at 643k vertices 39 MB).
      const int polygon = mesh.polygon_count() - 1;
      const auto corners = static_cast<std::ptrdiff_t>(tokens.size()) - 1;
      bool regenerated =
          std::all_of(corner_texcoord.end() - corners, corner_texcoord.end(), [](long t) { return t < 0; });
      if (regenerated) {
        face_scratch.clear();
        face_text(face_scratch, mesh, obj, polygon);
        regenerated = face_scratch == lines[l];
      }
      obj.lines.push_back(regenerated ? std::string_view() : lines[l]);
      obj.line_kind[l] = ObjData::Line::face;
    }
    // Everything else (groups, materials, lines, smoothing groups...) is kept as text.
  }
  const int n = static_cast<int>(xyz.size() / 3);
  for (int p = 0; p < mesh.polygon_count(); ++p)
    for (int k = mesh.polygon_offsets[p]; k < mesh.polygon_offsets[p + 1]; ++k)
      if (mesh.polygon_corners[k] < 0 || mesh.polygon_corners[k] >= n)
        reader.fail(polygon_line[p],
                    "vertex index out of range (the file has " + std::to_string(n) + " vertices)");
  if (mesh.polygon_count() == 0) reader.fail("no faces");
  mesh.V = Eigen::Map<const Vertices>(xyz.data(), n, 3);
  mesh.normals = obj.normal_count > 0;
  drop_named_normal_text(obj);
  per_vertex_texcoords(mesh, uv, corner_texcoord);
  if (all_coloured && n > 0) {
    mesh.colours = Eigen::Map<const Vertices>(rgb.data(), n, 3);
    mesh.vertex_attributes["red"] = mesh.colours.col(0);
    mesh.vertex_attributes["green"] = mesh.colours.col(1);
    mesh.vertex_attributes["blue"] = mesh.colours.col(2);
  }
  mesh.obj = std::move(kept);
}

// Line for line as it was read, positions and the normals corners name recomputed.
void write_obj_lines(const MeshFile& mesh, const ObjData& obj, const Vertices& U, const ContentSink& sink) {
  const Vertices N = recomputed_normals(mesh, obj, U);
  const std::vector<bool> named = named_normals(obj);
  PieceBuffer pieces(sink);
  std::string& out = pieces.text;
  int vertex = 0, normal = 0, polygon = 0;
  for (size_t l = 0; l < obj.lines.size(); ++l) {
    if (obj.line_kind[l] == ObjData::Line::face) {
      if (obj.lines[l].empty())
        face_text(out, mesh, obj, polygon);
      else
        out += obj.lines[l];
      ++polygon;
    } else if (obj.line_kind[l] == ObjData::Line::vertex) {
      append_xyz(out, "v", U.row(vertex));
      out += obj.vertex_tail[vertex++];
    } else if (obj.line_kind[l] == ObjData::Line::normal && named[normal++]) {
      append_xyz(out, "vn", N.row(normal - 1));
    } else {
      out += obj.lines[l];
    }
    out += '\n';
    pieces.pass_on();
  }
  pieces.finish();
}

// Written back line for line when read from OBJ, else from the vertices and polygons.
void write_obj(const std::string& path, const MeshFile& source, const Vertices& U) {
  write_file_atomically(path, [&](const ContentSink& sink) {
    if (source.obj)
      write_obj_lines(source, *source.obj, U, sink);
    else
      write_converted_obj(source, U, sink);
  });
}

// The statements with no counterpart in other formats.
void lost_from_obj(const MeshFile& source, const MeshFormatInfo&, bool same_family, std::vector<std::string>& lost) {
  if (same_family || !source.obj) return;
  bool materials = false, groups = false, lines = false;
  std::vector<std::string_view> tokens;
  for (std::size_t l = 0; l < source.obj->lines.size(); ++l) {
    split_tokens(source.obj->lines[l], tokens);
    if (tokens.empty()) continue;
    materials |= tokens[0] == "mtllib" || tokens[0] == "usemtl";
    groups |= tokens[0] == "g" || tokens[0] == "o";
    lines |= tokens[0] == "l";
  }
  if (materials) lost.push_back("materials");
  if (groups) lost.push_back("groups");
  if (lines) lost.push_back("line elements");
}

}  // namespace

std::vector<std::string> obj_material_libraries(const ObjData& data) {
  std::vector<std::string> names;
  std::vector<std::string_view> tokens;
  for (std::size_t l = 0; l < data.lines.size(); ++l) {
    const std::string_view line = data.lines[l];
    split_tokens(line.substr(0, line.find('#')), tokens);
    if (tokens.empty() || tokens[0] != "mtllib") continue;
    for (std::size_t k = 1; k < tokens.size(); ++k) names.emplace_back(tokens[k]);
  }
  return names;
}

extern const MeshFormatCodec obj_format{
    .info = {MeshFormat::obj, "obj", {".obj"}, "Wavefront OBJ", MeshFormat::obj, true, false, true},
    .read = read_obj,
    .write = write_obj,
    .lost = lost_from_obj};

}  // namespace cubist
