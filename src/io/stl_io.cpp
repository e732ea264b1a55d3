#include "io/stl_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cubist/mesh_io.h"
#include "io/atomic_file.h"
#include "io/mesh_formats.h"
#include "io/text_reader.h"

namespace cubist {

namespace {

constexpr size_t kHeaderBytes = 80, kTriangleBytes = 50;

void add_triangle(MeshFile& mesh) {
  for (int k = 0; k < 3; ++k) {
    mesh.polygon_corners.push_back(static_cast<int>(mesh.polygon_corners.size()));
  }
  mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
}

void read_binary(const std::string& path, const std::string& bytes, size_t count, MeshFile& mesh,
                 StlData& stl) {
  stl.binary = true;
  stl.header = bytes.substr(0, kHeaderBytes);
  stl.attributes.resize(count);
  mesh.V.resize(static_cast<Eigen::Index>(3 * count), 3);
  const char* p = bytes.data() + kHeaderBytes + 4;
  for (size_t t = 0; t < count; ++t, p += kTriangleBytes) {
    float xyz[12];  // the normal, then three vertices
    std::memcpy(xyz, p, sizeof xyz);
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        const double v = xyz[3 + 3 * k + c];
        if (!std::isfinite(v))
          throw InputError(path + ": triangle " + std::to_string(t) + " has a non-finite coordinate");
        mesh.V(static_cast<Eigen::Index>(3 * t + k), c) = v;
      }
    std::memcpy(&stl.attributes[t], p + 48, 2);
    add_triangle(mesh);
  }
}

void read_ascii(const std::string& path, const std::string& bytes, MeshFile& mesh, StlData& stl) {
  stl.binary = false;
  const TextReader reader(path);
  const std::vector<std::string> lines = split_lines(bytes);
  std::vector<double> xyz;
  int corners = 0;     // vertices of the facet being read
  int facet_line = 0;  // where the facet being read began, 0 outside one
  bool in_solid = false, ended = false;
  std::vector<std::string_view> tokens;
  for (size_t l = 0; l < lines.size(); ++l) {
    const int line = static_cast<int>(l) + 1;
    split_tokens(lines[l], tokens);
    if (tokens.empty()) continue;
    const std::string_view keyword = tokens[0];
    if (ended) reader.fail(line, "text after 'endsolid'");
    if (!in_solid) {
      if (keyword != "solid") reader.fail(line, "not an STL file (expected 'solid', or a binary STL's size)");
      in_solid = true;
      if (tokens.size() > 1) stl.name = std::string(lines[l].substr(tokens[1].data() - lines[l].data()));
      continue;
    }
    // Every vertex must belong to the facet it is in: a facet left open would shift each later
    // triangle by its corners.
    if (facet_line == 0 && keyword != "facet" && keyword != "endsolid")
      reader.fail(line, std::string(1, '\'').append(keyword).append("' outside a facet"));  // GCC 12: -Wrestrict
    if (keyword == "facet") {
      if (facet_line != 0)
        reader.fail(line, "a new facet, but the facet of line " + std::to_string(facet_line) + " has no 'endfacet'");
      if (tokens.size() != 5 || tokens[1] != "normal") reader.fail(line, "expected 'facet normal nx ny nz'");
      for (int c = 2; c < 5; ++c) reader.number(tokens[c], line, "normal component");
      corners = 0;
      facet_line = line;
    } else if (keyword == "outer") {
      if (tokens.size() != 2 || tokens[1] != "loop") reader.fail(line, "expected 'outer loop'");
    } else if (keyword == "vertex") {
      if (tokens.size() != 4) reader.fail(line, "a vertex needs three coordinates");
      if (++corners > 3) reader.fail(line, "a facet with more than three vertices");
      for (int c = 1; c <= 3; ++c) xyz.push_back(reader.number(tokens[c], line, "coordinate"));
    } else if (keyword == "endloop") {
      if (corners != 3)
        reader.fail(line, "a facet needs three vertices, this one has " + std::to_string(corners));
    } else if (keyword == "endfacet") {
      if (corners != 3)
        reader.fail(line, "a facet needs three vertices, this one has " + std::to_string(corners));
      add_triangle(mesh);
      corners = 0;
      facet_line = 0;
    } else if (keyword == "endsolid") {
      if (facet_line != 0)
        reader.fail(line, "'endsolid', but the facet of line " + std::to_string(facet_line) + " has no 'endfacet'");
      ended = true;
    } else {
      reader.fail(line, "unexpected '" + std::string(keyword) + "'");
    }
  }
  if (!in_solid) reader.fail("empty file");
  if (!ended) reader.fail("the file ends before 'endsolid'");
  const Eigen::Index n = static_cast<Eigen::Index>(mesh.polygon_corners.size());
  mesh.V = Eigen::Map<const Vertices>(xyz.data(), n, 3);
}

Eigen::RowVector3d unit_normal(const Vertices& U, const Faces& F, Eigen::Index f) {
  const Eigen::RowVector3d n = (U.row(F(f, 1)) - U.row(F(f, 0))).cross(U.row(F(f, 2)) - U.row(F(f, 0)));
  const double length = n.norm();
  return length > 0.0 ? Eigen::RowVector3d(n / length) : Eigen::RowVector3d::Zero();
}

}  // namespace

