// The `cubist` program as a user meets it: exit codes, one-line errors, no partial outputs.
#include <cmath>
#include <filesystem>
#include <sstream>

#include <Eigen/Geometry>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "cubist/mesh_io.h"
#include "cubist/weld.h"
#include "cli_checks.h"
#include "test_files.h"

using cubist::testing::check_bad_control_file;
using cubist::testing::check_refused;
using cubist::testing::line_count;
using cubist::testing::read_text;
using cubist::testing::Run;
using cubist::testing::run_command;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::write_text;

TEST_CASE("help and version exit 0") {
  for (const char* arguments :
       {"--help", "--version", "stylize --help", "energy --help", "generate --help", "subdivide --help",
        "bench --help", "render --help", "preview --help", "devices --help"}) {
    const Run run = run_cubist(arguments);
    CAPTURE(arguments);
    CHECK(run.exit_code == 0);
    CHECK(!run.output.empty());
  }
  CHECK(run_cubist("--version").output.find("cubist 0.") == 0);
  CHECK(run_cubist("stylize --help").output.find("--lambda") != std::string::npos);
  CHECK(run_cubist("stylize --help").output.find("--style") != std::string::npos);
  CHECK(run_cubist("preview --help").output.find("--keys") != std::string::npos);
}

TEST_CASE("the command is a launcher: it starts the engine beside it, and says so when it is missing") {
  // The engine lies in libexec/cubist/ beside the command, in the build tree as installed.
  const std::filesystem::path launcher = CUBIST_EXE;
  const std::filesystem::path engine = launcher.parent_path() / "libexec" / "cubist" / "cubist-engine";
  REQUIRE(std::filesystem::exists(engine));
  // Started directly, the engine sets its environment itself and runs as the command does.
  CHECK(run_command("'" + engine.string() + "' --version").output.find("cubist 0.") == 0);
  // A copy of the launcher alone: a clear error naming the missing file, exit 127. Engines planted
  // where the working directory or PATH would lead are not started.
  const TempDir dir;
  const std::filesystem::path alone = std::filesystem::path(dir.file("x")) / "y" / "cubist";
  std::filesystem::create_directories(alone.parent_path());
  std::filesystem::copy_file(launcher, alone);
  const std::filesystem::path working = std::filesystem::path(dir.file("w")) / "v";
  for (const std::filesystem::path& folder : {working / "libexec" / "cubist", working.parent_path() / "libexec" / "cubist"}) {
    std::filesystem::create_directories(folder);
    write_text((folder / "cubist-engine").string(), "#!/bin/sh\necho planted\n");
    std::filesystem::permissions(folder / "cubist-engine", std::filesystem::perms::owner_all);
  }
  const Run missing = run_command("cd '" + working.string() + "' && PATH='" + (working / "libexec" / "cubist").string() +
                                  "':$PATH '" + alone.string() + "' --version");
  CAPTURE(missing.output);
  CHECK(missing.exit_code == 127);
  CHECK(line_count(missing.output) == 1);
  CHECK(missing.output.find("x/y/../libexec/cubist/cubist-engine is missing") != std::string::npos);
}

TEST_CASE("generate, stylize with stats, and energy on cubist's own sample") {
  TempDir dir;
  const std::string sample = dir.file("blob.obj"), out = dir.file("cube.obj"), stats = dir.file("s.json");
  REQUIRE(run_cubist("generate blob --detail 3 -o '" + sample + "'").exit_code == 0);
  const Run run = run_cubist("stylize '" + sample + "' -o '" + out + "' --stats '" + stats + "'");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("converged after") != std::string::npos);
  CHECK(run.output.find("wrote " + out) != std::string::npos);
  const nlohmann::json s = nlohmann::json::parse(read_text(stats));
  CHECK(s["converged"] == true);
  CHECK(s["stop_reason"] == "reldV");
  CHECK(s["history"].size() == s["iterations"].get<size_t>());
  CHECK(s["cubeness"]["result"].get<double>() < s["cubeness"]["rest"].get<double>());
  const Run energy = run_cubist("energy '" + sample + "' '" + out + "' --lambda 0.2");
  REQUIRE(energy.exit_code == 0);
  const nlohmann::json e = nlohmann::json::parse(energy.output);
  CHECK(e["frame"] == "input");
  // The evaluator refits rotations tightly: at most the solver's own figure, and close to it.
  CHECK(e["energy"].get<double>() <= s["energy"]["energy"].get<double>() * (1 + 1e-6));
  CHECK(e["energy"].get<double>() >= s["energy"]["energy"].get<double>() * 0.99);
  // --quiet prints nothing.
  CHECK(run_cubist("stylize -q '" + sample + "' -o '" + dir.file("q.off") + "'").output.empty());
}

