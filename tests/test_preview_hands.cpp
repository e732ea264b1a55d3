// The preview's hands under Xvfb, driven through --script (the path the real mouse takes): a
// handle dragged by a known offset lands on the unprojected cursor and the saved controls
// reproduce the result through `cubist stylize`; the brush paints half a sphere round; undo and
// redo give back the controls exactly; a click on the background changes nothing; a drag out of
// the window stops at its border; a bad script line is named.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cubist/mesh_io.h"
#include "test_files.h"
#include "geometry/vertex_geometry.h"
#include "vulkan_render.h"
#include "xvfb.h"

using cubist::testing::read_text;
using cubist::testing::run_command;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::xvfb_run;

namespace {

constexpr int kWidth = 320, kHeight = 240;

// The preview of `mesh` (iso view, 320 x 240, the CPU solver) running `script`; its output.
cubist::testing::Run preview(const std::string& xvfb, const TempDir& dir, const std::string& mesh,
                             const std::string& script, const std::string& options = "") {
  const std::string path = dir.file("script.txt");
  std::ofstream(path) << script;
  const auto run = run_command(xvfb + "'" + CUBIST_EXE + "' preview '" + mesh + "' --size " +
                               std::to_string(kWidth) + "x" + std::to_string(kHeight) +
                               " --backend cpu --validation -q --script '" + path + "' " + options);
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("validation") == std::string::npos);
  return run;
}

// Where a point of the mesh's frame shows in the window: the camera of `--view iso` (or another
// azimuth and elevation) on a y-up mesh.
Eigen::Vector2d pixel_of(const cubist::Vertices& rest, const Eigen::Vector3d& point, double azimuth = -45,
                         double elevation = 35.264) {
  cubist::vk::RenderOptions view;
  view.width = kWidth, view.height = kHeight, view.up_axis = 1;
  view.azimuth_deg = azimuth, view.elevation_deg = elevation;
  const Eigen::Vector4d clip = cubist::vk::view_projection(cubist::vk::bounds_of(rest), view) * point.homogeneous();
  return {(clip(0) / clip(3) + 1.0) * 0.5 * kWidth, (clip(1) / clip(3) + 1.0) * 0.5 * kHeight};
}

struct Pin {
  int vertex = -1;
  Eigen::Vector3d target;
};
std::vector<Pin> read_pins(const std::string& path) {
  std::istringstream in(read_text(path));
  std::vector<Pin> pins;
  Pin pin;
  while (in >> pin.vertex >> pin.target(0) >> pin.target(1) >> pin.target(2)) pins.push_back(pin);
  return pins;
}

std::vector<double> read_values(const std::string& path) {
  std::istringstream in(read_text(path));
  std::vector<double> values;
  for (double v; in >> v;) values.push_back(v);
  return values;
}

// The saved command, run with this build's cubist.
int run_saved_command(const std::string& cmd_file) {
  std::string command = read_text(cmd_file);
  REQUIRE(command.rfind("cubist stylize ", 0) == 0);
  command.replace(0, 6, std::string("'") + CUBIST_EXE + "'");
  command.pop_back();  // the newline
  return run_command(command + " -q").exit_code;
}

double diagonal(const cubist::Vertices& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

}  // namespace

