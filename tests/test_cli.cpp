// The `cubist` program as a user meets it: exit codes, one-line errors, no partial outputs.
#include <cmath>
#include <filesystem>

#include <Eigen/Geometry>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "cubist/mesh_io.h"
#include "cubist/weld.h"
#include "test_files.h"

using cubist::testing::read_text;
using cubist::testing::Run;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::write_text;

namespace {
int line_count(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

// A failed run: non-zero exit, one line naming the problem, no output written.
void check_refused(const std::string& arguments, const std::string& expected,
                   const std::string& output_path) {
  const Run run = run_cubist(arguments);
  CAPTURE(arguments);
  CAPTURE(run.output);
  CHECK(run.exit_code != 0);
  CHECK(line_count(run.output) == 1);
  CHECK(run.output.find(expected) != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(output_path));
}

// `option` given a file holding `contents` is refused with `expected` (the file is bad.txt).
void check_bad_control_file(const TempDir& dir, const std::string& sample, const std::string& option,
                            const std::string& contents, const std::string& expected) {
  write_text(dir.file("bad.txt"), contents);
  check_refused(
      "stylize '" + sample + "' -o '" + dir.file("x.obj") + "' " + option + " '" + dir.file("bad.txt") + "'",
      expected, dir.file("x.obj"));
}
}  // namespace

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
  check_refused("stylize '" + good + "' -o '" + good + "'", "the same file as another input",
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

TEST_CASE("stopping rules, the CSV log, per-vertex lambda and the warm start switch") {
  TempDir dir;
  const std::string sample = dir.file("blob.obj");
  REQUIRE(run_cubist("generate blob --detail 3 -o '" + sample + "'").exit_code == 0);
  auto stats_of = [&](const std::string& options) {
    const std::string stats = dir.file("s.json");
    const Run run = run_cubist("stylize -q '" + sample + "' -o '" + dir.file("o.obj") + "' --stats '" +
                               stats + "' " + options);
    CAPTURE(options);
    CAPTURE(run.output);
    REQUIRE(run.exit_code == 0);
    return nlohmann::json::parse(read_text(stats));
  };
  const nlohmann::json plain = stats_of("--log '" + dir.file("log.csv") + "'");
  CHECK(plain["stop_reason"] == "reldV");
  const std::string csv = read_text(dir.file("log.csv"));
  CHECK(csv.rfind("iteration,energy,arap,l1,reldV,energy_change,admm_mean,admm_max,admm_capped,"
                  "primal_mean,primal_max,dual_mean,dual_max,local_ms,transfer_ms,global_ms\n",
                  0) == 0);
  CHECK(line_count(csv) == plain["iterations"].get<int>() + 1);
  CHECK(plain["history"][0]["energy_change"].is_null());
  CHECK(plain["history"][1]["energy_change"].get<double>() > 0.0);

  const nlohmann::json by_energy = stats_of("--energy-tol 1e-3");
  CHECK(by_energy["stop_reason"] == "energy");
  CHECK(by_energy["iterations"].get<int>() < plain["iterations"].get<int>());
  const auto& h = by_energy["history"];
  CHECK(h[h.size() - 1]["energy_change"].get<double>() < 1e-3);

  CHECK(stats_of("--time-budget 1e-9")["stop_reason"] == "time_budget");
  CHECK(stats_of("--max-iters 7")["stop_reason"] == "max_iterations");

  // The warm start's worth in DESIGN's iteration, with the authors' absolute ADMM constants.
  const nlohmann::json cold = stats_of("--plain --no-warm-start --max-iters 30");
  const nlohmann::json warm = stats_of("--plain --max-iters 30");
  CHECK(cold["history"][29]["admm_mean"].get<double>() >
        2.0 * warm["history"][29]["admm_mean"].get<double>());

  // Per-vertex lambda: all zero keeps the shape; a wrong count or a bad value is refused.
  const int n = plain["mesh"]["vertices"];
  std::string zeros;
  for (int i = 0; i < n; ++i) zeros += "0\n";
  write_text(dir.file("zero.txt"), zeros);
  CHECK(stats_of("--lambda-file '" + dir.file("zero.txt") + "'")["energy"]["energy"].get<double>() < 1e-12);
  check_bad_control_file(dir, sample, "--lambda-file", "0.2\n0.3\n",
                         "2 values for " + std::to_string(n) + " vertices");
  check_bad_control_file(dir, sample, "--lambda-file", "0.2\n-1\n",
                         "bad.txt:2: lambda must be finite and >= 0");
}

TEST_CASE("--orientation, --axis-weights and --pin from the command line") {
  TempDir dir;
  const std::string sample = dir.file("blob.obj"), out = dir.file("o.obj");
  REQUIRE(run_cubist("generate blob --detail 2 -o '" + sample + "'").exit_code == 0);
  write_text(dir.file("pins.txt"), "# two pins\n0 0.5 0.5 0.5\n7\n");
  const Run run = run_cubist("stylize -q '" + sample + "' -o '" + out + "' --orientation 0,0,30 " +
                             "--axis-weights 1,1,0.5 --pin '" + dir.file("pins.txt") + "' --stats '" +
                             dir.file("s.json") + "'");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const nlohmann::json s = nlohmann::json::parse(read_text(dir.file("s.json")));
  CHECK(s["options"]["user_pins"] == 2);
  CHECK(s["options"]["controls"]["orientation"][2] == 30.0);
  CHECK(s["options"]["controls"]["pin_file"].get<std::string>().find("pins.txt") != std::string::npos);
  CHECK(s["options"]["axis_weights"][2] == 0.5);
  CHECK(s["options"]["cube_axes"][0][1].get<double>() == doctest::Approx(-0.5));  // -sin 30
  CHECK(read_text(out).rfind("v 0.5 0.5 0.5\n", 0) == 0);  // vertex 0, the first line, at its target
  auto refused = [&](const std::string& pins, const std::string& expected) {
    check_bad_control_file(dir, sample, "--pin", pins, expected);
  };
  refused("0\n999999\n", "bad.txt:2: vertex 999999 out of range");
  refused("1 2 3\n", "bad.txt:1: expected 'index' or 'index x y z'");
  refused("4\n4\n", "bad.txt:2: vertex 4 is pinned twice");
  refused("4 0 nan 0\n", "bad.txt:1: cannot read a finite coordinate");
  check_refused("stylize '" + sample + "' -o '" + dir.file("x.obj") + "' --orientation-axis 0,0,0,30",
                "non-zero direction", dir.file("x.obj"));
  check_refused("stylize '" + sample + "' -o '" + dir.file("x.obj") + "' --axis-weights 1,-1,1",
                "axis weight must be", dir.file("x.obj"));
}

TEST_CASE("non-uniform cubeness: a lambda-0 region stays near its rest shape, colours feed lambda") {
  TempDir dir;
  const std::string sample = dir.file("blob.obj"), out = dir.file("o.obj");
  REQUIRE(run_cubist("generate blob --detail 3 -o '" + sample + "'").exit_code == 0);
  const Run run = run_cubist("stylize -q '" + sample + "' -o '" + out +
                             "' --lambda 0.6 --lambda-region sphere:0.9,0,0,0.7,0,0.2");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const cubist::MeshFile rest = cubist::read_mesh(sample), result = cubist::read_mesh(out);
  // How far a patch of radius 0.5 around `centre` is from a rigid motion of its rest shape.
  auto shape_change = [&](const Eigen::RowVector3d& centre) {
    std::vector<Eigen::Index> patch;
    for (Eigen::Index i = 0; i < rest.V.rows(); ++i)
      if ((rest.V.row(i) - centre).norm() < 0.5) patch.push_back(i);
    REQUIRE(patch.size() > 10);
    Eigen::Matrix3Xd from(3, patch.size()), to(3, patch.size());
    for (size_t k = 0; k < patch.size(); ++k) {
      from.col(k) = rest.V.row(patch[k]).transpose();
      to.col(k) = result.V.row(patch[k]).transpose();
    }
    const Eigen::Matrix4d T = Eigen::umeyama(from, to, false);
    const Eigen::Matrix3Xd fitted = (T.topLeftCorner<3, 3>() * from).colwise() + T.topRightCorner<3, 1>();
    return std::sqrt((fitted - to).squaredNorm() / static_cast<double>(patch.size()));
  };
  const double inside = shape_change({0.9, 0, 0}), outside = shape_change({-0.9, 0, 0});
  MESSAGE("RMS distance from a rigid motion of the rest patch: inside the lambda-0 region "
          << inside << ", on the far side " << outside);
  CHECK(inside < 0.5 * outside);

  // Vertex colours: red 0 everywhere means lambda 0 everywhere; no colours is an error.
  std::string coloured;
  for (Eigen::Index i = 0; i < rest.V.rows(); ++i)
    coloured += "v " + std::to_string(rest.V(i, 0)) + " " + std::to_string(rest.V(i, 1)) + " " +
                std::to_string(rest.V(i, 2)) + " 0 0.5 1\n";
  for (int p = 0; p < rest.polygon_count(); ++p)
    coloured += "f " + std::to_string(rest.polygon_corners[3 * p] + 1) + " " +
                std::to_string(rest.polygon_corners[3 * p + 1] + 1) + " " +
                std::to_string(rest.polygon_corners[3 * p + 2] + 1) + "\n";
  write_text(dir.file("coloured.obj"), coloured);
  const Run red = run_cubist("stylize -q '" + dir.file("coloured.obj") + "' -o '" + dir.file("r.obj") +
                             "' --lambda-colour red --stats '" + dir.file("r.json") + "'");
  REQUIRE(red.exit_code == 0);
  CHECK(nlohmann::json::parse(read_text(dir.file("r.json")))["energy"]["energy"].get<double>() < 1e-12);
  check_refused("stylize '" + sample + "' -o '" + dir.file("x.obj") + "' --lambda-colour blue",
                "needs a colour on every vertex", dir.file("x.obj"));
  // Options that take lists leave the input path alone wherever they stand.
  CHECK(run_cubist("stylize -q --lambda-region sphere:0,0,0,0.3,0 --orientation 0,0,10 '" + sample +
                   "' -o '" + dir.file("y.obj") + "' --max-iters 2")
            .exit_code == 0);
  check_refused("stylize '" + sample + "' -o '" + dir.file("x.obj") + "' --lambda-region cone:1,2",
                "expected sphere:", dir.file("x.obj"));
  check_refused("stylize '" + sample + "' -o '" + dir.file("x.obj") + "' --lambda-region sphere:0,0,0,-1,0",
                "the radius must be > 0", dir.file("x.obj"));
}

TEST_CASE("PLY in and out, with lambda from a vertex property") {
  TempDir dir;
  REQUIRE(run_cubist("generate blob --detail 2 -o '" + dir.file("blob.obj") + "'").exit_code == 0);
  const cubist::MeshFile blob = cubist::read_mesh(dir.file("blob.obj"));
  std::string ply = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(blob.V.rows()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nproperty float quality\n"
                    "element face " +
                    std::to_string(blob.F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index i = 0; i < blob.V.rows(); ++i)
    ply += std::to_string(blob.V(i, 0)) + " " + std::to_string(blob.V(i, 1)) + " " +
           std::to_string(blob.V(i, 2)) + (blob.V(i, 2) > 0 ? " 0.8\n" : " 0\n");
  for (Eigen::Index f = 0; f < blob.F.rows(); ++f)
    ply += "3 " + std::to_string(blob.F(f, 0)) + " " + std::to_string(blob.F(f, 1)) + " " +
           std::to_string(blob.F(f, 2)) + "\n";
  write_text(dir.file("blob.ply"), ply);
  const Run run = run_cubist("stylize -q '" + dir.file("blob.ply") + "' -o '" + dir.file("out.ply") +
                             "' --lambda-attribute quality");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const cubist::MeshFile out = cubist::read_mesh(dir.file("out.ply"));
  CHECK(out.V.rows() == blob.V.rows());
  CHECK(out.vertex_attributes.at("quality")(0) == doctest::Approx(blob.V(0, 2) > 0 ? 0.8 : 0.0));
  CHECK((out.V - cubist::read_mesh(dir.file("blob.ply")).V).cwiseAbs().maxCoeff() > 1e-3);
  check_refused(
      "stylize '" + dir.file("blob.ply") + "' -o '" + dir.file("x.ply") + "' --lambda-attribute nope",
      "no vertex attribute 'nope'", dir.file("x.ply"));
}

TEST_CASE("--orientation-file and --orientation-region") {
  TempDir dir;
  const std::string sample = dir.file("blob.obj");
  REQUIRE(run_cubist("generate blob --detail 2 -o '" + sample + "'").exit_code == 0);
  const int n = static_cast<int>(cubist::read_mesh(sample).V.rows());
  std::string angles;
  for (int i = 0; i < n; ++i) angles += "0 0 45\n";
  write_text(dir.file("angles.txt"), angles);
  const std::string from_file = dir.file("f.obj"), global = dir.file("g.obj");
  REQUIRE(run_cubist("stylize -q '" + sample + "' -o '" + from_file + "' --orientation-file '" +
                     dir.file("angles.txt") + "'")
              .exit_code == 0);
  REQUIRE(run_cubist("stylize -q '" + sample + "' -o '" + global + "' --orientation 0,0,45").exit_code == 0);
  CHECK(read_text(from_file) == read_text(global));  // the same axes everywhere: the same result
  REQUIRE(run_cubist("stylize -q '" + sample + "' -o '" + dir.file("r.obj") +
                     "' --orientation-region sphere:1,0,0,0.8,0,0,45,0.3")
              .exit_code == 0);
  check_bad_control_file(dir, sample, "--orientation-file", "0 0 45\n",
                         "1 orientations for " + std::to_string(n) + " vertices");
  check_bad_control_file(dir, sample, "--orientation-file", "0 0 45\n0 x 1\n",
                         "bad.txt:2: cannot read a finite angle from 'x'");
  check_refused(
      "stylize '" + sample + "' -o '" + dir.file("x.obj") + "' --orientation-region sphere:0,0,0,1,45",
      "a sphere takes 4 numbers, then 3", dir.file("x.obj"));
}

TEST_CASE("--style: named polyhedra, a style file, and bad styles refused") {
  TempDir dir;
  const std::string sample = dir.file("blob.obj"), out = dir.file("o.obj");
  REQUIRE(run_cubist("generate blob --detail 2 -o '" + sample + "'").exit_code == 0);
  auto stats_of = [&](const std::string& style) {
    const Run run = run_cubist("stylize -q '" + sample + "' -o '" + out + "' --lambda 0.5 --style " + style +
                               " --stats '" + dir.file("s.json") + "'");
    CAPTURE(run.output);
    REQUIRE(run.exit_code == 0);
    return nlohmann::json::parse(read_text(dir.file("s.json")));
  };
  const nlohmann::json octahedron = stats_of("octahedron");
  CHECK(octahedron["options"]["controls"]["style"] == "octahedron");
  // Measured against the style: the octahedral h_P drops.
  CHECK(octahedron["options"]["style"]["directions_and_distances"].size() == 4);
  CHECK(octahedron["cubeness"]["result"].get<double>() < octahedron["cubeness"]["rest"].get<double>() - 0.05);
  // A file of the octahedron's face directions, with comments and the default distance, is the
  // octahedron: the same energy.
  write_text(dir.file("octa.txt"), "# octahedron\n1 1 1\n1 -1 1 1.0\n-1 1 1\n-1 -1 1  # last\n");
  const nlohmann::json from_file = stats_of("'" + dir.file("octa.txt") + "'");
  CHECK(from_file["energy"]["energy"].get<double>() ==
        doctest::Approx(octahedron["energy"]["energy"].get<double>()).epsilon(1e-12));

  // cubist energy with the same style reproduces the run's energy (the stats' is in the
  // normalised frame, as energy's).
  const Run energy =
      run_cubist("energy '" + sample + "' '" + out + "' --lambda 0.5 --style '" + dir.file("octa.txt") + "'");
  CAPTURE(energy.output);
  REQUIRE(energy.exit_code == 0);
  const nlohmann::json e = nlohmann::json::parse(energy.output.substr(energy.output.find('{')));
  CHECK(e["energy"].get<double>() ==
        doctest::Approx(from_file["energy"]["energy"].get<double>()).epsilon(1e-6));
  const std::string refused = dir.file("x.obj");
  check_refused("stylize '" + sample + "' -o '" + refused + "' --style tetrahedron",
                "--style tetrahedron: neither cube, octahedron, dodecahedron nor a readable file", refused);
  check_refused("stylize '" + sample + "' -o '" + refused + "' --style octahedron --axis-weights 1,2,1",
                "--axis-weights applies to the cube style", refused);
  check_bad_control_file(dir, sample, "--style", "1 0 0\n0 1\n",
                         "bad.txt:2: expected 'x y z' or 'x y z distance'");
  check_bad_control_file(dir, sample, "--style", "1 0 0\n0 1 0\n0 0 0\n", "bad.txt:3 is zero or not finite");
  check_bad_control_file(dir, sample, "--style", "1 0 0\n0 1 0\n0 0 1\n2 0 0\n",
                         "bad.txt:1 and " + dir.file("bad.txt") + ":4 are parallel");
  check_bad_control_file(dir, sample, "--style", "1 0 0\n0 1 0\n1 1 0\n", "lie in one plane");
  check_bad_control_file(dir, sample, "--style", "1 0 0\n0 1 0\n0 0 1 0\n",
                         "bad.txt:3: the face distance must be > 0");
}

TEST_CASE(
    "--weights: the stats name the scheme and the negative weights, energy evaluates with the same weights") {
  TempDir dir;
  const std::string sample = dir.file("b.obj"), out = dir.file("o.obj"), stats = dir.file("s.json");
  // A bumpy sphere at this detail has obtuse triangles where its bumps are steep.
  REQUIRE(run_cubist("generate bumpy --detail 2 -o '" + sample + "'").exit_code == 0);
  const Run run =
      run_cubist("stylize '" + sample + "' -o '" + out + "' --weights clamped --stats '" + stats + "'");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(stats));
  CHECK(j["weights"]["scheme"] == "clamped");
  CHECK(j["weights"]["negative"].get<int>() > 0);
  CHECK(j["flipped_faces"].get<int>() == 0);
  const Run energy = run_cubist("energy '" + sample + "' '" + out + "' --frame input --weights clamped");
  REQUIRE(energy.exit_code == 0);
  const nlohmann::json e = nlohmann::json::parse(energy.output.substr(energy.output.find('{')));
  CHECK(e["energy"].get<double>() == doctest::Approx(j["energy"]["energy"].get<double>()).epsilon(1e-6));
  CHECK(e["weights"] == "clamped");
  std::filesystem::remove(out);
  check_refused("stylize '" + sample + "' -o '" + out + "' --weights sharp", "--weights", out);
  // The default: clamped where the mesh has negative weights, said in the summary; --plain keeps
  // the paper's cotangent weights.
  const Run automatic =
      run_cubist("stylize '" + sample + "' -o '" + out + "' --max-iters 3 --stats '" + stats + "'");
  REQUIRE(automatic.exit_code == 0);
  CHECK(automatic.output.find("weights clamped: " + std::to_string(j["weights"]["negative"].get<int>()) +
                              " of the mesh's cotangent weights are negative") != std::string::npos);
  REQUIRE(
      run_cubist("stylize '" + sample + "' -o '" + out + "' --plain --max-iters 3 --stats '" + stats + "'")
          .exit_code == 0);
  CHECK(nlohmann::json::parse(read_text(stats))["weights"]["scheme"] == "cotan");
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
  // As cubified as the indexed sphere the soup was made from (whose vertex order it welds into).
  REQUIRE(run_cubist("stylize '" + sphere + "' -o '" + dir.file("indexed.obj") + "' --stats '" + stats + "'")
              .exit_code == 0);
  const nlohmann::json indexed = nlohmann::json::parse(read_text(stats));
  CHECK(j["cubeness"]["result"].get<double>() < j["cubeness"]["rest"].get<double>() - 0.02);
  CHECK(j["cubeness"]["result"].get<double>() ==
        doctest::Approx(indexed["cubeness"]["result"].get<double>()).epsilon(1e-4));
  // Without welding each triangle is a piece of its own: the warning says what it looks like.
  const Run unwelded = run_cubist("stylize '" + soup + "' -o '" + out + "' --no-weld --max-iters 2");
  REQUIRE(unwelded.exit_code == 0);
  CHECK(unwelded.output.find("looks like a triangle soup") != std::string::npos);
  check_refused("stylize '" + soup + "' -o '" + dir.file("x.obj") + "' --weld-tolerance 0.5",
                "--weld-tolerance", dir.file("x.obj"));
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
        "--weld-tolerance 0.5", "--hierarchy 99", "--style nothing"}) {
    CAPTURE(arguments);
    const Run run = run_cubist(stylize + arguments);
    CAPTURE(run.output);
    CHECK(run.exit_code == 2);
    CHECK(line_count(run.output) == 1);
    CHECK(run.output.find("cubist stylize --help") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
  }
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
