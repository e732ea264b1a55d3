// OBJ and OFF reading, writing and round trips; bad files get errors naming file and line.
#include <cstring>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "io/atomic_file.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "io/obj_io.h"
#include "io/ply_io.h"
#include "io/surface_stash.h"
#include "io/text_reader.h"
#include "test_files.h"

using namespace cubist;
using cubist::testing::read_text;
using cubist::testing::TempDir;
using cubist::testing::write_text;

using cubist::testing::reading_error;

namespace {

const char* textured_quad_obj =
    "# a textured cube corner\n"
    "mtllib box.mtl\n"
    "o Box\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0 0.5 0.25 1\n"
    "v 0 1 0\n"
    "v 0 0 1\n"
    "vt 0 0\n"
    "vt 1 0\n"
    "vt 1 1\n"
    "vt 0 1\n"
    "vn 0 0 -1\n"
    "vn 7 7 7\n"
    "g bottom\n"
    "usemtl wood\n"
    "s off\n"
    "f 1/1/1 4/4/1 3/3/1 2/2/1\n"
    "g sides\n"
    "f -5/1 -4/2 -1/3\n"
    "f 1//1 5//1 4//1\n";

std::string error_of(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("OBJ: polygons, texture coordinates, relative indices, vertex colours") {
  TempDir dir;
  write_text(dir.file("box.obj"), textured_quad_obj);
  const MeshFile mesh = read_mesh(dir.file("box.obj"));
  CHECK(mesh.V.rows() == 5);
  CHECK(mesh.polygon_count() == 3);
  CHECK(mesh.F.rows() == 4);  // the quad became two triangles
  CHECK(mesh.F.row(0) == Eigen::RowVector3i(0, 3, 2));
  CHECK(mesh.F.row(1) == Eigen::RowVector3i(0, 2, 1));
  CHECK(mesh.F.row(2) == Eigen::RowVector3i(0, 1, 4));  // -5, -4, -1 of 5 vertices
  CHECK(mesh.V.row(2) == Eigen::RowVector3d(1, 1, 0));
  REQUIRE(mesh.obj);
  CHECK(mesh.obj->normal_count == 2);
}

TEST_CASE("OBJ written back keeps every line but positions and stale normals") {
  TempDir dir;
  write_text(dir.file("box.obj"), textured_quad_obj);
  const MeshFile mesh = read_mesh(dir.file("box.obj"));
  Vertices U = mesh.V;
  U.col(2) *= 2.0;  // the quad face stays in z = 0, its normal -z
  U(4, 2) = 3.5;
  write_mesh(dir.file("out.obj"), mesh, U);
  const std::string out = read_text(dir.file("out.obj"));
  CHECK(out.find("# a textured cube corner\n") != std::string::npos);
  CHECK(out.find("mtllib box.mtl\no Box\n") != std::string::npos);
  CHECK(out.find("usemtl wood\n") != std::string::npos);
  CHECK(out.find("f 1/1/1 4/4/1 3/3/1 2/2/1\n") != std::string::npos);  // the quad stays a quad
  CHECK(out.find("f -5/1 -4/2 -1/3\n") != std::string::npos);
  CHECK(out.find("vt 1 1\n") != std::string::npos);
  CHECK(out.find("v 0 0 3.5\n") != std::string::npos);
  CHECK(out.find("v 1 1 0 0.5 0.25 1\n") != std::string::npos);  // colours kept
  CHECK(out.find("vn 7 7 7\n") != std::string::npos);            // no corner uses it: left as it was
  // Normal 1 is used by the quad and by the third face (a side face, normal -x): recomputed.
  CHECK(out.find("vn 0 0 -1\n") == std::string::npos);
  const MeshFile back = read_mesh(dir.file("out.obj"));
  CHECK(back.V == U);  // shortest round-trip formatting loses nothing
  CHECK(back.F == mesh.F);
}

TEST_CASE("OBJ normals that start part way through the faces, and none at all") {
  TempDir dir;
  // The first face names no normal; the normal comes after it.
  write_text(
      dir.file("late.obj"),
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nvn 1 2 3\nf 1//1 4//1 2//1\nf 2  4 3 # two blanks\n");
  const MeshFile late = read_mesh(dir.file("late.obj"));
  REQUIRE(late.obj);
  const ObjData& kept = *late.obj;
  CHECK(kept.corner_normal == std::vector<int>{-1, -1, -1, 0, 0, 0, -1, -1, -1});
  CHECK(kept.line_kind.size() == kept.lines.size());
  CHECK(kept.line_kind[5] == ObjData::Line::normal);
  CHECK(kept.lines[5].empty());  // named by a corner: written again from the positions
  // Faces that are written again to the byte keep no text; the one with two blanks does.
  CHECK(kept.line_kind[4] == ObjData::Line::face);
  CHECK(kept.lines[4].empty());
  CHECK(kept.lines[6].empty());
  CHECK(kept.lines[7] == "f 2  4 3 # two blanks");
  Vertices U = late.V;
  U(3, 2) = 2.0;
  write_mesh(dir.file("late_out.obj"), late, U);
  const std::string out = read_text(dir.file("late_out.obj"));
  // Face 2, (0,0,0) (0,0,2) (1,0,0), lies in y = 0 and faces +y.
  CHECK(out.find("vn 0 1 0\n") != std::string::npos);
  CHECK(out.find("f 1 2 3\nvn 0 1 0\nf 1//1 4//1 2//1\nf 2  4 3 # two blanks\n") != std::string::npos);
  CHECK(out.find("v 0 0 2\n") != std::string::npos);

  write_text(dir.file("plain.obj"), "v 0 0 0 1\nv 1 0 0\nv 0 1 0 0.5\nf 1 2 3\n");
  const MeshFile plain = read_mesh(dir.file("plain.obj"));
  REQUIRE(plain.obj);
  CHECK(plain.obj->corner_normal.empty());
  CHECK(plain.obj->vertex_tail.size() == 3);
  CHECK(plain.obj->vertex_tail[0] == " 1");
  CHECK(plain.obj->vertex_tail[1].empty());
  CHECK(plain.obj->vertex_tail[2] == " 0.5");
  write_mesh(dir.file("plain_out.obj"), plain, plain.V);
  CHECK(read_text(dir.file("plain_out.obj")) == "v 0 0 0 1\nv 1 0 0\nv 0 1 0 0.5\nf 1 2 3\n");
}

TEST_CASE("OBJ's kept lines: every line back whole, however far the text runs past each 2^low_bits") {
  // The ends are kept in low_bits bits and the passes of each multiple beside them: with four
  // bits the text passes 16 many times, by one line at a time and by one line over several.
  for (const int low_bits : {4, 32}) {
    CAPTURE(low_bits);
    TextLines lines(low_bits);
    std::vector<std::string> expected;
    for (int i = 0; i < 200; ++i) {
      const std::size_t length = i % 7 == 0 ? 0 : (i % 13 == 0 ? 40 + i : static_cast<std::size_t>(i % 11));
      expected.push_back(std::string(length, static_cast<char>('a' + i % 26)));
      lines.push_back(expected.back());
    }
    REQUIRE(lines.size() == expected.size());
    std::size_t characters = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      CHECK(lines[i] == expected[i]);
      characters += expected[i].size();
    }
    CHECK(lines.characters() == characters);
    CHECK(characters > 100 * 16);  // many passes of 16
  }
}

TEST_CASE("OFF in and out, and format conversion") {
  TempDir dir;
  write_text(dir.file("tet.off"),
             "OFF\n# a tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3 255 0 0\n");
  const MeshFile tet = read_mesh(dir.file("tet.off"));
  CHECK(tet.V.rows() == 4);
  CHECK(tet.F.rows() == 4);
  write_mesh(dir.file("tet.obj"), tet, tet.V);
  const MeshFile as_obj = read_mesh(dir.file("tet.obj"));
  CHECK(as_obj.V == tet.V);
  CHECK(as_obj.F == tet.F);
  write_mesh(dir.file("again.off"), as_obj, as_obj.V);
  CHECK(read_mesh(dir.file("again.off")).F == tet.F);
  write_mesh(dir.file("plain.ply"), as_obj, as_obj.V);  // a plain PLY from a non-PLY source
  const MeshFile ply = read_mesh(dir.file("plain.ply"));
  CHECK(ply.V == tet.V);
  CHECK(ply.F == tet.F);
}

TEST_CASE("bad files name the file, the line and the problem") {
  TempDir dir;
  auto check_error = [&](const char* name, const std::string& text, const std::string& expected) {
    const std::string path = dir.file(name);
    write_text(path, text);
    const std::string message = error_of(path);
    CAPTURE(message);
    CHECK(message.find(path) == 0);
    CHECK(message.find(expected) != std::string::npos);
  };
  check_error("bad_number.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", ":2: cannot read coordinate 'x'");
  check_error("short_vertex.obj", "v 0 0\n", ":1: a vertex needs three coordinates");
  check_error("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n", ":3: non-finite coordinate");
  check_error("inf.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n", ":2: cannot read coordinate");
  check_error("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4: vertex index out of range");
  check_error("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: vertex index 0");
  check_error("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", ":3: a face needs at least 3 vertices");
  check_error("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", ":4: texture coordinate index");
  check_error("noface.obj", "v 0 0 0\nv 1 0 0\n", ": no faces");
  check_error("off_count.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n", "the file ends before that");
  check_error("off_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
              ":6: vertex index 7 out of range");
  check_error("off_header.off", "PLY\n", ":1: not an OFF file");
  CHECK(error_of(dir.file("missing.obj")).find("no such file") != std::string::npos);
  CHECK(error_of(dir.file("mesh.3ds")).find("unknown mesh format") != std::string::npos);
}

TEST_CASE("atomic writes leave no temporary file and keep the old file on failure") {
  TempDir dir;
  write_file_atomically(dir.file("a.txt"), "first");
  write_file_atomically(dir.file("a.txt"), "second");
  CHECK(read_text(dir.file("a.txt")) == "second");
  CHECK(dir.entry_count() == 1);
  CHECK_THROWS_AS(write_file_atomically(dir.file("no/such/folder/b.txt"), "x"), InputError);
  const MeshFile tiny = make_mesh_file(Vertices::Identity(3, 3), Faces(Eigen::RowVector3i(0, 1, 2)));
  Vertices bad = tiny.V;
  bad(0, 0) = std::nan("");
  CHECK_THROWS(write_mesh(dir.file("a.txt.obj"), tiny, bad));
  CHECK(dir.entry_count() == 1);
}

TEST_CASE(
    "hostile OBJ and OFF: indices past int, a byte order mark, CR-only lines, bad OFF headers and counts") {
  TempDir dir;
  auto error_of = [&](const std::string& name, const std::string& text) {
    return reading_error(dir.file(name), text);
  };
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  // 4294967300 is 4 once narrowed to 32 bits.
  CHECK(error_of("big.obj", triangle + "v 1 1 0\nf 1 2 4294967300\n")
            .find(":5: vertex index 4294967300 out of range") != std::string::npos);
  write_text(dir.file("bom.obj"), "\xEF\xBB\xBF" + triangle + "f 1 2 3\n");
  CHECK(read_mesh(dir.file("bom.obj")).V.rows() == 3);
  write_text(dir.file("cr.obj"), "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r");
  const MeshFile cr = read_mesh(dir.file("cr.obj"));
  CHECK(cr.V.rows() == 3);
  CHECK(cr.F.rows() == 1);
  CHECK(error_of("a.off", "NOTANOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find(":1: not an OFF file") !=
        std::string::npos);
  CHECK(error_of("b.off", "4OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find(":1: not an OFF file") !=
        std::string::npos);
  CHECK(error_of("c.off", "OFF\n9223372036854775000 9223372036854775000 0\n0 0 0\n")
            .find("the header promises") != std::string::npos);
}

TEST_CASE("lines end at LF, CR LF or a lone CR, after an optional byte order mark") {
  using Lines = std::vector<std::string_view>;
  CHECK(line_views("") == Lines{});
  CHECK(line_views("a") == Lines{"a"});
  CHECK(line_views("a\n") == Lines{"a"});
  CHECK(line_views("\xEF\xBB\xBF" "a\nb") == Lines{"a", "b"});
  CHECK(line_views("a\r\nb\rc\n\nd\r") == Lines{"a", "b", "c", "", "d"});
  CHECK(line_views("a\n\rb") == Lines{"a", "", "b"});  // LF then CR: two endings
  CHECK(line_views("\r\r\n\n") == Lines{"", "", ""});
  CHECK(line_views("x\r") == Lines{"x"});
  CHECK(line_views("x y\tz\r\n") == Lines{"x y\tz"});
}

TEST_CASE("inputs the fuzzers and the hostile-input audit found are read or refused, never crash") {
  // tests/fuzz_regressions/<harness>/: every file that once crashed or fooled a reader (tools/fuzz.sh
  // replays them under the sanitizers too).
  int files = 0;
  for (const char* format : {"obj", "off", "ply", "stl"})
    for (const auto& entry :
         std::filesystem::directory_iterator(std::filesystem::path(CUBIST_REGRESSION_DIR) / format)) {
      CAPTURE(entry.path().string());
      ++files;
      try {
        const MeshFile mesh = read_mesh(entry.path().string());
        CHECK(mesh.V.allFinite());
        CHECK(mesh.F.minCoeff() >= 0);
        CHECK(mesh.F.maxCoeff() < mesh.V.rows());
      } catch (const InputError& e) {
        CHECK(std::string(e.what()).find(entry.path().string()) == 0);  // names the file
      }
    }
  CHECK(files >= 7);
}

TEST_CASE("converting between formats names what the target does not get") {
  TempDir dir;
  write_text(dir.file("box.obj"), textured_quad_obj);
  const MeshFile obj = read_mesh(dir.file("box.obj"));
  CHECK(lost_in_conversion(obj, MeshFormat::obj).empty());
  const std::vector<std::string> to_ply = lost_in_conversion(obj, MeshFormat::ply);
  for (const char* what : {"materials", "groups"}) CHECK(std::find(to_ply.begin(), to_ply.end(), what) != to_ply.end());
  for (const std::string& what : to_ply) CHECK(what.find("texture coordinates") == std::string::npos);  // split at seams
  CHECK(std::find(to_ply.begin(), to_ply.end(), "normals") == to_ply.end());  // recomputed there
  const std::vector<std::string> to_off = lost_in_conversion(obj, MeshFormat::off);
  for (const char* what : {"texture coordinates", "normals"})
    CHECK(std::find(to_off.begin(), to_off.end(), what) != to_off.end());
  const std::vector<std::string> to_stl = lost_in_conversion(obj, MeshFormat::stl);
  CHECK(std::find(to_stl.begin(), to_stl.end(), "polygons (split into triangles)") != to_stl.end());
  write_text(dir.file("c.ply"),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nelement note 1\n"
             "property int n\nend_header\n0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n7\n");
  const MeshFile ply = read_mesh(dir.file("c.ply"));
  CHECK(lost_in_conversion(ply, MeshFormat::ply).empty());
  CHECK(lost_in_conversion(ply, MeshFormat::obj) ==
        std::vector<std::string>{"vertex properties red", "elements note"});
}

TEST_CASE("the format registry: every format once, in MeshFormat's order, with the extensions CMake builds for") {
  std::string names;
  for (const MeshFormat format : file_formats()) {
    const MeshFormatInfo& info = format_info(format);
    CHECK(info.format == format);
    REQUIRE(!info.extensions.empty());
    for (const std::string& ext : info.extensions) {
      CHECK(format_from_extension("dir/mesh" + ext) == format);
      std::string upper = ext;
      for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      CHECK(format_from_extension("MESH" + upper) == format);
      CHECK(file_format_list().find(ext) != std::string::npos);
    }
    names.append(names.empty() ? "" : " ").append(info.name);
  }
  CHECK(names == CUBIST_MESH_FILE_FORMATS);  // fuzz/ builds a reader's fuzzer per entry
  CHECK(file_format_list() == ".obj, .off, .ply, .stl, .gltf or .glb");
  CHECK(format_info(MeshFormat::generated).extensions.empty());
  CHECK(format_info(MeshFormat::glb).family == MeshFormat::gltf);
  TempDir dir;
  CHECK(reading_error(dir.file("model.fbx"), "x").find("model.fbx: unknown mesh format '.fbx' (cubist reads and writes " +
                                        file_format_list() + ")") != std::string::npos);
}

TEST_CASE("a generated mesh is of no file's format, and every file format writes and reads it back") {
  TempDir dir;
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Faces F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const MeshFile generated = make_mesh_file(V, F);
  CHECK(generated.format == MeshFormat::generated);
  CHECK(MeshFile{}.format == MeshFormat::generated);
  for (const MeshFormat format : file_formats()) {
    const std::string path = dir.file(std::string("tet.") + format_info(format).name);
    CAPTURE(path);
    CHECK(lost_in_conversion(generated, format).empty());
    write_mesh(path, generated, V);
    const MeshFile back = read_mesh(path);
    CHECK(back.format == format);
    CHECK(lost_in_conversion(back, format).empty());
    // STL keeps three vertices a triangle; the others the vertices as they were.
    CHECK(back.V.rows() == (format == MeshFormat::stl ? 12 : 4));
    CHECK(back.F.rows() == 4);
    CHECK((back.V.colwise().maxCoeff() - V.colwise().maxCoeff()).norm() < 1e-7);
  }
}

TEST_CASE("formats that hold triangles only say the polygons are split") {
  TempDir dir;
  write_text(dir.file("box.obj"), textured_quad_obj);
  const MeshFile obj = read_mesh(dir.file("box.obj"));
  for (const MeshFormat format : file_formats()) {
    CAPTURE(format_info(format).name);
    const std::vector<std::string> lost = lost_in_conversion(obj, format);
    const bool split = std::find(lost.begin(), lost.end(), "polygons (split into triangles)") != lost.end();
    CHECK(split == !format_info(format).holds_polygons);
  }
}

TEST_CASE("a surface stashed while the solver runs comes back exactly") {
  MeshFile soup;  // as an STL reads: float positions, three corners of their own a triangle
  soup.V.resize(6, 3);
  soup.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0.1f, 1, 0;
  soup.polygon_offsets = {0, 3, 6};
  soup.polygon_corners = {0, 1, 2, 3, 4, 5};
  const MeshFile copy = soup;
  SurfaceStash stash = stash_surface(soup);
  CHECK(soup.V.size() == 0);
  CHECK(soup.polygon_offsets.empty());
  CHECK(soup.polygon_corners.empty());
  restore_surface(soup, stash);
  CHECK(soup.V == copy.V);
  CHECK(soup.polygon_offsets == copy.polygon_offsets);
  CHECK(soup.polygon_corners == copy.polygon_corners);

  MeshFile quad;  // doubles that no float holds, a quad, shared corners: kept as they are
  quad.V.resize(4, 3);
  quad.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.1;
  quad.polygon_offsets = {0, 4};
  quad.polygon_corners = {0, 1, 2, 3};
  const MeshFile before = quad;
  stash = stash_surface(quad);
  CHECK(quad.V == before.V);
  CHECK(quad.polygon_offsets == before.polygon_offsets);
  CHECK(quad.polygon_corners.empty());  // 0, 1, 2, 3 is the identity too
  restore_surface(quad, stash);
  CHECK(quad.V == before.V);
  CHECK(quad.polygon_corners == before.polygon_corners);
}
