// Colours, texture coordinates and normals carried between OBJ, PLY and glTF, and through
// `cubist subdivide`; what a format cannot hold is named.
#include <algorithm>
#include <cmath>
#include <sstream>

#include <doctest/doctest.h>

#include "cubist/sample_meshes.h"
#include "cubist/subdivide.h"
#include "test_files.h"

using namespace cubist;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::write_text;

namespace {

// A PLY of a small sphere with normals, 8-bit colours and texture coordinates s, t.
std::string attributed_ply(const TriangleMesh& m) {
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex " + std::to_string(m.V.rows()) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property float s\nproperty float t\nelement face " +
      std::to_string(m.F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::RowVector3d p = m.V.row(i), n = p.normalized();
    text += std::to_string(p(0)) + ' ' + std::to_string(p(1)) + ' ' + std::to_string(p(2)) + ' ' +
            std::to_string(n(0)) + ' ' + std::to_string(n(1)) + ' ' + std::to_string(n(2)) + ' ' +
            std::to_string(i % 256) + ' ' + std::to_string((7 * i) % 256) + " 255 " +
            std::to_string(0.25 * p(0) + 0.5) + ' ' + std::to_string(0.125 * static_cast<double>(i)) + '\n';
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    text += "3 " + std::to_string(m.F(f, 0)) + ' ' + std::to_string(m.F(f, 1)) + ' ' +
            std::to_string(m.F(f, 2)) + '\n';
  return text;
}

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

}  // namespace

TEST_CASE("colours, texture coordinates and normals go from PLY to OBJ and glTF and back") {
  TempDir dir;
  write_text(dir.file("ball.ply"), attributed_ply(icosphere(1)));
  const MeshFile ply = read_mesh(dir.file("ball.ply"));
  REQUIRE(ply.colours.rows() == ply.V.rows());
  REQUIRE(ply.texcoords.rows() == ply.V.rows());
  CHECK(ply.normals);
  CHECK(ply.colours(3, 0) == doctest::Approx(3.0 / 255.0));
  CHECK(ply.colours.col(2).minCoeff() == 1.0);
  CHECK(lost_in_conversion(ply, MeshFormat::obj).empty());
  CHECK(lost_in_conversion(ply, MeshFormat::glb).empty());
  const std::vector<std::string> to_off = lost_in_conversion(ply, MeshFormat::off);
  for (const char* what : {"texture coordinates", "normals", "vertex colours"}) CHECK(contains(to_off, what));

  write_mesh(dir.file("ball.obj"), ply, ply.V);
  const MeshFile obj = read_mesh(dir.file("ball.obj"));
  CHECK(obj.colours == ply.colours);  // exact: written as shortest round-trip decimals
  CHECK(obj.texcoords == ply.texcoords);
  CHECK(obj.normals);
  CHECK(obj.V == ply.V);

  write_mesh(dir.file("ball.glb"), ply, ply.V);
  const MeshFile glb = read_mesh(dir.file("ball.glb"));
  CHECK((glb.colours - ply.colours).cwiseAbs().maxCoeff() < 1e-7);  // float in glTF
  CHECK((glb.texcoords - ply.texcoords).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(glb.normals);

  // And on from glTF and OBJ to a PLY written by cubist: 8-bit colours, double coordinates.
  write_mesh(dir.file("from_glb.ply"), glb, glb.V);
  const MeshFile back = read_mesh(dir.file("from_glb.ply"));
  CHECK((back.colours - ply.colours).cwiseAbs().maxCoeff() < 0.5 / 255.0);
  CHECK(back.texcoords == glb.texcoords);
  CHECK(back.normals);
  write_mesh(dir.file("from_obj.glb"), obj, obj.V);
  CHECK((read_mesh(dir.file("from_obj.glb")).texcoords - obj.texcoords).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("an OBJ's texture coordinates go to other formats only where they are one per vertex") {
  TempDir dir;
  write_text(dir.file("quad.obj"),
             "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
  const MeshFile quad = read_mesh(dir.file("quad.obj"));
  REQUIRE(quad.texcoords.rows() == 4);
  CHECK(quad.texcoords.row(2) == Eigen::RowVector2d(1, 1));
  CHECK(quad.colours.row(3) == Eigen::RowVector3d(1, 1, 1));
  CHECK(lost_in_conversion(quad, MeshFormat::ply).empty());
  write_mesh(dir.file("quad.ply"), quad, quad.V);  // OBJ -> PLY: 8-bit colours, exact UVs
  const MeshFile ply = read_mesh(dir.file("quad.ply"));
  CHECK(ply.texcoords == quad.texcoords);
  CHECK(ply.colours == quad.colours);              // 0 and 1 survive 8 bits exactly
  write_mesh(dir.file("quad.glb"), quad, quad.V);  // OBJ -> glTF -> OBJ
  const MeshFile glb = read_mesh(dir.file("quad.glb"));
  write_mesh(dir.file("again.obj"), glb, glb.V);
  const MeshFile again = read_mesh(dir.file("again.obj"));
  CHECK(again.texcoords == glb.texcoords);
  CHECK(again.colours == glb.colours);
  CHECK((again.texcoords - quad.texcoords).cwiseAbs().maxCoeff() < 1e-7);

  write_text(dir.file("seam.obj"),
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
             "f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n");  // vertex 1 has two
  const MeshFile seam = read_mesh(dir.file("seam.obj"));
  CHECK(seam.texcoords.rows() == 0);
  CHECK(seam.texcoords_at_seams);
  CHECK(lost_in_conversion(seam, MeshFormat::glb).empty());  // split at the seam, as exporters do
}

TEST_CASE("UV seams survive conversion: a vertex per distinct (vertex, UV) corner, the seam closed") {
  // A cube whose every face has texture coordinates of its own (a seam along every edge), as a
  // textured model's UV islands are; stylized and written as glTF and PLY.
  TempDir dir;
  std::ostringstream obj;
  obj << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
  const int quads[6][4] = {{1, 4, 3, 2}, {5, 6, 7, 8}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 4, 8, 7}, {4, 1, 5, 8}};
  for (int q = 0; q < 6; ++q)
    for (int k = 0; k < 4; ++k) obj << "vt " << 0.1 * q + 0.05 * (k % 2) << " " << 0.05 * (k / 2) << "\n";
  for (int q = 0; q < 6; ++q) {
    obj << "f";
    for (int k = 0; k < 4; ++k) obj << " " << quads[q][k] << "/" << 4 * q + k + 1;
    obj << "\n";
  }
  write_text(dir.file("box.obj"), obj.str());
  const MeshFile box = read_mesh(dir.file("box.obj"));
  REQUIRE(box.texcoords_at_seams);
  for (const char* name : {"box.glb", "box.ply"}) {
    CAPTURE(name);
    const cubist::testing::Run run = cubist::testing::run_cubist("stylize '" + dir.file("box.obj") + "' -o '" + dir.file(name) + "' -q");
    CAPTURE(run.output);
    REQUIRE(run.exit_code == 0);
    CHECK(run.output.find("texture coordinates") == std::string::npos);  // nothing said lost
    const MeshFile out = read_mesh(dir.file(name));
    REQUIRE(out.texcoords.rows() == 24);  // 6 faces x 4 corners, each its own UV
    REQUIRE(out.F.rows() == box.F.rows());
    // Corner by corner: the OBJ's UV (as the target's precision holds it) and, for every copy
    // of a vertex, one position: the seam stays closed.
    std::vector<Eigen::RowVector3d> position_of(8, Eigen::RowVector3d::Constant(std::nan("")));
    for (Eigen::Index t = 0; t < box.F.rows(); ++t)
      for (int c = 0; c < 3; ++c) {
        const int k = [&] {  // the corner of polygon t / 2 that the fan put here
          const int p = static_cast<int>(t / 2), fan[2][3] = {{0, 1, 2}, {0, 2, 3}};
          return box.polygon_offsets[p] + fan[t % 2][c];
        }();
        const Eigen::RowVector2d expected = box.texcoord_table.row(box.corner_texcoord[k]);
        CHECK((out.texcoords.row(out.F(t, c)) - expected).cwiseAbs().maxCoeff() < 1e-7);
        const int v = box.F(t, c);
        if (std::isnan(position_of[v](0))) position_of[v] = out.V.row(out.F(t, c));
        CHECK(out.V.row(out.F(t, c)) == position_of[v]);
      }
  }
}

TEST_CASE("cubist subdivide interpolates colours and texture coordinates") {
  TempDir dir;
  const TriangleMesh ball = icosphere(1);
  write_text(dir.file("ball.ply"), attributed_ply(ball));
  const auto run = run_cubist("subdivide '" + dir.file("ball.ply") + "' -o '" + dir.file("finer.ply") + "'");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("not carried") == std::string::npos);
  const MeshFile coarse = read_mesh(dir.file("ball.ply")), finer = read_mesh(dir.file("finer.ply"));
  const TriangleMesh expected = subdivide_midpoint(coarse.V, coarse.F);
  REQUIRE(finer.V.rows() == expected.V.rows());
  CHECK(finer.F == expected.F);
  const Eigen::MatrixXd texcoords = subdivide_values(coarse.F, coarse.texcoords);
  CHECK((finer.texcoords - texcoords).cwiseAbs().maxCoeff() == 0.0);
  const Eigen::MatrixXd colours = subdivide_values(coarse.F, coarse.colours);
  CHECK((finer.colours - colours).cwiseAbs().maxCoeff() <= 0.5 / 255.0 + 1e-12);  // 8-bit again
  CHECK(finer.normals);
  // A new vertex halfway along the first face's first edge has the mean of its ends.
  const int a = coarse.F(0, 0), b = coarse.F(0, 1), ab = expected.F(0, 1);
  CHECK(finer.texcoords.row(ab) == 0.5 * (coarse.texcoords.row(a) + coarse.texcoords.row(b)));
}