TEST_CASE("preview hands: a handle dragged lands on the cursor, and the saved controls reproduce the result") {
  const std::string xvfb = xvfb_run();
  if (xvfb.empty()) return;
  TempDir dir;
  const std::string mesh = dir.file("sphere.obj");
  REQUIRE(run_cubist("generate sphere --detail 3 -o '" + mesh + "'").exit_code == 0);
  // The iso camera frames the bounding box's sphere: the unit sphere shows 66 pixels wide about
  // the centre (160, 120). Two handles: one held where it was placed, one dragged 50 pixels right
  // and 30 up, then out of the window (the drag stops at its border) and back in.
  const std::string shown = dir.file("shown.obj"), cold = dir.file("cold.obj"), prefix = dir.file("drag");
  preview(xvfb, dir, mesh,
          "wait\n"
          "drag 160 170 160 170 1   # placed, not moved\n"
          "drag 160 75 210 45 10\n"
          "wait\n"
          "save-controls " + prefix + "\nsave " + shown + "\n"
          "drag 210 45 5000 45 4\n"
          "wait\n"
          "save-controls " + prefix + "_out\n"
          "drag 319 45 210 45 4\n"
          "wait\n"
          "save-controls " + prefix + "_back\n"
          "key r\n"                 // solved again from the input with the controls as they are
          "wait\n"
          "save " + cold + "\n");
  const cubist::MeshFile rest = cubist::read_mesh(mesh), result = cubist::read_mesh(shown);
  const std::vector<Pin> pins = read_pins(prefix + ".pins");
  REQUIRE(pins.size() == 2);
  const double diag = diagonal(rest.V);
  for (const Pin& pin : pins) CHECK((result.V.row(pin.vertex).transpose() - pin.target).norm() < 1e-6 * diag);
  // The held one sits where the shape had it under the cursor; the dragged one under the cursor's end.
  CHECK((pixel_of(rest.V, pins[0].target) - Eigen::Vector2d(160, 170)).norm() < 6.0);
  CHECK((pixel_of(rest.V, pins[1].target) - Eigen::Vector2d(210, 45)).norm() < 1e-6);
  CHECK((result.V - rest.V).rowwise().norm().maxCoeff() > 0.05 * diag);
  // Out of the window: the target stops under its right border.
  const std::vector<Pin> out = read_pins(prefix + "_out.pins");
  REQUIRE(out.size() == 2);
  CHECK(out[1].vertex == pins[1].vertex);
  CHECK(std::abs(pixel_of(rest.V, out[1].target)(0) - (kWidth - 1)) < 1e-6);
  CHECK(std::abs(pixel_of(rest.V, out[1].target)(1) - 45) < 1e-6);
  // Back from the border: the marker there took the grab (the same vertex), under the cursor again.
  const std::vector<Pin> back = read_pins(prefix + "_back.pins");
  REQUIRE(back.size() == 2);
  CHECK(back[1].vertex == pins[1].vertex);
  CHECK((pixel_of(rest.V, back[1].target) - Eigen::Vector2d(210, 45)).norm() < 1e-6);

  // The saved command solves the input cold with the same controls: bit for bit what the preview
  // shows after R (a restart with them). The preview's own shape came warm through every drag on
  // the way: another minimum of the same energy, as near as the stopping rule and the path allow.
  REQUIRE(run_saved_command(prefix + "_back.cmd") == 0);
  CHECK(cubist::read_mesh(prefix + "_back_result.obj").V == cubist::read_mesh(cold).V);
  REQUIRE(run_saved_command(prefix + ".cmd") == 0);
  const cubist::MeshFile again = cubist::read_mesh(prefix + "_result.obj");
  const double apart = (again.V - result.V).rowwise().norm().maxCoeff();
  MESSAGE("the saved command's result is " << apart / diag << " of the diagonal from the warm preview's");
  for (const Pin& pin : pins) CHECK((again.V.row(pin.vertex).transpose() - pin.target).norm() < 1e-6 * diag);
}