TEST_CASE("bad input: a clear one-line error, a non-zero exit and no output") {
  TempDir dir;
  const std::string out = dir.file("out.obj");
  const std::string good = dir.file("good.obj");
  REQUIRE(run_cubist("generate sphere --detail 1 -o '" + good + "'").exit_code == 0);
  check_refused("stylize '" + dir.file("missing.obj") + "' -o '" + out + "'", "no such file", out);
  std::filesystem::create_directory(dir.file("folder.obj"));
  check_refused("stylize '" + dir.file("folder.obj") + "' -o '" + out + "'", "is a directory", out);
  write_text(dir.file("malformed.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 zz\nf 1 2 3\n");
  check_refused("stylize '" + dir.file("malformed.obj") + "' -o '" + out + "'",
                "malformed.obj:3: cannot read coordinate 'zz'", out);
  write_text(dir.file("range.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  check_refused("stylize '" + dir.file("range.obj") + "' -o '" + out + "'", "range.obj:4: vertex index", out);
  write_text(dir.file("line.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  check_refused("stylize '" + dir.file("line.obj") + "' -o '" + out + "'", "at least 3 vertices", out);
  write_text(dir.file("inf.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n");
  check_refused("stylize '" + dir.file("inf.obj") + "' -o '" + out + "'", "non-finite coordinate", out);
  write_text(dir.file("empty.obj"), "# nothing\nv 0 0 0\n");
  check_refused("stylize '" + dir.file("empty.obj") + "' -o '" + out + "'", "no faces", out);
  write_text(dir.file("flat.obj"), "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n");
  check_refused("stylize '" + dir.file("flat.obj") + "' -o '" + out + "'", "coincide", out);
  for (const char* option : {"--lambda -1", "--lambda nan", "--lambda inf", "--tol -0.5", "--tol nan",
                             "--max-iters -3", "--lambda abc"})
    check_refused("stylize '" + good + "' -o '" + out + "' " + option, "must be", out);
  check_refused("stylize '" + good + "' -o '" + dir.file("out.xyz") + "'", "unknown mesh format",
                dir.file("out.xyz"));
  check_refused("stylize '" + good + "'", "--output is required", out);
  check_refused("energy '" + good + "' '" + dir.file("missing.obj") + "'", "no such file", out);
  // Every output path is checked before the work: none is written when one cannot be.
  check_refused("stylize '" + good + "' -o '" + out + "' --log '" + out + "'", "the same file as another",
                out);
  check_refused("stylize '" + good + "' -o '" + out + "' --stats '" + dir.file("missing/s.json") + "'",
                "does not exist", out);
  check_refused("stylize '" + good + "' -o '" + good + "'", "the same file as an input",
                dir.file("never"));
  check_refused("stylize '" + good + "' -o '" + out + "' --threads 100000", "at most", out);
  write_text(dir.file("far_pin.txt"), "0 1e300 0 0\n");
  check_refused("stylize '" + good + "' -o '" + out + "' --pin '" + dir.file("far_pin.txt") + "'",
                "a million times the mesh's size", out);
  write_text(dir.file("flat_style.txt"), "1 0 0\n0 1 0\n0 0 1 1e300\n");
  check_refused("stylize '" + good + "' -o '" + out + "' --style '" + dir.file("flat_style.txt") + "'",
                "span more than a factor of a million", out);
  std::filesystem::create_symlink("/dev/zero", dir.file("zero.obj"));  // read until memory ran out
  check_refused("stylize '" + dir.file("zero.obj") + "' -o '" + out + "'", "not a regular file", out);
  // Coordinates near 1e308: the mean is taken without overflow, a box that overflows is refused.
  write_text(dir.file("huge.obj"), "v 1e308 0 0\nv -1e308 0 0\nv 0 1e308 0\nf 1 2 3\n");
  check_refused("stylize '" + dir.file("huge.obj") + "' -o '" + out + "'", "too large for double precision",
                out);
  write_text(dir.file("far.obj"), "v 1e308 0 0\nv 0.9e308 0 0\nv 1e308 1e307 0\nf 1 2 3\n");
  CHECK(run_cubist("stylize -q '" + dir.file("far.obj") + "' -o '" + out + "'").exit_code == 0);
  std::filesystem::remove(out);
  check_refused("stylize '" + good + "' -o '" + out + "' --lambda 1e300", "at most 10000", out);
  check_refused(
      "stylize '" + good + "' -o '" + out + "' --render '" + dir.file("r.png") + "' --size 64x64junk",
      "expected WxH", out);
}

TEST_CASE("a failed run does not clobber an existing output") {
  TempDir dir;
  const std::string out = dir.file("keep.obj");
  write_text(out, "precious\n");
  write_text(dir.file("bad.obj"), "v 0 0 0\nf 1 2 3\n");
  const Run run = run_cubist("stylize '" + dir.file("bad.obj") + "' -o '" + out + "'");
  CHECK(run.exit_code != 0);
  CHECK(read_text(out) == "precious\n");
  CHECK(dir.entry_count() == 2);  // no temporary left beside it
}

TEST_CASE("OBJ extras survive a stylize run; quads stay quads") {
  TempDir dir;
  // A unit cube of quads with texture coordinates and a group.
  std::string cube = "# cube\nmtllib m.mtl\ng cube\n";
  for (int i = 0; i < 8; ++i)
    cube += "v " + std::to_string(i & 1) + " " + std::to_string((i >> 1) & 1) + " " +
            std::to_string((i >> 2) & 1) + "\n";
  cube += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl paint\n";
  cube +=
      "f 1/1 3/2 4/3 2/4\nf 5/1 6/2 8/3 7/4\nf 1/1 2/2 6/3 5/4\n"
      "f 3/1 7/2 8/3 4/4\nf 1/1 5/2 7/3 3/4\nf 2/1 4/2 8/3 6/4\n";
  write_text(dir.file("cube.obj"), cube);
  const std::string out = dir.file("out.obj");
  const Run run = run_cubist("stylize '" + dir.file("cube.obj") + "' -o '" + out + "' --lambda 0.5");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string written = read_text(out);
  CHECK(written.find("mtllib m.mtl\ng cube\n") != std::string::npos);
  CHECK(written.find("usemtl paint\n") != std::string::npos);
  CHECK(written.find("f 1/1 3/2 4/3 2/4\n") != std::string::npos);
  CHECK(written.find("vt 1 1\n") != std::string::npos);
}

TEST_CASE("the non-manifold Klein bottle stylizes or fails cleanly") {
  const auto shared = cubist::testing::shared_dir();
  if (shared.empty()) return;
  TempDir dir;
  const std::string out = dir.file("klein.obj");
  const Run run = run_cubist("stylize '" + (shared / "meshes" / "kleinBottle.obj").string() + "' -o '" + out +
                             "' --stats '" + dir.file("k.json") + "'");
  CAPTURE(run.output);
  CHECK(run.exit_code == 0);
  CHECK(std::filesystem::exists(out));
  CHECK(run.output.find("nan") == std::string::npos);
}

TEST_CASE("a triangle soup is welded into one surface: the summary says so, the file keeps its layout") {
  TempDir dir;
  const std::string sphere = dir.file("sphere.obj"), soup = dir.file("soup.obj"), out = dir.file("out.obj"),
                    stats = dir.file("s.json");
  REQUIRE(run_cubist("generate sphere --detail 2 -o '" + sphere + "'").exit_code == 0);
  const cubist::MeshFile m = cubist::read_mesh(sphere);
  std::string text;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d p = m.V.row(m.F(f, k));
      text += "v " + std::to_string(p(0)) + " " + std::to_string(p(1)) + " " + std::to_string(p(2)) + "\n";
    }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    text += "f " + std::to_string(3 * f + 1) + " " + std::to_string(3 * f + 2) + " " +
            std::to_string(3 * f + 3) + "\n";
  write_text(soup, text);
  const Run run = run_cubist("stylize '" + soup + "' -o '" + out + "' --stats '" + stats + "'");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const int merged = static_cast<int>(3 * m.F.rows() - m.V.rows());
  CHECK(run.output.find("welded " + std::to_string(merged) + " vertices") != std::string::npos);
  CHECK(run.output.find("looks like a triangle soup") == std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(read_text(stats));
  CHECK(j["weld"]["merged"] == merged);
  CHECK(j["weld"]["components"] == 1);
  const cubist::MeshFile result = cubist::read_mesh(out);
  REQUIRE(result.V.rows() == 3 * m.F.rows());  // the file's own layout
  // Every copy of a position at the same solved position, and the sphere cubified.
  const cubist::Weld w = cubist::weld_vertices(cubist::read_mesh(soup).V, cubist::read_mesh(soup).F, 0.0);
  for (Eigen::Index v = 0; v < result.V.rows(); ++v)
    CHECK(result.V.row(v) == result.V.row(w.first_copy[w.of_input[v]]));
  // As cubified as the indexed sphere the soup was made from (whose vertex order it welds into),
  // within what the stopping rule leaves: the soup's positions are rounded to six decimals, so
  // it is a slightly different problem, and each run stops at reldV 1e-3 (41 iterations each,
  // cubeness 1.1342 against 1.1345).
  REQUIRE(run_cubist("stylize '" + sphere + "' -o '" + dir.file("indexed.obj") + "' --stats '" + stats + "'")
              .exit_code == 0);
  const nlohmann::json indexed = nlohmann::json::parse(read_text(stats));
  CHECK(j["cubeness"]["result"].get<double>() < j["cubeness"]["rest"].get<double>() - 0.02);
  CHECK(j["cubeness"]["result"].get<double>() ==
        doctest::Approx(indexed["cubeness"]["result"].get<double>()).epsilon(1e-3));
  // Without welding each triangle is a piece of its own: the warning says what it looks like.
  const Run unwelded = run_cubist("stylize '" + soup + "' -o '" + out + "' --no-weld --max-iters 2");
  REQUIRE(unwelded.exit_code == 0);
  CHECK(unwelded.output.find("looks like a triangle soup") != std::string::npos);
  check_refused("stylize '" + soup + "' -o '" + dir.file("x.obj") + "' --weld-tolerance 0.5",
                "--weld-tolerance", dir.file("x.obj"));
}

TEST_CASE("what looks odd about an input is said, one warning line each, and in --stats") {
  TempDir dir;
  const std::string sphere = dir.file("sphere.obj"), stats = dir.file("s.json");
  REQUIRE(run_cubist("generate sphere --detail 3 -o '" + sphere + "'").exit_code == 0);
  const cubist::MeshFile m = cubist::read_mesh(sphere);
  // The sphere, a second one beside it, and a fin: a third face on one of the first's edges.
  std::string text = read_text(sphere);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    std::ostringstream line;
    line << "v " << m.V(v, 0) + 3.0 << " " << m.V(v, 1) << " " << m.V(v, 2) << "\n";
    text += line.str();
  }
  const auto n = static_cast<int>(m.V.rows());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    std::ostringstream line;
    line << "f " << m.F(f, 0) + n + 1 << " " << m.F(f, 1) + n + 1 << " " << m.F(f, 2) + n + 1 << "\n";
    text += line.str();
  }
  std::ostringstream fin;
  fin << "v 0 0 5\nf " << m.F(0, 0) + 1 << " " << m.F(0, 1) + 1 << " " << 2 * n + 1 << "\n";
  text += fin.str();
  write_text(dir.file("odd.obj"), text);
  const Run run = run_cubist("stylize '" + dir.file("odd.obj") + "' -o '" + dir.file("out.obj") + "' --stats '" +
                             stats + "' --mesh Body");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(stats));
  CHECK(j["non_manifold_edges"] == 1);
  CHECK(j["pieces"] == 2);
  REQUIRE(j["warnings"].size() == 3);
  for (const auto& warning : j["warnings"]) {
    CAPTURE(warning);
    CHECK(run.output.find("warning: " + warning.get<std::string>() + "\n") != std::string::npos);
  }
  CHECK(run.output.find("1 edges are shared by more than two faces") != std::string::npos);
  CHECK(run.output.find("2 pieces (connected parts), each kept at its own centroid") != std::string::npos);
  CHECK(run.output.find("--mesh Body is ignored") != std::string::npos);
  // A clean mesh gets none.
  REQUIRE(run_cubist("stylize '" + sphere + "' -o '" + dir.file("out.obj") + "' --stats '" + stats + "'").exit_code ==
          0);
  CHECK(nlohmann::json::parse(read_text(stats))["warnings"].empty());
}

TEST_CASE("a conversion that loses data says what, in one line") {
  TempDir dir;
  cubist::testing::write_text(dir.file("t.obj"),
                              "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
                              "usemtl a\nf 1/1 3/3 2/2\nf 1/1 2/2 4/3\nf 1/1 4/3 3/2\nf 2/1 3/2 4/3\n");
  const Run run =
      run_cubist("stylize '" + dir.file("t.obj") + "' -o '" + dir.file("t.off") + "' --max-iters 1");
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("t.off: not carried over from " + dir.file("t.obj") +
                        ": texture coordinates; materials\n") != std::string::npos);
  const Run same =
      run_cubist("stylize '" + dir.file("t.obj") + "' -o '" + dir.file("u.obj") + "' --max-iters 1");
  CHECK(same.output.find("not carried over") == std::string::npos);
}

TEST_CASE("an OBJ written into another folder gets its material library, textures still found") {
  TempDir dir;
  std::filesystem::create_directories(dir.file("in/textures"));
  std::filesystem::create_directories(dir.file("out"));
  cubist::testing::write_text(dir.file("in/t.obj"),
                              "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
                              "usemtl a\nf 1/1 3/3 2/2\nf 1/1 2/2 4/3\nf 1/1 4/3 3/2\nf 2/1 3/2 4/3\n");
  cubist::testing::write_text(dir.file("in/t.mtl"), "newmtl a\nKd 1 1 1\nmap_Kd -bm 1 textures/wood.png\n");
  cubist::testing::write_text(dir.file("in/textures/wood.png"), "not really a png");
  const Run run =
      run_cubist("stylize '" + dir.file("in/t.obj") + "' -o '" + dir.file("out/t.obj") + "' --max-iters 1");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("copied " + dir.file("in/t.mtl") + " to " + dir.file("out/t.mtl")) !=
        std::string::npos);
  const std::string copied = read_text(dir.file("out/t.mtl"));
  CHECK(copied == "newmtl a\nKd 1 1 1\nmap_Kd -bm 1 ../in/textures/wood.png\n");
  CHECK(std::filesystem::exists(std::filesystem::path(dir.file("out")) / "../in/textures/wood.png"));
  // Never over a library already there.
  cubist::testing::write_text(dir.file("out/t.mtl"), "newmtl mine\n");
  const Run again =
      run_cubist("stylize '" + dir.file("in/t.obj") + "' -o '" + dir.file("out/t.obj") + "' --max-iters 1");
  CHECK(again.output.find("uses the t.mtl already in its folder") != std::string::npos);
  CHECK(read_text(dir.file("out/t.mtl")) == "newmtl mine\n");
}

TEST_CASE("one set of conventions: exit 2 for a bad argument, 1 for a bad file; help; -q; --stats -") {
  TempDir dir;
  const std::string good = dir.file("good.obj"), out = dir.file("out.obj");
  REQUIRE(run_cubist("generate sphere --detail 1 -q -o '" + good + "'").exit_code == 0);
  const std::string stylize = "stylize '" + good + "' -o '" + out + "' ";
  // Bad arguments, whether CLI11 or cubist's own checks find them, before any work.
  for (const char* arguments :
       {"--mu 0.5", "--lambda-region bogus", "--lambda-region sphere:0,0,0,-1,0.5",
        "--orientation-region box:0,0,0,1,1,0,10,0,0", "--anchor nowhere", "--threads 100000",
        "--weld-tolerance 0.5", "--coarse-levels 99", "--style nothing", "--backend gpu", "--weights none",
        "--up w", "--hierarchy 2"}) {
    CAPTURE(arguments);
    const Run run = run_cubist(stylize + arguments);
    CAPTURE(run.output);
    CHECK(run.exit_code == 2);
    CHECK(line_count(run.output) == 1);
    CHECK(run.output.find("cubist stylize --help") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
  }
  CHECK(run_cubist(stylize + "--hierarchy 2").output.find("renamed --coarse-levels") != std::string::npos);
  CHECK(run_cubist(stylize + "--backend gpu").output.find("{auto,cpu,vulkan}") != std::string::npos);
  CHECK(run_cubist("stylize '" + good + "' -o '" + dir.file("x.jpg") + "'").exit_code == 2);
  CHECK(run_cubist(stylize + "--render '" + dir.file("x.jpg") + "'").exit_code == 2);
  CHECK(run_cubist("generate blob -o '" + dir.file("x.jpg") + "'").exit_code == 2);
  CHECK(run_cubist("render '" + good + "' -o '" + dir.file("r.png") + "' --size 10").exit_code == 2);
  CHECK(run_cubist("render '" + good + "' -o '" + dir.file("r.png") + "' --view weird").exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(dir.file("r.png")));
  // A bad file is bad input, not a bad argument.
  CHECK(run_cubist("stylize '" + dir.file("missing.obj") + "' -o '" + out + "'").exit_code == 1);
  const Run pins = run_cubist(stylize + "--pin '" + dir.file("missing.txt") + "'");
  CHECK(pins.exit_code == 1);

  const Run unknown = run_cubist("frobnicate");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.find("unknown command 'frobnicate' (commands: stylize,") != std::string::npos);
  CHECK(run_cubist("help stylize").output == run_cubist("stylize --help").output);
  CHECK(run_cubist("help").output.find("Usage: cubist [OPTIONS] SUBCOMMAND") != std::string::npos);
  CHECK(run_cubist("help nothing").exit_code == 2);
  CHECK(run_cubist("stylize --help").output.find("NUMBER>1") != std::string::npos);  // --mu's rule

  // -q everywhere: nothing printed but errors.
  for (const std::string& arguments : {stylize, "generate torus -o '" + dir.file("t.ply") + "'",
                                       "subdivide '" + good + "' -o '" + dir.file("s.stl") + "'"}) {
    CAPTURE(arguments);
    const Run run = run_cubist(arguments + " -q");
    CHECK(run.exit_code == 0);
    CHECK(run.output.empty());
  }
  const Run energy = run_cubist("energy -q '" + good + "' '" + out + "'");
  CHECK(energy.exit_code == 0);
  CHECK(nlohmann::json::parse(energy.output).contains("energy"));  // only the JSON

  // --stats - : the report alone on stdout, the summary on stderr.
  // stdout alone: stderr dropped inside the group, before run_command joins the two.
  auto stdout_of = [](const std::string& arguments) {
    return cubist::testing::run_command(std::string("{ '") + CUBIST_EXE + "' " + arguments +
                                        " 2>/dev/null; }");
  };
  const Run stats = stdout_of(stylize + "--stats -");
  CHECK(stats.exit_code == 0);
  CHECK(nlohmann::json::parse(stats.output).at("iterations").get<int>() > 0);
  CHECK_FALSE(std::filesystem::exists("-"));
  const Run log = stdout_of(stylize + "--log -");
  CHECK(log.output.rfind("iteration,", 0) == 0);
  CHECK(run_cubist(stylize + "--stats - --log -").exit_code == 2);
}
