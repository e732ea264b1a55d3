// STL, binary and ASCII: round trips that keep what the file holds, welding that makes a printed
// part one surface again, and bad files refused with one line naming the file.
#include <cstring>

#include <doctest/doctest.h>

#include "cubist/sample_meshes.h"
#include "cubist/weld.h"
#include "io/stl_io.h"
#include "test_files.h"

using namespace cubist;
using cubist::testing::read_text;
using cubist::testing::reading_error;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::write_text;

namespace {

const char* ascii_triangle_pair =
    "solid two triangles\n"
    "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 1 1 0\n endloop\nendfacet\n"
    "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 1 0\n  vertex 0 1 0.5\n endloop\nendfacet\n"
    "endsolid two triangles\n";

}  // namespace

TEST_CASE("binary STL: a triangle soup in, the same layout, header and attributes out") {
  TempDir dir;
  const TriangleMesh sphere = icosphere(1);
  write_mesh(dir.file("a.stl"), make_mesh_file(sphere.V, sphere.F), sphere.V);
  const std::string first = read_text(dir.file("a.stl"));
  CHECK(first.size() == 84 + 50 * static_cast<size_t>(sphere.F.rows()));
  const MeshFile m = read_mesh(dir.file("a.stl"));
  REQUIRE(m.stl);
  CHECK(m.stl->binary);
  CHECK(m.V.rows() == 3 * sphere.F.rows());
  CHECK(m.F.rows() == sphere.F.rows());
  for (Eigen::Index f = 0; f < sphere.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        CHECK(m.V(m.F(f, k), c) == static_cast<double>(static_cast<float>(sphere.V(sphere.F(f, k), c))));
  // Written back: the same bytes (normals recomputed from the same positions), the header kept.
  std::string named = first;
  named.replace(0, 11, "from a tool");
  write_text(dir.file("named.stl"), named);
  const MeshFile n = read_mesh(dir.file("named.stl"));
  write_mesh(dir.file("b.stl"), n, n.V);
  write_mesh(dir.file("b2.stl"), read_mesh(dir.file("b.stl")), n.V);
  CHECK(read_text(dir.file("b.stl")).substr(0, 84) == named.substr(0, 84));
  CHECK(read_text(dir.file("b2.stl")) == read_text(dir.file("b.stl")));
  // Welded, it is the sphere again.
  const Weld w = weld_vertices(m.V, m.F, 0.0);
  CHECK(w.V.rows() == sphere.V.rows());
  CHECK(w.components == 1);
  // An attribute word survives a round trip.
  std::string coloured = read_text(dir.file("b.stl"));
  const uint16_t colour = 0x7c1f;
  std::memcpy(coloured.data() + 84 + 48, &colour, 2);
  write_text(dir.file("c.stl"), coloured);
  const MeshFile c = read_mesh(dir.file("c.stl"));
  write_mesh(dir.file("d.stl"), c, c.V);
  CHECK(read_text(dir.file("d.stl")) == coloured);
}

TEST_CASE("ASCII STL: read with its name, written back as ASCII, positions exact") {
  TempDir dir;
  write_text(dir.file("a.stl"), ascii_triangle_pair);
  const MeshFile m = read_mesh(dir.file("a.stl"));
  REQUIRE(m.stl);
  CHECK_FALSE(m.stl->binary);
  CHECK(m.stl->name == "two triangles");
  REQUIRE(m.V.rows() == 6);
  CHECK(m.V(5, 2) == 0.5);
  Vertices U = m.V;
  U(1, 0) = 0.1 + 0.2;  // no shortest decimal of few digits
  write_mesh(dir.file("b.stl"), m, U);
  const std::string text = read_text(dir.file("b.stl"));
  CHECK(text.rfind("solid two triangles\nfacet normal", 0) == 0);
  CHECK(read_mesh(dir.file("b.stl")).V == U);
  // To another format and back to STL: binary, the same triangles.
  write_mesh(dir.file("c.obj"), m, m.V);
  const MeshFile obj = read_mesh(dir.file("c.obj"));
  write_mesh(dir.file("d.stl"), obj, obj.V);
  const MeshFile back = read_mesh(dir.file("d.stl"));
  CHECK(back.stl->binary);
  CHECK(back.V == m.V);
}

TEST_CASE("bad STL files: one line naming the file and the problem") {
  TempDir dir;
  const TriangleMesh sphere = icosphere(0);
  write_mesh(dir.file("good.stl"), make_mesh_file(sphere.V, sphere.F), sphere.V);
  const std::string good = read_text(dir.file("good.stl"));
  const std::string path = dir.file("bad.stl");
  CHECK(reading_error(path, good.substr(0, good.size() - 10))
            .find("promises 20 triangles (1084 bytes), the file has 1074") != std::string::npos);
  std::string more = good;
  const uint32_t count = 21;
  std::memcpy(more.data() + 80, &count, 4);
  CHECK(reading_error(path, more).find("promises 21 triangles") != std::string::npos);
  std::string nan = good;
  const float not_a_number = std::nanf("");
  std::memcpy(nan.data() + 84 + 50 * 3 + 12 + 4, &not_a_number, 4);
  CHECK(reading_error(path, nan).find("bad.stl: triangle 3 has a non-finite coordinate") !=
        std::string::npos);
  std::string zero = good.substr(0, 84);
  std::memset(zero.data() + 80, 0, 4);
  CHECK(reading_error(path, zero).find("no faces") != std::string::npos);
  CHECK(reading_error(path, "hello").find("not an STL file") != std::string::npos);
  const std::string pair = ascii_triangle_pair;
  CHECK(reading_error(path, pair.substr(0, pair.rfind("endsolid"))).find("ends before 'endsolid'") !=
        std::string::npos);
  std::string two_corners = pair;
  two_corners.erase(two_corners.find("  vertex 1 1 0\n"), 15);
  CHECK(reading_error(path, two_corners).find("bad.stl:6: a facet needs three vertices, this one has 2") !=
        std::string::npos);
  CHECK(reading_error(path, "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 nan\n")
            .find("bad.stl:4:") != std::string::npos);
  CHECK(reading_error(path, "solid x\nfacet normal 0 0\n")
            .find("bad.stl:2: expected 'facet normal nx ny nz'") != std::string::npos);
  // A facet left open would shift every later triangle by its corners.
  std::string unended = pair;
  unended.erase(unended.find("endfacet\n"), 9);
  CHECK(reading_error(path, unended).find("bad.stl:8: a new facet, but the facet of line 2 has no 'endfacet'") !=
        std::string::npos);
  CHECK(reading_error(path, "solid x\n  vertex 0 0 0\nendsolid\n").find("bad.stl:2: 'vertex' outside a facet") !=
        std::string::npos);
}

TEST_CASE("cubist stylize on an STL: welded into one surface, written as STL in the file's layout") {
  TempDir dir;
  const TriangleMesh blob3 = blob(3);
  write_mesh(dir.file("part.stl"), make_mesh_file(blob3.V, blob3.F), blob3.V);
  const std::string out = dir.file("cubic.stl");
  const testing::Run run = run_cubist("stylize '" + dir.file("part.stl") + "' -o '" + out +
                                      "' --anchor bottom --stats '" + dir.file("s.json") + "'");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("welded " + std::to_string(3 * blob3.F.rows() - blob3.V.rows()) + " vertices") !=
        std::string::npos);
  const MeshFile result = read_mesh(out);
  REQUIRE(result.V.rows() == 3 * blob3.F.rows());
  const MeshFile input = read_mesh(dir.file("part.stl"));
  const Weld w = weld_vertices(input.V, input.F, 0.0);
  for (Eigen::Index v = 0; v < result.V.rows(); ++v)
    CHECK(result.V.row(v) == result.V.row(w.first_copy[w.of_input[v]]));
  // On the build plate: STL's up is z, and the lowest point stays where it was (to float precision).
  const std::string stats = read_text(dir.file("s.json"));
  CHECK(stats.find("\"anchor\": \"bottom\"") != std::string::npos);
  CHECK(stats.find("\"up_axis\": \"z\"") != std::string::npos);
  CHECK(std::abs(result.V.col(2).minCoeff() - input.V.col(2).minCoeff()) < 1e-6);
}
