// PLY reading and writing: ASCII and both binary byte orders, every property kept by name,
// integer positions widened, bad files refused with the file and the problem.
#include <cstring>

#include <doctest/doctest.h>

#include "io/atomic_file.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "io/ply_io.h"
#include "test_files.h"

using namespace cubist;
using cubist::testing::read_text;
using cubist::testing::TempDir;
using cubist::testing::write_text;

using cubist::testing::reading_error;

namespace {
const char* ascii_ply =
    "ply\n"
    "format ascii 1.0\n"
    "comment a tetrahedron with a quad base\n"
    "element vertex 5\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property float quality\n"
    "element face 5\n"
    "property list uchar int vertex_indices\n"
    "element camera 1\n"
    "property float view_px\n"
    "end_header\n"
    "0 0 0 0 0 1 255 0 0 0.1\n"
    "1 0 0 0 0 1 0 255 0 0.2\n"
    "1 1 0 0 0 1 0 0 255 0.3\n"
    "0 1 0 0 0 1 10 20 30 0.4\n"
    "0.5 0.5 1 0 0 1 1 2 3 0.5\n"
    "4 0 3 2 1\n"
    "3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n"
    "42.5\n";
}  // namespace

TEST_CASE("PLY (ASCII): polygons, attributes, other elements kept, normals recomputed") {
  TempDir dir;
  write_text(dir.file("pyramid.ply"), ascii_ply);
  const MeshFile mesh = read_mesh(dir.file("pyramid.ply"));
  CHECK(mesh.V.rows() == 5);
  CHECK(mesh.polygon_count() == 5);
  CHECK(mesh.F.rows() == 6);  // the quad became two triangles
  CHECK(mesh.vertex_attributes.at("quality")(3) == doctest::Approx(0.4));
  CHECK(mesh.vertex_attributes.at("green")(1) == 255.0);
  // Kept for writing back: the colours as uchar and the quality as a double (as its text was,
  // more digits than a float may be); the positions and normals are written anew.
  CHECK(mesh.ply->elements[0].values.size() == 5 * (3 + 8));
  Vertices U = mesh.V;
  U(4, 2) = 2.0;
  write_mesh(dir.file("out.ply"), mesh, U);
  const std::string text = read_text(dir.file("out.ply"));
  CHECK(text.find("comment a tetrahedron with a quad base\n") != std::string::npos);
  CHECK(text.find("element camera 1\nproperty float view_px\nend_header\n") != std::string::npos);
  CHECK(text.find("\n42.5\n") != std::string::npos);
  CHECK(text.find(" 255 0 0 0.1\n") != std::string::npos);
  CHECK(text.find("\n4 0 3 2 1\n") != std::string::npos);  // the quad stays a quad
  const MeshFile back = read_mesh(dir.file("out.ply"));
  CHECK(back.V == U);
  CHECK(back.vertex_attributes.at("red")(0) == 255.0);
  CHECK(back.vertex_attributes.at("quality")(4) == doctest::Approx(0.5));
  // The apex normal was (0, 0, 1) as read: recomputed from the new shape, still unit.
  const Eigen::Vector3d n(back.vertex_attributes.at("nx")(0), back.vertex_attributes.at("ny")(0),
                          back.vertex_attributes.at("nz")(0));
  CHECK(n.norm() == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(n.z() < 0.0);  // vertex 0's faces face down and outward, not up
  write_mesh(dir.file("as.obj"), mesh, U);
  CHECK(read_mesh(dir.file("as.obj")).F == mesh.F);
}

TEST_CASE("PLY (binary little-endian) round trip, and bad PLY files") {
  TempDir dir;
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nelement face 1\nproperty list uchar uint vertex_indices\n"
      "end_header\n";
  const double xyz[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (const auto& v : xyz) {
    bytes.append(reinterpret_cast<const char*>(v), sizeof v);
    bytes.push_back(static_cast<char>(200));
  }
  bytes.push_back(3);
  const uint32_t corners[3] = {0, 1, 2};
  bytes.append(reinterpret_cast<const char*>(corners), sizeof corners);
  write_text(dir.file("tri.ply"), bytes);
  const MeshFile mesh = read_mesh(dir.file("tri.ply"));
  CHECK(mesh.V(1, 0) == 1.0);
  CHECK(mesh.vertex_attributes.at("red")(2) == 200.0);
  // What is kept for writing back is the file's own bytes, less the positions written anew: a
  // uchar a vertex, 13 bytes the face (a vector per record cost tens of bytes more).
  CHECK(mesh.ply->elements[0].values.size() == 3);
  CHECK(mesh.ply->elements[1].values.size() == 13);
  Vertices U = mesh.V * 2.0;
  write_mesh(dir.file("out.ply"), mesh, U);
  const std::string out = read_text(dir.file("out.ply"));
  CHECK(out.size() == bytes.size());
  CHECK(read_mesh(dir.file("out.ply")).V == U);

  auto error_of = [&](const std::string& text) { return reading_error(dir.file("bad.ply"), text); };
  CHECK(error_of("ply\nformat binary_big_endian 1.0\nend_header\n").find("no vertex element") !=
        std::string::npos);
  CHECK(error_of("ply\nformat binary_middle_endian 1.0\nend_header\n").find("unknown PLY format") !=
        std::string::npos);
  CHECK(error_of("ply\nformat ascii 1.0\nelement vertex 1\n").find("no end_header") != std::string::npos);
  CHECK(error_of(
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 "
            "7\n")
            .find("vertex index 7 out of range") != std::string::npos);
  CHECK(error_of(
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
            "end_header\n0 0 0\n1 0\n")
            .find("ends inside the vertex data") != std::string::npos);
  CHECK(error_of("plx\n").find(":1: not a PLY file") != std::string::npos);
}

TEST_CASE(
    "hostile PLY: NaN and fractional indices, counts the file cannot hold, counts that are no integer") {
  TempDir dir;
  auto error_of = [&](const std::string& text) { return reading_error(dir.file("bad.ply"), text); };
  // A float face list holding a NaN index: NaN compares false with every bound.
  std::string nan_index =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  nan_index.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  nan_index.push_back(3);
  const float corners[3] = {0.0f, std::nanf(""), 2.0f};
  nan_index.append(reinterpret_cast<const char*>(corners), sizeof corners);
  CHECK(error_of(nan_index).find("vertex index nan out of range") != std::string::npos);

  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  CHECK(error_of(header + "3 0 1.9 2\n").find("vertex index 1.9, not a whole number") != std::string::npos);
  CHECK(error_of(header + "3.9 0 1 2\n").find("'3.9' in the face data is not a uchar") != std::string::npos);
  // A value its declared type cannot hold could not be written back in that type.
  const std::string typed =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property short s\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  CHECK(error_of(typed + "0 0 0 1\n1 0 0 70000\n0 1 0 1\n3 0 1 2\n")
            .find("'70000' in the vertex data is not a short") != std::string::npos);
  CHECK(error_of(typed + "0 0 0 1\n1 0 0 1.5\n0 1 0 1\n3 0 1 2\n")
            .find("'1.5' in the vertex data is not a short") != std::string::npos);
  CHECK(error_of(typed + "0 0 1e39 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n")
            .find("'1e39' in the vertex data is not a float") != std::string::npos);

  // 100 million vertices declared in a file of a few hundred bytes: refused before allocating.
  const std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n0000";
  CHECK(error_of(huge).find("declares 100000000 vertex records, but the 4 bytes after it hold at most 0") !=
        std::string::npos);
  CHECK(error_of("ply\nformat ascii 1.0\nelement junk 1000000000\nelement vertex 0\nend_header\n")
            .find("declares 1000000000 junk records") != std::string::npos);
  CHECK(error_of("ply\nformat ascii 1.0\nelement vertex 4e3\nend_header\n")
            .find(":3: expected 'element NAME COUNT'") != std::string::npos);
  CHECK(error_of("ply\nformat ascii 1.0\nelement vertex 18446744073709551616\nend_header\n")
            .find("expected 'element NAME COUNT'") != std::string::npos);
}

TEST_CASE("PLY positions of an integer type are written as double, not cast") {
  TempDir dir;
  write_text(
      dir.file("int.ply"),
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty int x\nproperty int y\n"
      "property short z\nproperty uchar red\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n" +
          [] {
            std::string body;
            const int32_t xy[3][2] = {{0, 0}, {100, 0}, {0, 100}};
            for (const auto& v : xy) {
              body.append(reinterpret_cast<const char*>(v), sizeof v);
              const int16_t z = 0;
              body.append(reinterpret_cast<const char*>(&z), sizeof z);
              body.push_back(9);
            }
            body.push_back(3);
            const int32_t corners[3] = {0, 1, 2};
            body.append(reinterpret_cast<const char*>(corners), sizeof corners);
            return body;
          }());
  const MeshFile mesh = read_mesh(dir.file("int.ply"));
  REQUIRE(mesh.ply);
  CHECK(ply_widened_properties(*mesh.ply) == std::vector<std::string>{"x", "y", "z"});
  Vertices U = mesh.V;
  U.row(1) << -50.25, 300.5, 1.5;  // an int x could not hold these; a short z even less
  write_mesh(dir.file("out.ply"), mesh, U);
  const MeshFile back = read_mesh(dir.file("out.ply"));
  CHECK(back.V == U);
  CHECK(back.vertex_attributes.at("red")(1) == 9.0);
  CHECK(read_text(dir.file("out.ply"))
            .find("property double x\nproperty double y\nproperty double z\nproperty uchar red") !=
        std::string::npos);
}

TEST_CASE("binary big-endian PLY: read, and written back big-endian byte for byte") {
  TempDir dir;
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property double z\nproperty short s\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  auto big = [&](const auto& value) {
    char raw[sizeof value];
    std::memcpy(raw, &value, sizeof value);
    for (size_t k = sizeof value; k > 0; --k) bytes.push_back(raw[k - 1]);
  };
  const float xy[3][2] = {{0.0f, 0.5f}, {1.25f, 0.0f}, {0.0f, -2.0f}};
  for (int v = 0; v < 3; ++v) {
    big(xy[v][0]);
    big(xy[v][1]);
    big(0.125 * v);
    big(static_cast<int16_t>(-300 + v));
  }
  bytes.push_back(3);
  for (const int32_t corner : {0, 1, 2}) big(corner);
  write_text(dir.file("big.ply"), bytes);
  const MeshFile mesh = read_mesh(dir.file("big.ply"));
  REQUIRE(mesh.V.rows() == 3);
  CHECK(mesh.V.row(1) == Eigen::RowVector3d(1.25, 0.0, 0.125));
  CHECK(mesh.V.row(2) == Eigen::RowVector3d(0.0, -2.0, 0.25));
  CHECK(mesh.vertex_attributes.at("s")(2) == -298.0);
  CHECK(mesh.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  write_mesh(dir.file("back.ply"), mesh, mesh.V);
  CHECK(read_text(dir.file("back.ply")) == bytes);
  CHECK(reading_error(dir.file("cut.ply"), bytes.substr(0, bytes.size() - 3))
            .find("ends inside the face data") != std::string::npos);
}
