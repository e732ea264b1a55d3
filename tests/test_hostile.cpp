// Hostile files, as a user who downloaded a model gets them: each class of attack is refused
// with the properties of tests/hostile_run.h, and none makes cubist read outside the file's
// folder or wait on a pipe.
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <doctest/doctest.h>

#include "hostile_run.h"
#include "test_files.h"

using namespace cubist::testing;
namespace fs = std::filesystem;

namespace {

std::string stylize(const std::string& input, const std::string& output, const std::string& options = "") {
  return std::string("'") + CUBIST_EXE + "' stylize '" + input + "' -o '" + output + "' " + options;
}

// A tetrahedron glTF with its buffer in `buffer_uri` (a file beside it unless the URI says
// otherwise), the buffer's bytes written to `buffer_file` when that is not empty.
void tetrahedron_gltf(const std::string& path, const std::string& buffer_uri, const std::string& buffer_file,
                      long byte_length = 72) {
  std::string bytes;
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const unsigned short indices[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  bytes.append(reinterpret_cast<const char*>(positions), sizeof positions);
  bytes.append(reinterpret_cast<const char*>(indices), sizeof indices);
  if (!buffer_file.empty()) write_text(buffer_file, bytes);
  write_text(path, R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":)" + std::to_string(byte_length) +
                       R"(,"uri":")" + buffer_uri + R"("}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":24}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},
              {"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
 "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
}

}  // namespace

TEST_CASE("every kept hostile glTF and GLB is refused: exit 1, one line naming it, bounded, nothing written") {
  TempDir dir;
  fs::create_directory(dir.file("out"));
  int files = 0;
  for (const char* format : {"gltf", "glb"})
    for (const auto& entry : fs::directory_iterator(fs::path(CUBIST_REGRESSION_DIR) / format)) {
      const std::string input = entry.path().string();
      const BoundedRun run = run_bounded(stylize(input, dir.file("out/result.obj")));
      if (run.exit_code == 0) {  // a kept input that once broke the reader may be valid now
        CHECK(fs::exists(dir.file("out/result.obj")));
        fs::remove(dir.file("out/result.obj"));
        continue;
      }
      ++files;
      check_refusal(run, input);
      CHECK(fs::is_empty(dir.file("out")));
    }
  CHECK(files >= 20);
}

TEST_CASE("a glTF's buffer is read only from inside its folder") {
  TempDir dir;
  fs::create_directories(dir.file("model"));
  write_text(dir.file("secret.bin"), std::string(72, 'x'));
  const std::string out = dir.file("model/out.obj");
  SUBCASE("through a symbolic link") {
    fs::create_symlink("../secret.bin", dir.file("model/link.bin"));
    tetrahedron_gltf(dir.file("model/m.gltf"), "link.bin", "");
    check_refusal(run_bounded(stylize(dir.file("model/m.gltf"), out)), dir.file("model/m.gltf"));
    fs::create_symlink("/etc/passwd", dir.file("model/passwd.bin"));
    tetrahedron_gltf(dir.file("model/p.gltf"), "passwd.bin", "");
    check_refusal(run_bounded(stylize(dir.file("model/p.gltf"), out)), dir.file("model/p.gltf"));
  }
  SUBCASE("never from the working folder") {
    tetrahedron_gltf(dir.file("model/m.gltf"), "beside.bin", dir.file("beside.bin"));  // in dir, not model/
    const BoundedRun run = run_bounded("cd '" + dir.file("") + "' && " + stylize(dir.file("model/m.gltf"), out));
    check_refusal(run, dir.file("model/m.gltf"));
  }
  SUBCASE("a link inside the folder is followed") {
    tetrahedron_gltf(dir.file("model/m.gltf"), "sub/../real.bin", dir.file("model/real.bin"));
    fs::create_directories(dir.file("model/sub"));
    const BoundedRun run = run_bounded(stylize(dir.file("model/m.gltf"), out, "-q"));
    CAPTURE(run.output);
    CHECK(run.exit_code == 0);
    CHECK(fs::exists(out));
  }
  CHECK_FALSE(fs::exists(out + ".bin"));
}

TEST_CASE("a buffer file larger than its byteLength is refused before it is read") {
  TempDir dir;
  tetrahedron_gltf(dir.file("m.gltf"), "big.bin", dir.file("big.bin"), 72);
  fs::resize_file(dir.file("big.bin"), std::uintmax_t{2} << 30);  // 2 GiB, sparse: nothing on disk
  const BoundedRun run = run_bounded(stylize(dir.file("m.gltf"), dir.file("out.obj")));
  check_refusal(run, dir.file("m.gltf"));
  CHECK(run.max_rss_kib < 1024 * 1024);
}

TEST_CASE("a pipe named as a buffer or a control file is refused, never waited on") {
  TempDir dir;
  REQUIRE(mkfifo(dir.file("pipe.bin").c_str(), 0600) == 0);
  tetrahedron_gltf(dir.file("m.gltf"), "pipe.bin", "");
  check_refusal(run_bounded(stylize(dir.file("m.gltf"), dir.file("out.obj"))), dir.file("m.gltf"));
  tetrahedron_gltf(dir.file("ok.gltf"), "ok.bin", dir.file("ok.bin"));
  for (const char* option : {"--style", "--lambda-file", "--pin", "--orientation-file"}) {
    CAPTURE(option);
    const BoundedRun run =
        run_bounded(stylize(dir.file("ok.gltf"), dir.file("out.obj"), std::string(option) + " '" + dir.file("pipe.bin") + "'"));
    check_refusal(run, dir.file("pipe.bin"));
    CHECK_FALSE(fs::exists(dir.file("out.obj")));
  }
}

TEST_CASE("an OBJ's mtllib is copied only from its folder, only into the output's, and bounded") {
  TempDir dir;
  fs::create_directories(dir.file("model"));
  fs::create_directories(dir.file("out"));
  write_text(dir.file("secret.mtl"), "newmtl secret\n");
  write_text(dir.file("model/big.mtl"), "newmtl big\n");
  fs::resize_file(dir.file("model/big.mtl"), std::uintmax_t{300} << 20);
  fs::create_symlink("../secret.mtl", dir.file("model/link.mtl"));
  fs::create_directories(dir.file("model/sub"));
  write_text(dir.file("model/sub/nested.mtl"), "newmtl nested\n");
  write_text(dir.file("model/m.obj"),
             "mtllib ../../../../../../etc/passwd ../secret.mtl %2e%2e/x.mtl link.mtl big.mtl sub/nested.mtl\n"
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const BoundedRun run = run_bounded(stylize(dir.file("model/m.obj"), dir.file("out/m.obj")));
  CAPTURE(run.output);
  CHECK(run.exit_code == 0);
  CHECK(run.max_rss_kib < kBaseRssKib + 64 * 1024);  // the 300 MB library is never read
  std::vector<std::string> written;
  for (const auto& entry : fs::recursive_directory_iterator(dir.file("out")))
    written.push_back(fs::relative(entry.path(), dir.file("out")).string());
  CHECK(written == std::vector<std::string>{"m.obj"});
  CHECK_FALSE(fs::exists(dir.file("etc")));
  CHECK(fs::file_size(dir.file("secret.mtl")) == 14);
}

TEST_CASE("every output is checked against every input and every other output before the work") {
  TempDir dir;
  tetrahedron_gltf(dir.file("q.gltf"), "q.bin", dir.file("q.bin"));
  tetrahedron_gltf(dir.file("in.gltf"), "b.bin", dir.file("b.bin"));
  write_text(dir.file("in.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  fs::create_directory(dir.file("folder"));
  const std::string before = read_text(dir.file("b.bin"));
  const std::vector<std::string> refused = {
      stylize(dir.file("in.obj"), dir.file("out.gltf"), "--stats '" + dir.file("out.bin") + "'"),
      stylize(dir.file("in.obj"), dir.file("out.gltf"), "--stats '" + dir.file("out.1.bin") + "'"),
      stylize(dir.file("in.gltf"), dir.file("b.gltf")),  // its buffer would be the input's b.bin
      stylize(dir.file("in.obj"), dir.file("out.obj"), "--stats '" + dir.file("folder") + "'"),
      stylize(dir.file("in.obj"), dir.file("out.obj"), "--lambda-file '" + dir.file("out.obj") + "'"),
      std::string("'") + CUBIST_EXE + "' subdivide '" + dir.file("in.obj") + "' -o '" + dir.file("in.obj") + "'"};
  for (const std::string& command : refused) {
    CAPTURE(command);
    const BoundedRun run = run_bounded(command);
    CAPTURE(run.output);
    CHECK(run.exit_code == 1);
    CHECK((run.output.find("the same file as") != std::string::npos ||
           run.output.find("is a folder") != std::string::npos));
    CHECK_FALSE(fs::exists(dir.file("out.gltf")));
    CHECK_FALSE(fs::exists(dir.file("out.obj")));
    CHECK_FALSE(fs::exists(dir.file("b.gltf")));
  }
  CHECK(read_text(dir.file("b.bin")) == before);
  CHECK(read_text(dir.file("in.obj")).size() == 64);
}

TEST_CASE("a .gltf and its buffer are one output: interrupted anywhere, the file there loads") {
  TempDir dir;
  REQUIRE(run_cubist("generate sphere --detail 6 -o '" + dir.file("s.obj") + "'").exit_code == 0);
  const std::string out = dir.file("out.gltf");
  const BoundedRun whole = run_bounded(stylize(dir.file("s.obj"), out, "-q --max-iters 2"));
  REQUIRE(whole.exit_code == 0);
  // Killed at 21 moments spread over a run's length (reading, solving, writing the buffer, the
  // .gltf, removing the old buffer).
  int killed = 0;
  for (int k = 0; k <= 20; ++k) {
    const int delay_ms = static_cast<int>(1000 * whole.seconds * k / 20);
    std::string command("(exec ");  // built by appending: GCC 12 warns falsely (-Wrestrict) on "(" + string
    command.append(stylize(dir.file("s.obj"), out, "-q --max-iters 2"))
        .append(") & sleep ")
        .append(std::to_string(delay_ms / 1000.0))
        .append("; kill -KILL $! 2>/dev/null; wait $!");
    const BoundedRun run = run_bounded(command);
    killed += run.exit_code != 0;
    CAPTURE(delay_ms);
    cubist::MeshFile loaded;
    CHECK_NOTHROW(loaded = cubist::read_mesh(out));
    CHECK(loaded.V.rows() == 40962);
    int temporary = 0, buffers = 0;
    for (const auto& e : fs::directory_iterator(dir.file(""))) {
      const std::string name = e.path().filename().string();
      temporary += name.rfind(".cubist-", 0) == 0;
      buffers += name == "out.bin" || name == "out.1.bin";
    }
    CHECK(temporary == 0);
    CHECK(buffers >= 1);
  }
  MESSAGE("interrupted runs of 21: " << killed);
  // Uninterrupted, writing again alternates the buffer's name and removes the old one.
  REQUIRE(run_bounded(stylize(dir.file("s.obj"), out, "-q --max-iters 1")).exit_code == 0);
  const bool first = fs::exists(dir.file("out.bin"));
  REQUIRE(run_bounded(stylize(dir.file("s.obj"), out, "-q --max-iters 1")).exit_code == 0);
  CHECK(fs::exists(dir.file("out.bin")) != first);
  CHECK(fs::exists(dir.file("out.1.bin")) == first);
  CHECK(read_text(out).find(first ? "out.1.bin" : "\"out.bin\"") != std::string::npos);
}

TEST_CASE("outputs: a name near the file system's limit, and the file size limit reported, not a crash") {
  TempDir dir;
  write_text(dir.file("in.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const std::string long_name = dir.file(std::string(246, 'n') + ".obj");  // 250 characters
  const BoundedRun run = run_bounded(stylize(dir.file("in.obj"), long_name, "-q"));
  CAPTURE(run.output);
  CHECK(run.exit_code == 0);
  CHECK(fs::exists(long_name));
  REQUIRE(run_cubist("generate sphere --detail 5 -o '" + dir.file("s.obj") + "'").exit_code == 0);
  const BoundedRun limited = run_bounded("ulimit -f 64; " + stylize(dir.file("s.obj"), dir.file("big.obj"), "-q"));
  CAPTURE(limited.output);
  CHECK(limited.exit_code == 1);
  CHECK(limited.output.find("file size limit") != std::string::npos);
  CHECK_FALSE(fs::exists(dir.file("big.obj")));
  for (const auto& e : fs::directory_iterator(dir.file(""))) CHECK(e.path().filename().string().rfind(".cubist-", 0) != 0);
}

TEST_CASE("high valence is not quadratic: a fan's centre, an edge of many faces, one huge polygon") {
  // Each took the simplifier of the coarse levels minutes at 200k-1M (issue 24); the property is
  // a bound far above the linear time, not a speed target.
  TempDir dir;
  const int n = 50000;
  std::string fan = "v 0 0 0.1\n", edge = "v 0 0 0\nv 1 0 0\n", polygon, polygon_face = "f";
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + string chains.
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    std::string xy = std::to_string(std::cos(a));
    xy.append(" ").append(std::to_string(std::sin(a)));
    fan.append("v ").append(xy).append(" 0\n");
    edge.append("v 0.5 ").append(xy).append("\n");
    polygon.append("v ").append(xy).append(" 0\n");
    polygon_face.append(" ").append(std::to_string(i + 1));
  }
  for (int i = 0; i < n; ++i) {
    fan.append("f 1 ").append(std::to_string(i + 2)).append(" ").append(std::to_string((i + 1) % n + 2)).append("\n");
    edge.append("f 1 2 ").append(std::to_string(i + 3)).append("\n");
  }
  write_text(dir.file("fan.obj"), fan);
  write_text(dir.file("edge.obj"), edge);
  write_text(dir.file("polygon.obj"), polygon + polygon_face + "\n");
  for (const char* name : {"fan.obj", "edge.obj", "polygon.obj"}) {
    CAPTURE(name);
    const BoundedRun run = run_bounded(stylize(dir.file(name), dir.file("out.obj"), "-q --max-iters 3"));
    CAPTURE(run.output);
    CHECK(run.exit_code == 0);
    CHECK(run.seconds < 4 * kSecondsAllowed);
  }
}

TEST_CASE("an STL facet left open and a mesh of only degenerate faces are refused") {
  TempDir dir;
  for (const char* kept : {"stl/facet_without_endfacet.stl", "obj/only_degenerate_faces.obj"}) {
    const std::string input = (fs::path(CUBIST_REGRESSION_DIR) / kept).string();
    check_refusal(run_bounded(stylize(input, dir.file("out.obj"))), input);
    CHECK_FALSE(fs::exists(dir.file("out.obj")));
  }
}

TEST_CASE("numbers in options are read whole and range-checked before they are narrowed") {
  TempDir dir;
  write_text(dir.file("in.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const std::string render = std::string("'") + CUBIST_EXE + "' render '" + dir.file("in.obj") + "' -o '" +
                             dir.file("out.png") + "' ";
  for (const char* bad : {"--size 4294967360x64", "--size 64x64junk", "--size x64", "--view 10,20junk",
                          "--view 10", "--view nan,0"}) {
    CAPTURE(bad);
    const BoundedRun run = run_bounded(render + bad);
    CAPTURE(run.output);
    CHECK(run.exit_code == 2);
    CHECK_FALSE(fs::exists(dir.file("out.png")));
  }
  const BoundedRun frames = run_bounded(std::string("'") + CUBIST_EXE + "' preview '" + dir.file("in.obj") +
                                        "' --frames 2147483647");
  CHECK(frames.exit_code == 2);
  CHECK(frames.output.find("from 0 to 1000000000") != std::string::npos);
}