TEST_CASE("preview hands: the brush paints half a sphere round, undo and redo give the controls back") {
  const std::string xvfb = xvfb_run();
  if (xvfb.empty()) return;
  TempDir dir;
  const std::string mesh = dir.file("sphere.obj");
  REQUIRE(run_cubist("generate sphere --detail 3 -o '" + mesh + "'").exit_code == 0);
  // Converged, then paused, so that the strokes paint one shape: from the front, strokes down
  // its left side (it shows about 69 pixels wide about (160, 120)), then from the back, after
  // a middle-drag orbit of 2 x 225 pixels, 180 degrees, down the same side. The brush reaches
  // through (1.05: 0.08 x 1.1^14 of the diagonal 3.46), the whole of the left half and none of
  // the right.
  const std::string canvas = dir.file("canvas.obj");
  std::string script = "wait\nsave " + canvas + "\nkey space\nkey b\nwheel 14 ctrl\n";
  const std::string orbit = "move 40 230\ndown middle\nmove 265 230\nup middle\n";
  for (int k = 0; k < 6; ++k) script += k % 2 ? "drag 106 70 106 170 16 shift\n" : "drag 112 170 112 70 16 shift\n";
  script += orbit + orbit;
  for (int k = 0; k < 6; ++k) script += k % 2 ? "drag 214 70 214 170 16 shift\n" : "drag 208 170 208 70 16 shift\n";
  script += "save-controls " + dir.file("before") + "\ndrag 208 90 208 150 8 shift\n";  // one stroke more
  script += "key space\nwait\nsave-controls " + dir.file("painted") + "\nsave " + dir.file("painted.obj") + "\n" +
            "key z ctrl\nsave-controls " + dir.file("undone") + "\n" + "key z ctrl+shift\nsave-controls " +
            dir.file("redone") + "\n" + "move 3 3\ndown left\nup left\nsave-controls " + dir.file("clicked") + "\n";
  preview(xvfb, dir, mesh, script, "--view front");

  const cubist::MeshFile rest = cubist::read_mesh(mesh), painted_on = cubist::read_mesh(canvas),
                         result = cubist::read_mesh(dir.file("painted.obj"));
  const std::vector<double> lambda = read_values(dir.file("painted.lambda"));
  REQUIRE(lambda.size() == static_cast<size_t>(rest.V.rows()));
  // The front view of a y-up mesh looks along -z: its left is -x.
  std::vector<int> left, right;
  for (int v = 0; v < rest.V.rows(); ++v) {
    const double x = painted_on.V(v, 0);
    if (x < -0.6) CHECK(lambda[v] == 0.0);
    if (x > 0.45) CHECK(lambda[v] == 0.2);
    if (x < -0.3) left.push_back(v);
    if (x > 0.3) right.push_back(v);
  }
  // Cubeness of each half, as the mean |n|_1 of its vertex normals: the painted half stays round.
  const auto mean_l1 = [](const cubist::Vertices& V, const cubist::Faces& F, const std::vector<int>& half) {
    const cubist::Vertices N = cubist::area_weighted_vertex_normals(V, F);
    double sum = 0.0;
    for (int v : half) sum += N.row(v).normalized().cwiseAbs().sum();
    return sum / static_cast<double>(half.size());
  };
  const double round_left = mean_l1(result.V, rest.F, left), cubic_right = mean_l1(result.V, rest.F, right);
  MESSAGE("mean |n|_1: the painted half " << round_left << ", the other " << cubic_right << ", both before "
                                          << mean_l1(painted_on.V, rest.F, left) << " and "
                                          << mean_l1(painted_on.V, rest.F, right));
  CHECK(round_left > cubic_right + 0.05);
  CHECK(round_left > mean_l1(painted_on.V, rest.F, left) + 0.05);
  CHECK(std::abs(cubic_right - mean_l1(painted_on.V, rest.F, right)) < 0.05);

  // Undo gives back the controls before the last stroke, exactly; redo those after it.
  CHECK(read_text(dir.file("undone.lambda")) != read_text(dir.file("painted.lambda")));
  CHECK(read_text(dir.file("undone.lambda")) == read_text(dir.file("before.lambda")));
  CHECK(read_text(dir.file("undone.pins")) == read_text(dir.file("before.pins")));
  CHECK(read_text(dir.file("redone.lambda")) == read_text(dir.file("painted.lambda")));
  // A click on the background changes nothing (in the brush mode as out of it).
  CHECK(read_text(dir.file("clicked.lambda")) == read_text(dir.file("redone.lambda")));
  CHECK(read_text(dir.file("clicked.pins")) == read_text(dir.file("redone.pins")));
}

