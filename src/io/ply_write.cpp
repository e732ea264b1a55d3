// Writing PLY back in its own form: every element and property as read, positions and normals
// replaced.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "io/atomic_file.h"
#include "io/mesh_formats.h"
#include "io/off_io.h"
#include "io/ply_io.h"
#include "io/ply_types.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

using ply::kTypes;

namespace {

void write_scalar(std::string& out, double v, int type, bool big_endian) {
  char bytes[8];
  if (type == 6 && std::abs(v) > kTypes[6].highest)
    throw InputError("a position of " + std::to_string(v) + " does not fit the file's float coordinates");
  ply::scalar_bytes(v, type, bytes);
  char scratch[8];
  out.append(ply::host_order(bytes, kTypes[type].bytes, big_endian, scratch), kTypes[type].bytes);
}

void append_ascii(std::string& out, double v, int type) {
  char buffer[32];
  const auto result = kTypes[type].integer
                          ? std::to_chars(buffer, buffer + sizeof buffer, static_cast<long long>(v))
                          : std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}

// Area-weighted vertex normals of the polygons at positions U.
Vertices polygon_vertex_normals(const MeshFile& mesh, const Vertices& U) {
  Vertices N = Vertices::Zero(U.rows(), 3);
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    Eigen::RowVector3d area = Eigen::RowVector3d::Zero();
    const int begin = mesh.polygon_offsets[p], end = mesh.polygon_offsets[p + 1];
    for (int k = begin; k < end; ++k)
      area += U.row(mesh.polygon_corners[k]).cross(U.row(mesh.polygon_corners[k + 1 < end ? k + 1 : begin]));
    for (int k = begin; k < end; ++k) N.row(mesh.polygon_corners[k]) += area;
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i)
    if (N.row(i).norm() > 0.0) N.row(i).normalize();
  return N;
}

}  // namespace

namespace {

// An ASCII PLY of what another format gave: positions, and the normals (recomputed), colours and
// texture coordinates it had.
void write_plain_ply(const MeshFile& source, const Vertices& U, PieceBuffer& out) {
  out.text += "format ascii 1.0\ncomment written by cubist\nelement vertex " + std::to_string(U.rows()) +
              "\nproperty double x\nproperty double y\nproperty double z\n";
  const bool colours = source.colours.rows() == U.rows(), texcoords = source.texcoords.rows() == U.rows();
  Eigen::MatrixXd more(U.rows(), (source.normals ? 3 : 0) + (colours ? 3 : 0) + (texcoords ? 2 : 0));
  Eigen::Index column = 0;
  if (source.normals) {
    out.text += "property double nx\nproperty double ny\nproperty double nz\n";
    more.middleCols(column, 3) = area_weighted_vertex_normals(U, source.F, source.seam_copy_of);
    column += 3;
  }
  if (colours) {
    out.text += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    more.middleCols(column, 3) = (source.colours.array().max(0.0).min(1.0) * 255.0).round().matrix();
    column += 3;
  }
  if (texcoords) {
    out.text += "property double s\nproperty double t\n";
    more.middleCols(column, 2) = source.texcoords;
  }
  out.text += "element face " + std::to_string(source.polygon_count()) +
              "\nproperty list uchar int vertex_indices\nend_header\n";
  write_vertex_and_polygon_lines(source, U, more, out);
}

// The header as read, with the widened properties' lines saying double.
void write_header(const PlyData& data, const std::vector<bool>& widened, std::string& out) {
  int header_element = -1, header_property = 0;
  for (const std::string& line : data.header_lines) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "element") ++header_element, header_property = 0;
    if (keyword == "property" && header_element == data.vertex_element) {
      const int index = header_property++;
      if (index < static_cast<int>(widened.size()) && widened[index]) {
        out += "property double " + data.elements[header_element].properties[index].name + '\n';
        continue;
      }
    }
    out += line + '\n';
  }
  out += "end_header\n";
}

}  // namespace

void write_ply_contents(const MeshFile& source, const Vertices& U, const ContentSink& sink) {
  PieceBuffer out(sink);
  out.text = "ply\n";
  if (!source.ply) {
    write_plain_ply(source, U, out);
    out.finish();
    return;
  }
  const PlyData& data = *source.ply;
  // Positions and normals of an integer type cannot hold the new values: those properties are
  // written as double, their header lines changed to say so (ply_widened_properties).
  std::vector<int> type_of_vertex_property;
  if (data.vertex_element >= 0)
    for (const PlyProperty& property : data.elements[data.vertex_element].properties)
      type_of_vertex_property.push_back(property.type);
  std::vector<bool> widened(type_of_vertex_property.size(), false);
  for (int index : {data.x, data.y, data.z, data.nx, data.ny, data.nz})
    if (index >= 0 && kTypes[type_of_vertex_property[index]].integer) {
      widened[index] = true;
      type_of_vertex_property[index] = ply::kDouble;
    }
  write_header(data, widened, out.text);
  const bool normals = data.nx >= 0 && data.ny >= 0 && data.nz >= 0;
  const Vertices N = normals ? polygon_vertex_normals(source, U) : Vertices();
  for (int e = 0; e < static_cast<int>(data.elements.size()); ++e) {
    const PlyElement& element = data.elements[e];
    const bool vertices = e == data.vertex_element;
    PlyValues values(data, element);
    for (size_t r = 0; r < element.count; ++r) {
      const Eigen::Index i = static_cast<Eigen::Index>(r);
      bool first = true;
      auto put = [&](double v, int type) {
        if (data.binary) {
          write_scalar(out.text, v, type, data.big_endian);
        } else {
          if (!first) out.text += ' ';
          append_ascii(out.text, v, type);
          first = false;
        }
      };
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (property.count_type >= 0) {  // not on vertices (read_ply refuses those)
          const double count = values.next(property.count_type);
          put(count, property.count_type);
          for (int k = 0; k < static_cast<int>(count); ++k) put(values.next(property.type), property.type);
          continue;
        }
        const int k = static_cast<int>(p);
        if (!vertices) {
          put(values.next(property.type), property.type);
        } else if (!ply::rewritten(data, k)) {
          put(values.next(property.type), type_of_vertex_property[p]);
        } else {
          const Eigen::Index c = k == data.x || k == data.nx ? 0 : k == data.y || k == data.ny ? 1 : 2;
          put(k == data.x || k == data.y || k == data.z ? U(i, c) : N(i, c), type_of_vertex_property[p]);
        }
      }
      if (!data.binary) out.text += '\n';
      out.pass_on();
    }
  }
  out.finish();
}

namespace {

void read_ply_file(const std::string& path, const ReadOptions&, MeshFile& mesh) { read_ply(path, mesh); }

void write_ply(const std::string& path, const MeshFile& source, const Vertices& U) {
  write_file_atomically(path, [&](const ContentSink& sink) { write_ply_contents(source, U, sink); });
}

// The properties and elements with no counterpart in the target.
void lost_from_ply(const MeshFile& source, const MeshFormatInfo& target, bool same_family,
                   std::vector<std::string>& lost) {
  if (same_family || !source.ply || source.ply->vertex_element < 0) return;
  const PlyData& data = *source.ply;
  // The properties that became the neutral attributes go where the target holds those.
  const bool holds = target.holds_attributes;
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

extern const MeshFormatCodec ply_format{
    .info = {MeshFormat::ply, "ply", {".ply"}, "Stanford PLY", MeshFormat::ply, true, true, true},
    .read = read_ply_file,
    .write = write_ply,
    .lost = lost_from_ply};

}  // namespace cubist
