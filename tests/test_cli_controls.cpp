// The artistic controls from the command line: stopping rules, per-vertex lambda (files, colours,
// regions, PLY properties), orientations, axis weights, pins, styles and edge weights.
#include <cmath>
#include <filesystem>

#include <Eigen/Geometry>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "cubist/mesh_io.h"
#include "cubist/weld.h"
#include "cli_checks.h"
#include "test_files.h"

using cubist::testing::check_bad_control_file;
using cubist::testing::check_option_refused;
using cubist::testing::check_refused;
using cubist::testing::line_count;
using cubist::testing::read_text;
using cubist::testing::Run;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::write_text;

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
  CHECK(csv.rfind("iteration,level,accelerated,rejected,energy,arap,l1,reldV,energy_change,admm_mean,admm_max,"
                  "admm_capped,primal_mean,primal_max,dual_mean,dual_max,local_ms,transfer_ms,global_ms\n",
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
  check_option_refused(dir, sample, "--orientation-axis 0,0,0,30", "non-zero direction");
  check_option_refused(dir, sample, "--axis-weights 1,-1,1", "axis weight must be");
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
  check_option_refused(dir, sample, "--lambda-colour blue", "needs a colour on every vertex");
  // Options that take lists leave the input path alone wherever they stand.
  CHECK(run_cubist("stylize -q --lambda-region sphere:0,0,0,0.3,0 --orientation 0,0,10 '" + sample +
                   "' -o '" + dir.file("y.obj") + "' --max-iters 2")
            .exit_code == 0);
  check_option_refused(dir, sample, "--lambda-region cone:1,2", "expected sphere:");
  check_option_refused(dir, sample, "--lambda-region sphere:0,0,0,-1,0", "the radius must be > 0");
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
  const std::string octahedron_file = dir.file("octa.txt");
  const nlohmann::json from_file = stats_of("'" + octahedron_file + "'");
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
                "--style tetrahedron: neither a named style (cube, octahedron or dodecahedron) nor a file", refused);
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

TEST_CASE("--refine: a coarse mesh is solved on a refinement, a box stays a box, a fine one is untouched") {
  TempDir dir;
  // A 20 mm box of 12 triangles, as a CAD export writes one.
  std::string box;
  const char* corners[8] = {"0 0 0", "20 0 0", "20 20 0", "0 20 0", "0 0 20", "20 0 20", "20 20 20", "0 20 20"};
  for (const char* c : corners) box.append("v ").append(c).append("\n");
  box += "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  write_text(dir.file("box.obj"), box);
  const auto stats_of = [&](const std::string& input, const std::string& refine) {
    const Run run = run_cubist("stylize '" + dir.file(input) + "' -o '" + dir.file("out_" + refine + "_" + input) +
                               "' --refine " + refine + " --stats '" + dir.file("s.json") + "'");
    CAPTURE(run.output);
    REQUIRE(run.exit_code == 0);
    return nlohmann::json::parse(read_text(dir.file("s.json")));
  };
  const nlohmann::json boxed = stats_of("box.obj", "auto");
  CHECK(boxed["refinement"]["levels"].get<int>() > 0);
  CHECK(std::abs(boxed["cubeness"]["result"].get<double>() - 1.0) < 1e-3);
  CHECK(boxed["stop_reason"] == "reldV");
  const cubist::MeshFile out = cubist::read_mesh(dir.file("out_auto_box.obj"));
  CHECK(out.V.rows() == 8);  // the file's own layout
  CHECK(out.polygon_count() == 6);
  // A coarse sphere: more cubic on the refinement than as it is, converged by the stopping rule.
  REQUIRE(run_cubist("generate sphere --detail 1 -o '" + dir.file("coarse.obj") + "'").exit_code == 0);
  const nlohmann::json refined = stats_of("coarse.obj", "auto"), plain = stats_of("coarse.obj", "off");
  CHECK(refined["cubeness"]["result"].get<double>() < plain["cubeness"]["result"].get<double>() - 0.1);
  CHECK(refined["stop_reason"] == "reldV");
  // A mesh fine enough is solved as it is: the same file bit for bit either way.
  REQUIRE(run_cubist("generate sphere --detail 4 -o '" + dir.file("fine.obj") + "'").exit_code == 0);
  CHECK(stats_of("fine.obj", "auto")["refinement"]["levels"] == 0);
  stats_of("fine.obj", "off");
  CHECK(read_text(dir.file("out_auto_fine.obj")) == read_text(dir.file("out_off_fine.obj")));
  check_refused("stylize '" + dir.file("box.obj") + "' -o '" + dir.file("x.obj") + "' --refine 9", "--refine",
                dir.file("x.obj"));
}