TEST_CASE("preview hands: turns about any axis are saved with the controls and reproduce bit for bit") {
  const std::string xvfb = xvfb_run();
  if (xvfb.empty()) return;
  TempDir dir;
  const std::string mesh = dir.file("blob.obj");
  REQUIRE(run_cubist("generate blob --detail 2 -o '" + mesh + "'").exit_code == 0);
  // On top of a global orientation, and of per-vertex ones (a region): keys about x and y, a
  // trackball drag; R solves from the input with them, which the saved command must equal.
  for (const std::string orientation : {"--orientation 10,0,0", "--orientation-region sphere:0,0,0,0.6,0,0,30"}) {
    CAPTURE(orientation);
    const std::string prefix = dir.file("turned");
    preview(xvfb, dir, mesh,
            "key x\nkey y shift\ndrag 60 60 90 75 5 ctrl\nwait\nkey r\nwait\nsave " + dir.file("cold.obj") +
                "\nsave-controls " + prefix + "\nkey z ctrl\nsave-controls " + prefix + "_undone\n",
            orientation);
    const std::string command = read_text(prefix + ".cmd");
    CHECK(command.find(orientation.find("region") != std::string::npos ? "--orientation-file" : "--orientation ") !=
          std::string::npos);
    REQUIRE(run_saved_command(prefix + ".cmd") == 0);
    CHECK(cubist::read_mesh(prefix + "_result.obj").V == cubist::read_mesh(dir.file("cold.obj")).V);
    // Undone, the trackball's turn is gone; the keys' stay.
    CHECK(read_text(prefix + "_undone.cmd") != command);
    CHECK(read_text(prefix + "_undone.lambda") == read_text(prefix + ".lambda"));
  }
  // No turn: the command line's own orientation goes through as given.
  const std::string plain = dir.file("plain");
  preview(xvfb, dir, mesh, "save-controls " + plain + "\n", "--orientation 10,0,0");
  CHECK(read_text(plain + ".cmd").find("--orientation 10,0,0") != std::string::npos);
}

TEST_CASE("preview hands: a click on the background places nothing; a bad script line is named") {
  TempDir dir;
  const std::string mesh = dir.file("blob.obj");
  REQUIRE(run_cubist("generate blob --detail 1 -o '" + mesh + "'").exit_code == 0);
  std::ofstream(dir.file("bad.txt")) << "move 1 2\n# fine\n\njump 3 4\n";
  const auto bad = run_cubist("preview '" + mesh + "' --script '" + dir.file("bad.txt") + "'");
  CHECK(bad.exit_code != 0);
  CHECK(bad.output.find(dir.file("bad.txt") + ":4: no event 'jump'") != std::string::npos);
  std::ofstream(dir.file("bad2.txt")) << "drag 1 2 3\n";
  CHECK(run_cubist("preview '" + mesh + "' --script '" + dir.file("bad2.txt") + "'").output.find(":1: expected 'drag") !=
        std::string::npos);
  std::ofstream(dir.file("bad3.txt")) << "down left hyper\n";
  CHECK(run_cubist("preview '" + mesh + "' --script '" + dir.file("bad3.txt") + "'").output.find(":1: no modifier 'hyper'") !=
        std::string::npos);

  const std::string xvfb = xvfb_run();
  if (xvfb.empty()) return;
  preview(xvfb, dir, mesh,
          "save-controls " + dir.file("a") + "\nmove 4 4\ndown left\nup left\ndown right\nup right\nsave-controls " +
              dir.file("b") + "\n");
  CHECK(read_text(dir.file("a.pins")).empty());
  CHECK(read_text(dir.file("b.pins")).empty());
  CHECK(read_text(dir.file("a.lambda")) == read_text(dir.file("b.lambda")));
}
