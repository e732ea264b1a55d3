#include "io/ply_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string_view>

#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "io/ply_types.h"
#include "io/text_reader.h"

namespace cubist {

using ply::kTypes;
using ply::type_index;

namespace {

// A value as a message shows it: 7, 1.9, nan, -1e+30.
std::string number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

// The attributes every format gives in one form (mesh_io.h), from the usual property names.
void neutral_attributes(MeshFile& mesh, const PlyData& data) {
  const auto& a = mesh.vertex_attributes;
  const Eigen::Index n = mesh.V.rows();
  mesh.normals = data.nx >= 0 && data.ny >= 0 && data.nz >= 0;
  for (const auto& [u, v] :
       {std::pair{"s", "t"}, {"u", "v"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}})
    if (a.count(u) && a.count(v)) {
      mesh.texcoords.resize(n, 2);
      mesh.texcoords << a.at(u), a.at(v);
      break;
    }
  if (!a.count("red") || !a.count("green") || !a.count("blue")) return;
  // Integer colours span their type (0..255 for uchar), floating-point ones 0..1.
  double highest = 1.0;
  for (const PlyProperty& property : data.elements[data.vertex_element].properties)
    if (property.name == "red" && ply::kTypes[property.type].integer)
      highest = ply::kTypes[property.type].highest;
  mesh.colours.resize(n, 3);
  mesh.colours << a.at("red"), a.at("green"), a.at("blue");
  mesh.colours /= highest;
}

// The header, lines up to end_header; returns where the body starts.
size_t read_header(const std::string& bytes, const std::string& path, PlyData& data) {
  size_t pos = 0;
  int line_number = 0;
  auto next_line = [&]() {
    const size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) throw InputError(path + ": the header has no end_header line");
    std::string line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    ++line_number;
    return line;
  };
  auto fail = [&](const std::string& what) -> void {
    throw InputError(path + ":" + std::to_string(line_number) + ": " + what);
  };
  if (next_line() != "ply") fail("not a PLY file (expected 'ply')");
  for (std::string line = next_line(); line != "end_header"; line = next_line()) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format == "binary_little_endian")
        data.binary = true;
      else if (format == "binary_big_endian")
        data.binary = data.big_endian = true;
      else if (format != "ascii")
        fail("unknown PLY format '" + format + "'");
    } else if (keyword == "element") {
      PlyElement element;
      std::string count_text, rest;
      words >> element.name >> count_text >> rest;
      unsigned long long count = 0;
      const auto [end, error] =
          std::from_chars(count_text.data(), count_text.data() + count_text.size(), count);
      if (element.name.empty() || count_text.empty() || error != std::errc() ||
          end != count_text.data() + count_text.size() || !rest.empty())
        fail("expected 'element NAME COUNT' with a whole COUNT, got '" + line + "'");
      element.count = static_cast<size_t>(count);
      data.elements.push_back(element);
    } else if (keyword == "property") {
      if (data.elements.empty()) fail("a property before any element");
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> property.name;
        property.count_type = type_index(count_type);
        property.type = type_index(item_type);
        if (property.count_type < 0 || property.type < 0 || !kTypes[property.count_type].integer)
          fail("bad list property '" + line + "'");
      } else {
        property.type = type_index(type);
        words >> property.name;
        if (property.type < 0) fail("unknown property type '" + type + "'");
      }
      data.elements.back().properties.push_back(property);
    } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
      fail("unexpected header line '" + line + "'");
    }
    data.header_lines.push_back(line);
  }
  return pos;
}

