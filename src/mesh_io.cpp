#include "mesh_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <string_view>

#include "error.h"

namespace cubist {

namespace {

// Splits on blanks; a view into the line, so tails can be kept verbatim.
std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

class Reader {
public:
  explicit Reader(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(path_ + ":" + std::to_string(line) + ": " + message);
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(path_ + ": " + message);
  }
  double number(std::string_view token, int line, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size())
      fail(line, std::string("cannot read ") + what + " '" + std::string(token) + "'");
    if (!std::isfinite(value))
      fail(line, std::string("non-finite ") + what + " '" + std::string(token) + "'");
    return value;
  }
  long integer(std::string_view token, int line, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    long value = 0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size())
      fail(line, std::string("cannot read ") + what + " '" + std::string(token) + "'");
    return value;
  }
  const std::string& path() const { return path_; }

private:
  std::string path_;
};

std::string read_whole_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory");
  // A device or a pipe (a link to /dev/zero, say) would be read until memory runs out.
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return contents.str();
}

// Lines ended by LF, CR LF or a lone CR (old Mac files), without a UTF-8 byte order mark.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (start < text.size()) {
    size_t end = text.find_first_of("\r\n", start);
    if (end == std::string::npos) end = text.size();
    lines.emplace_back(text, start, end - start);
    start = end + (text.compare(end, 2, "\r\n") == 0 ? 2 : 1);
  }
  return lines;
}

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

// Resolves a 1-based or negative (relative) OBJ index against `count` elements so far.
long resolve_index(long index, long count) { return index < 0 ? count + index : index - 1; }

MeshFile read_obj(const std::string& path) {
  const Reader reader(path);
  MeshFile mesh;
  mesh.path = path;
  mesh.format = MeshFormat::obj;
  mesh.lines = split_lines(read_whole_file(path));
  std::vector<double> xyz, rgb;
  bool all_coloured = true;
  std::vector<int> polygon_line;  // for error messages found after the whole file is read
  long texcoord_count = 0;
  mesh.polygon_offsets.push_back(0);
  mesh.line_vertex.assign(mesh.lines.size(), -1);
  mesh.line_normal.assign(mesh.lines.size(), -1);
  for (size_t l = 0; l < mesh.lines.size(); ++l) {
    const int line = static_cast<int>(l) + 1;
    std::string_view text = mesh.lines[l];
    if (const size_t hash = text.find('#'); hash != std::string_view::npos)
      text = text.substr(0, hash);
    const auto tokens = tokens_of(text);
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
      const size_t tail = tokens[3].data() + tokens[3].size() - mesh.lines[l].data();
      mesh.line_vertex[l] = static_cast<int>(mesh.vertex_tail.size());
      mesh.vertex_tail.emplace_back(mesh.lines[l].substr(tail));
    } else if (keyword == "vn") {
      if (tokens.size() < 4) reader.fail(line, "a normal needs three coordinates");
      mesh.line_normal[l] = mesh.normal_count++;
    } else if (keyword == "vt") {
      if (tokens.size() < 2) reader.fail(line, "a texture coordinate needs a value");
      ++texcoord_count;
    } else if (keyword == "f") {
      if (tokens.size() < 4)
        reader.fail(line, "a face needs at least 3 vertices, this one has " +
                              std::to_string(tokens.size() - 1));
      const long vertex_count = static_cast<long>(xyz.size() / 3);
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
        long normal = -1;
        if (slash != std::string_view::npos) {
          const std::string_view rest = corner.substr(slash + 1);
          const size_t slash2 = rest.find('/');
          const std::string_view vt = rest.substr(0, slash2);
          if (!vt.empty()) {
            const long t = resolve_index(reader.integer(vt, line, "texture index"), texcoord_count);
            if (t < 0 || t >= texcoord_count)
              reader.fail(line, "texture coordinate index " + std::string(vt) + " out of range (" +
                                    std::to_string(texcoord_count) + " so far)");
          }
          if (slash2 != std::string_view::npos) {
            const std::string_view vn = rest.substr(slash2 + 1);
            normal = resolve_index(reader.integer(vn, line, "normal index"), mesh.normal_count);
            if (normal < 0 || normal >= mesh.normal_count)
              reader.fail(line, "normal index " + std::string(vn) + " out of range (" +
                                    std::to_string(mesh.normal_count) + " so far)");
          }
        }
        mesh.corner_normal.push_back(static_cast<int>(normal));
      }
      mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
      polygon_line.push_back(line);
    }
    // Everything else (groups, materials, lines, smoothing groups...) is kept as text.
  }
  const int n = static_cast<int>(xyz.size() / 3);
  for (int p = 0; p < mesh.polygon_count(); ++p)
    for (int k = mesh.polygon_offsets[p]; k < mesh.polygon_offsets[p + 1]; ++k)
      if (mesh.polygon_corners[k] < 0 || mesh.polygon_corners[k] >= n)
        reader.fail(polygon_line[p], "vertex index out of range (the file has " +
                                         std::to_string(n) + " vertices)");
  if (mesh.polygon_count() == 0) reader.fail("no faces");
  mesh.V = Eigen::Map<const Vertices>(xyz.data(), n, 3);
  if (all_coloured && n > 0) {
    mesh.colours = Eigen::Map<const Vertices>(rgb.data(), n, 3);
    mesh.vertex_attributes["red"] = mesh.colours.col(0);
    mesh.vertex_attributes["green"] = mesh.colours.col(1);
    mesh.vertex_attributes["blue"] = mesh.colours.col(2);
  }
  mesh.F = triangulate(mesh.polygon_offsets, mesh.polygon_corners);
  return mesh;
}

