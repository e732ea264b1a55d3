// OFF (Object File Format) and its COFF/NOFF/CNOFF variants: positions and polygons only.
#include "io/off_io.h"

#include <string>
#include <utility>
#include <vector>

#include "io/atomic_file.h"
#include "io/mesh_formats.h"
#include "io/text_reader.h"

namespace cubist {

namespace {

// OFF, with the COFF/NOFF/CNOFF variants whose extra vertex values are ignored.
void read_off(const std::string& path, const ReadOptions&, MeshFile& mesh) {
  const TextReader reader(path);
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
}

void write_off(const std::string& path, const MeshFile& source, const Vertices& U) {
  write_file_atomically(path, [&](const ContentSink& sink) {
    PieceBuffer out(sink);
    out.text = "OFF\n" + std::to_string(U.rows()) + " " + std::to_string(source.polygon_count()) + " 0\n";
    write_vertex_and_polygon_lines(source, U, Eigen::MatrixXd(), out);
    out.finish();
  });
}

}  // namespace

void write_vertex_and_polygon_lines(const MeshFile& mesh, const Vertices& U, const Eigen::MatrixXd& more,
                                    PieceBuffer& out) {
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (c > 0) out.text += ' ';
      append_number(out.text, U(i, c));
    }
    for (Eigen::Index c = 0; c < more.cols(); ++c) {
      out.text += ' ';
      append_number(out.text, more(i, c));
    }
    out.text += '\n';
    out.pass_on();
  }
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    out.text += std::to_string(mesh.polygon_offsets[p + 1] - mesh.polygon_offsets[p]);
    for (int k = mesh.polygon_offsets[p]; k < mesh.polygon_offsets[p + 1]; ++k)
      out.text += ' ' + std::to_string(mesh.polygon_corners[k]);
    out.text += '\n';
    out.pass_on();
  }
}

extern const MeshFormatCodec off_format{
    .info = {MeshFormat::off, "off", {".off"}, "Object File Format", MeshFormat::off, false, false, true},
    .read = read_off,
    .write = write_off};

}  // namespace cubist