// Bytes that separate ASCII values (what `>>` skips).
bool is_space(char c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Every element's records from `pos` on, each value checked against its type and kept in
// element.values.
void read_body(const std::string& bytes, size_t pos, const std::string& path, PlyData& data) {
  const char* p = bytes.data() + pos;
  const char* const end = bytes.data() + bytes.size();
  // Counts are capped by what the rest of the file can hold before anything is allocated: a
  // record takes at least its fixed-size properties' bytes (binary) or a character a value
  // (ASCII), and at least one byte even when it has no properties.
  const size_t body_bytes = bytes.size() - pos;
  for (const PlyElement& element : data.elements) {
    size_t least = 0;
    for (const PlyProperty& property : element.properties)
      least += data.binary ? kTypes[property.count_type >= 0 ? property.count_type : property.type].bytes : 1;
    least = std::max<size_t>(least, 1);
    if (element.count > body_bytes / least)
      throw InputError(path + ": the header declares " + std::to_string(element.count) + " " + element.name +
                       " records, but the " + std::to_string(body_bytes) + " bytes after it hold at most " +
                       std::to_string(body_bytes / least));
  }
  for (PlyElement& element : data.elements) {
    std::vector<unsigned char>& kept = element.values;
    // Appends the next value, read as `type`, and returns it.
    auto keep = [&](int type) -> double {
      const int size = kTypes[type].bytes;
      if (data.binary) {
        if (end - p < size) throw InputError(path + ": the file ends inside the " + element.name + " data");
        char scratch[8];
        const char* host = ply::host_order(p, size, data.big_endian, scratch);
        p += size;
        kept.insert(kept.end(), host, host + size);
        return ply::load_scalar(kept.data() + kept.size() - size, type);
      }
      while (p != end && is_space(*p)) ++p;
      const char* token_end = p;
      while (token_end != end && !is_space(*token_end)) ++token_end;
      if (p == token_end) throw InputError(path + ": the file ends inside the " + element.name + " data");
      const std::string_view token(p, static_cast<size_t>(token_end - p));
      p = token_end;
      double v = 0.0;
      const auto [ptr, error] = std::from_chars(token.data(), token.data() + token.size(), v);
      if (error != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v))
        throw InputError(path + ": cannot read a finite number from '" + std::string(token) + "' in the " +
                         element.name + " data");
      if (v < kTypes[type].lowest || v > kTypes[type].highest || (kTypes[type].integer && v != std::floor(v)))
        throw InputError(path + ": '" + std::string(token) + "' in the " + element.name + " data is not a " +
                         kTypes[type].name + " (the type the header gives it)");
      ply::append_scalar(kept, v, ply::stored_type(data, type));
      return v;
    };
    size_t fixed = 0;  // a record's bytes without its lists' items
    for (const PlyProperty& property : element.properties) {
      const int type = property.count_type >= 0 ? property.count_type : property.type;
      fixed += kTypes[ply::stored_type(data, type)].bytes;
    }
    kept.reserve(element.count * fixed);
    bool lists = false;
    for (size_t r = 0; r < element.count; ++r)
      for (const PlyProperty& property : element.properties) {
        if (property.count_type < 0) {
          keep(property.type);
          continue;
        }
        lists = true;
        const double count = keep(property.count_type);
        if (!(count >= 0 && count <= 1e6) || count != std::floor(count))
          throw InputError(path + ": bad list length in the " + element.name + " data");
        for (int k = 0; k < static_cast<int>(count); ++k) keep(property.type);
      }
    if (lists) kept.shrink_to_fit();  // grown by doubling past the reserve
  }
}

// x, y, z (finite) and every vertex property by name; returns the vertex count.
int read_vertices(const std::string& path, PlyData& data, MeshFile& mesh) {
  const int n_elements = static_cast<int>(data.elements.size());
  for (int e = 0; e < n_elements; ++e) {
    if (data.elements[e].name == "vertex") data.vertex_element = e;
  }
  if (data.vertex_element < 0) throw InputError(path + ": no vertex element");
  PlyElement& vertices = data.elements[data.vertex_element];
  for (int k = 0; k < static_cast<int>(vertices.properties.size()); ++k) {
    const PlyProperty& property = vertices.properties[k];
    if (property.count_type >= 0) throw InputError(path + ": list properties on vertices are not supported");
    if (property.name == "x") data.x = k;
    if (property.name == "y") data.y = k;
    if (property.name == "z") data.z = k;
    if (property.name == "nx") data.nx = k;
    if (property.name == "ny") data.ny = k;
    if (property.name == "nz") data.nz = k;
  }
  if (data.x < 0 || data.y < 0 || data.z < 0) throw InputError(path + ": vertices lack x, y or z");
  const int n = static_cast<int>(vertices.count);
  // Without lists a vertex's values have a fixed size and place.
  std::vector<size_t> offset;
  size_t stride = 0;
  for (const PlyProperty& property : vertices.properties) {
    offset.push_back(stride);
    stride += static_cast<size_t>(kTypes[ply::stored_type(data, property.type)].bytes);
  }
  auto value = [&](int i, int k) {
    return ply::load_scalar(vertices.values.data() + static_cast<size_t>(i) * stride + offset[k],
                            ply::stored_type(data, vertices.properties[k].type));
  };
  mesh.V.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    mesh.V.row(i) << value(i, data.x), value(i, data.y), value(i, data.z);
    // ASCII numbers are checked as they are read; binary floats can hold NaN and infinity.
    if (!mesh.V.row(i).allFinite())
      throw InputError(path + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  for (int k = 0; k < static_cast<int>(vertices.properties.size()); ++k) {
    Eigen::VectorXd values(n);
    for (int i = 0; i < n; ++i) values(i) = value(i, k);
    mesh.vertex_attributes[vertices.properties[k].name] = values;
  }
  // What the writer takes from elsewhere is not kept: at a million vertices 24 MB or more.
  std::vector<unsigned char> kept;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < static_cast<int>(vertices.properties.size()); ++k)
      if (!ply::rewritten(data, k)) {
        const unsigned char* at = vertices.values.data() + static_cast<size_t>(i) * stride + offset[k];
        kept.insert(kept.end(), at, at + kTypes[ply::stored_type(data, vertices.properties[k].type)].bytes);
      }
  vertices.values.swap(kept);
  neutral_attributes(mesh, data);
  return n;
}