// OFF, with the COFF/NOFF/CNOFF variants whose extra vertex values are ignored.
MeshFile read_off(const std::string& path) {
  const Reader reader(path);
  MeshFile mesh;
  mesh.path = path;
  mesh.format = MeshFormat::off;
  const std::vector<std::string> lines = split_lines(read_whole_file(path));
  // The data lines, without comments and blank lines, with their line numbers.
  std::vector<std::pair<int, std::vector<std::string_view>>> rows;
  for (size_t l = 0; l < lines.size(); ++l) {
    std::string_view text = lines[l];
    if (const size_t hash = text.find('#'); hash != std::string_view::npos)
      text = text.substr(0, hash);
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
      mesh.corner_normal.push_back(-1);
    }
    mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
  }
  if (m == 0) reader.fail("no faces");
  mesh.F = triangulate(mesh.polygon_offsets, mesh.polygon_corners);
  return mesh;
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest exact
  out.append(buffer, result.ptr);
}

void append_xyz(std::string& out, const char* keyword, const Eigen::RowVector3d& p) {
  out += keyword;
  for (int c = 0; c < 3; ++c) {
    out += ' ';
    append_number(out, p(c));
  }
}

// Area-weighted normals of the polygons (Newell's method) summed into the normals their corners
// name; a normal no corner names is written as it was read.
Vertices recomputed_normals(const MeshFile& mesh, const Vertices& U) {
  Vertices N = Vertices::Zero(mesh.normal_count, 3);
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    Eigen::RowVector3d area_normal = Eigen::RowVector3d::Zero();
    const int begin = mesh.polygon_offsets[p], end = mesh.polygon_offsets[p + 1];
    for (int k = begin; k < end; ++k) {
      const int next = k + 1 < end ? k + 1 : begin;
      area_normal += U.row(mesh.polygon_corners[k]).cross(U.row(mesh.polygon_corners[next]));
    }
    for (int k = begin; k < end; ++k)
      if (mesh.corner_normal[k] >= 0) N.row(mesh.corner_normal[k]) += area_normal;
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double length = N.row(i).norm();
    if (length > 0.0) N.row(i) /= length;
  }
  return N;
}

std::string obj_text(const MeshFile& mesh, const Vertices& U) {
  std::string out;
  out.reserve(mesh.lines.empty() ? 64 * U.rows() : mesh.lines.size() * 48);
  if (mesh.format != MeshFormat::obj) {
    for (Eigen::Index i = 0; i < U.rows(); ++i) {
      append_xyz(out, "v", U.row(i));
      out += '\n';
    }
    for (int p = 0; p < mesh.polygon_count(); ++p) {
      out += 'f';
      for (int k = mesh.polygon_offsets[p]; k < mesh.polygon_offsets[p + 1]; ++k)
        out += ' ' + std::to_string(mesh.polygon_corners[k] + 1);
      out += '\n';
    }
    return out;
  }
  const Vertices N = recomputed_normals(mesh, U);
  std::vector<bool> normal_used(mesh.normal_count, false);
  for (int k : mesh.corner_normal)
    if (k >= 0) normal_used[k] = true;
  for (size_t l = 0; l < mesh.lines.size(); ++l) {
    if (const int v = mesh.line_vertex[l]; v >= 0) {
      append_xyz(out, "v", U.row(v));
      out += mesh.vertex_tail[v];
    } else if (const int k = mesh.line_normal[l]; k >= 0 && normal_used[k]) {
      append_xyz(out, "vn", N.row(k));
    } else {
      out += mesh.lines[l];
    }
    out += '\n';
  }
  return out;
}

std::string off_text(const MeshFile& mesh, const Vertices& U) {
  return "OFF\n" + std::to_string(U.rows()) + ' ' + std::to_string(mesh.polygon_count()) + " 0\n" +
         vertex_and_polygon_lines(mesh, U);
}

}  // namespace

std::string vertex_and_polygon_lines(const MeshFile& mesh, const Vertices& U) {
  std::string out;
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (c > 0) out += ' ';
      append_number(out, U(i, c));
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
  throw InputError(path + ": unknown mesh format '" + ext + "' (cubist reads and writes .obj, .off and .ply)");
}

MeshFile read_mesh(const std::string& path) {
  switch (format_from_extension(path)) {
    case MeshFormat::obj: return read_obj(path);
    case MeshFormat::off: return read_off(path);
    case MeshFormat::ply: break;
  }
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory");
  // A device or a pipe (a link to /dev/zero, say) would be read until memory runs out.
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
  MeshFile mesh;
  mesh.path = path;
  mesh.format = MeshFormat::ply;
  read_ply(path, mesh);
  mesh.F = triangulate(mesh.polygon_offsets, mesh.polygon_corners);
  return mesh;
}

void write_mesh(const std::string& path, const MeshFile& source, const Vertices& U) {
  if (U.rows() != source.V.rows()) throw InternalError("positions do not match the mesh");
  if (!U.allFinite()) throw InternalError("refusing to write non-finite positions");
  const MeshFormat format = format_from_extension(path);
  write_file_atomically(path, format == MeshFormat::obj   ? obj_text(source, U)
                              : format == MeshFormat::off ? off_text(source, U)
                                                          : ply_bytes(source, U));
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
      mesh.corner_normal.push_back(-1);
    }
    mesh.polygon_offsets.push_back(static_cast<int>(mesh.polygon_corners.size()));
  }
  return mesh;
}

}  // namespace cubist