void read_stl(const std::string& path, MeshFile& mesh) {
  const std::string bytes = read_whole_file(path);
  StlData stl;
  mesh.polygon_offsets.assign(1, 0);
  uint32_t count = 0;
  if (bytes.size() >= kHeaderBytes + 4) std::memcpy(&count, bytes.data() + kHeaderBytes, 4);
  const bool sized_as_binary = bytes.size() >= kHeaderBytes + 4 &&
                               bytes.size() == kHeaderBytes + 4 + kTriangleBytes * static_cast<size_t>(count);
  const size_t text_start = bytes.find_first_not_of(" \t\r\n");
  const bool starts_as_text = text_start != std::string::npos && bytes.compare(text_start, 5, "solid") == 0 &&
                              bytes.find('\0') == std::string::npos;
  if (sized_as_binary)
    read_binary(path, bytes, count, mesh, stl);
  else if (starts_as_text)
    read_ascii(path, bytes, mesh, stl);
  else if (bytes.size() >= kHeaderBytes + 4)
    throw InputError(path + ": a binary STL's header promises " + std::to_string(count) + " triangles (" +
                     std::to_string(kHeaderBytes + 4 + kTriangleBytes * static_cast<size_t>(count)) +
                     " bytes), the file has " + std::to_string(bytes.size()) + " bytes");
  else
    throw InputError(path +
                     ": not an STL file (too short for a binary one, and not text starting with 'solid')");
  if (mesh.polygon_count() == 0) throw InputError(path + ": no faces");
  mesh.stl = std::make_shared<const StlData>(std::move(stl));
}

std::string stl_bytes(const MeshFile& source, const Vertices& U) {
  const Faces& F = source.F;
  std::string out;
  if (source.stl && !source.stl->binary) {
    const std::string& name = source.stl->name;
    out = "solid" + (name.empty() ? std::string() : " " + name) + "\n";
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      append_xyz(out, "facet normal", unit_normal(U, F, f));
      out += "\n outer loop\n";
      for (int k = 0; k < 3; ++k) {
        append_xyz(out, "  vertex", U.row(F(f, k)));
        out += '\n';
      }
      out += " endloop\nendfacet\n";
    }
    return out + "endsolid" + (name.empty() ? std::string() : " " + name) + "\n";
  }
  std::string header = source.stl ? source.stl->header : std::string("binary STL written by cubist");
  header.resize(kHeaderBytes, ' ');
  out = header;
  const uint32_t count = static_cast<uint32_t>(F.rows());
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((U.row(F(f, k)).cwiseAbs().array() > 3.4e38).any())
        throw InputError(
            "a binary STL holds single-precision coordinates: positions beyond 3.4e38 cannot be written");
  const bool keep_attributes = source.stl && source.stl->attributes.size() == static_cast<size_t>(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    float values[12];
    const Eigen::RowVector3d n = unit_normal(U, F, f);
    for (int c = 0; c < 3; ++c) values[c] = static_cast<float>(n(c));
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) values[3 + 3 * k + c] = static_cast<float>(U(F(f, k), c));
    out.append(reinterpret_cast<const char*>(values), sizeof values);
    const uint16_t attribute = keep_attributes ? source.stl->attributes[static_cast<size_t>(f)] : 0;
    out.append(reinterpret_cast<const char*>(&attribute), 2);
  }
  return out;
}

namespace {

void read_stl_file(const std::string& path, const ReadOptions&, MeshFile& mesh) { read_stl(path, mesh); }

void write_stl(const std::string& path, const MeshFile& source, const Vertices& U) {
  write_file_atomically(path, stl_bytes(source, U));
}

void lost_from_stl(const MeshFile& source, const MeshFormatInfo&, bool same_family, std::vector<std::string>& lost) {
  if (same_family || !source.stl) return;
  if (std::any_of(source.stl->attributes.begin(), source.stl->attributes.end(), [](uint16_t word) { return word != 0; }))
    lost.push_back("STL attribute words (colours, in some tools)");
}

}  // namespace

extern const MeshFormatCodec stl_format{
    .info = {MeshFormat::stl, "stl", {".stl"}, "STL (ASCII or binary)", MeshFormat::stl, false, false, false},
    .read = read_stl_file,
    .write = write_stl,
    .lost = lost_from_stl};

}  // namespace cubist