// The faces' vertex_indices lists as polygons of n vertices.
void read_faces(const std::string& path, const PlyData& data, int n, MeshFile& mesh) {
  int face_element = -1;
  for (int e = 0; e < static_cast<int>(data.elements.size()); ++e)
    if (data.elements[e].name == "face") face_element = e;
  mesh.polygon_offsets.assign(1, 0);
  if (face_element < 0 || data.elements[face_element].count == 0) throw InputError(path + ": no faces");
  const PlyElement& faces = data.elements[face_element];
  int list = -1;
  for (int k = 0; k < static_cast<int>(faces.properties.size()); ++k)
    if (faces.properties[k].count_type >= 0 &&
        (faces.properties[k].name == "vertex_indices" || faces.properties[k].name == "vertex_index"))
      list = k;
  if (list < 0) throw InputError(path + ": faces have no vertex_indices list");
  PlyValues values(data, faces);
  for (size_t f = 0; f < faces.count; ++f) {
    for (int k = 0; k < static_cast<int>(faces.properties.size()); ++k) {
      const PlyProperty& property = faces.properties[k];
      if (property.count_type < 0) {
        values.skip(property.type, 1);
        continue;
      }
      const int corners = static_cast<int>(values.next(property.count_type));
      if (k != list) {
        values.skip(property.type, static_cast<size_t>(corners));
        continue;
      }
      if (corners < 3)
        throw InputError(path + ": face " + std::to_string(f) + " has " + std::to_string(corners) +
                         " vertices, a face needs at least 3");
      for (int c = 0; c < corners; ++c) {
        const double v = values.next(property.type);
        // Written so that NaN fails too: it compares false with everything.
        if (!(v >= 0 && v < n))
          throw InputError(path + ": face " + std::to_string(f) + " has vertex index " + number_text(v) +
                           " out of range (" + std::to_string(n) + " vertices)");
        if (v != std::floor(v))
          throw InputError(path + ": face " + std::to_string(f) + " has vertex index " + number_text(v) +
                           ", not a whole number");
        mesh.polygon_corners.push_back(static_cast<int>(v));
      }
    }
    mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
  }
}

}  // namespace

void read_ply(const std::string& path, MeshFile& mesh) {
  const std::string bytes = read_whole_file(path);
  auto data = std::make_shared<PlyData>();
  const size_t body = read_header(bytes, path, *data);
  read_body(bytes, body, path, *data);
  const int n = read_vertices(path, *data, mesh);
  read_faces(path, *data, n, mesh);
  mesh.ply = data;
}

std::vector<std::string> ply_widened_properties(const PlyData& data) {
  std::vector<std::string> names;
  if (data.vertex_element < 0) return names;
  const PlyElement& vertices = data.elements[data.vertex_element];
  for (int k : {data.x, data.y, data.z, data.nx, data.ny, data.nz})
    if (k >= 0 && kTypes[vertices.properties[k].type].integer) names.push_back(vertices.properties[k].name);
  return names;
}

}  // namespace cubist
