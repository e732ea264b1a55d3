// Drawing with Vulkan (host/render/): offscreen renders in every look, the up axis, and the
// `cubist render` command, on whatever Vulkan device there is (lavapipe in CI).
#include <filesystem>

#include <doctest/doctest.h>

#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "test_files.h"
#include "vulkan_device.h"
#include "vulkan_render.h"

using namespace cubist;
using cubist::testing::device;

TEST_CASE("offscreen render: not blank, framed, and the cubified mesh looks different, in every look") {
  const auto context = device(true);
  if (!context) return;
  const TriangleMesh m = blob(3);
  const StylizeResult cubic = stylize(m.V, m.F, StylizeOptions{});
  vk::RenderOptions plain;
  plain.width = 160;
  plain.height = 120;
  vk::RenderOptions smooth = plain, edges = plain, perspective = plain;
  smooth.shading = vk::Shading::smooth;
  edges.edges = true;
  perspective.projection = vk::Projection::perspective;
  const int width = plain.width, height = plain.height;
  auto foreground = [&](const std::vector<uint8_t>& rgba, int x, int y) {
    const size_t p = 4 * (static_cast<size_t>(y) * width + x);
    return rgba[p] < 250 || rgba[p + 1] < 250 || rgba[p + 2] < 250;  // the background is white
  };
  auto brightness = [](const std::vector<uint8_t>& rgba) {
    double sum = 0.0;
    for (size_t p = 0; p < rgba.size(); p += 4) sum += rgba[p];
    return sum / static_cast<double>(rgba.size() / 4);
  };
  auto differing = [](const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    int count = 0;
    for (size_t p = 0; p < a.size(); p += 4) count += a[p] != b[p];
    return count;
  };
  std::vector<std::vector<uint8_t>> befores;
  for (const vk::RenderOptions& options : {plain, smooth, edges, perspective}) {
    const std::vector<uint8_t> before = vk::render(*context, m.V, m.F, options);
    const std::vector<uint8_t> after = vk::render(*context, cubic.U, m.F, options);
    for (const auto* image : {&before, &after}) {
      int covered = 0;
      bool on_border = false;
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
          if (foreground(*image, x, y)) {
            ++covered;
            on_border |= x == 0 || y == 0 || x == width - 1 || y == height - 1;
          }
      const double fraction = static_cast<double>(covered) / (width * height);
      MESSAGE("smooth " << (options.shading == vk::Shading::smooth) << " edges " << options.edges
                        << " perspective " << (options.projection == vk::Projection::perspective)
                        << ": foreground covers " << fraction << " of the image");
      CHECK(fraction > 0.1);
      CHECK(fraction < 0.9);
      CHECK_FALSE(on_border);
    }
    CHECK(differing(before, after) > 100);
    befores.push_back(before);
  }
  CHECK(differing(befores[0], befores[1]) > 100);                // smooth shading is not flat shading
  CHECK(brightness(befores[2]) < brightness(befores[0]) - 5.0);  // the edges darken the surface
  CHECK(differing(befores[0], befores[3]) > 100);  // nor is the perspective camera the orthographic one
  CHECK(context->validation_errors() == 0);
}

TEST_CASE("a y-up mesh is drawn as the same mesh turned z-up") {
  const auto context = device(true);
  if (!context) return;
  const TriangleMesh m = jittered(torus(24, 12), 0.3, 7);  // no symmetry to hide a wrong turn
  Vertices z_up(m.V.rows(), 3);
  z_up << m.V.col(0), -m.V.col(2), m.V.col(1);  // y up onto z, the front (+z) to -y
  vk::RenderOptions y_view;
  y_view.width = y_view.height = 96;
  y_view.up_axis = 1;
  vk::RenderOptions z_view = y_view;
  z_view.up_axis = 2;
  const std::vector<uint8_t> a = vk::render(*context, m.V, m.F, y_view),
                             b = vk::render(*context, z_up, m.F, z_view);
  int differing = 0, drawn = 0;
  for (size_t p = 0; p < a.size(); p += 4) {
    differing += std::abs(a[p] - b[p]) > 2;
    drawn += a[p] < 250;
  }
  CHECK(drawn > 500);
  CHECK(differing < 20);                               // float rounding on a few edge pixels at most
  CHECK(vk::render(*context, m.V, m.F, z_view) != a);  // and the up axis does change the picture
}

TEST_CASE("cubist render writes a PNG and refuses bad options") {
  const auto context = device();
  if (!context) return;
  cubist::testing::TempDir dir;
  const std::string mesh = dir.file("s.obj"), png = dir.file("s.png");
  REQUIRE(cubist::testing::run_cubist("generate sphere --detail 2 -o '" + mesh + "'").exit_code == 0);
  const auto run =
      cubist::testing::run_cubist("render '" + mesh + "' '" + mesh + "' -o '" + png +
                                  "' --size 64x48 --view top --shading smooth --edges --camera perspective");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string bytes = cubist::testing::read_text(png);
  CHECK(bytes.rfind("\x89PNG\r\n\x1a\n", 0) == 0);
  CHECK(bytes.substr(16, 8) == std::string("\0\0\0\x80\0\0\0\x30", 8));  // two 64x48 panels side by side
  // stylize --render: input and result side by side, 2 x 600 by 600 pixels.
  const std::string pair = dir.file("pair.png");
  REQUIRE(cubist::testing::run_cubist("stylize -q '" + mesh + "' -o '" + dir.file("c.obj") + "' --render '" +
                                      pair + "'")
              .exit_code == 0);
  const std::string header = cubist::testing::read_text(pair).substr(16, 8);  // IHDR width, height
  CHECK(header == std::string("\0\0\x04\xb0\0\0\x02\x58", 8));
  // Its look options, checked before the run: a bad one leaves no output behind.
  CHECK(cubist::testing::run_cubist("stylize -q '" + mesh + "' -o '" + dir.file("d.obj") + "' --render '" +
                                    dir.file("d.png") + "' --size 64x48 --edges --camera perspective")
            .exit_code == 0);
  CHECK(cubist::testing::read_text(dir.file("d.png")).substr(16, 8) ==
        std::string("\0\0\0\x80\0\0\0\x30", 8));
  CHECK(cubist::testing::run_cubist("stylize -q '" + mesh + "' -o '" + dir.file("e.obj") + "' --render '" +
                                    dir.file("e.png") + "' --size 1x1")
            .exit_code != 0);
  CHECK_FALSE(std::filesystem::exists(dir.file("e.obj")));
  CHECK(cubist::testing::run_cubist("render '" + mesh + "' -o '" + dir.file("x.png") + "' --size 3x3")
            .exit_code != 0);
  CHECK(cubist::testing::run_cubist("render '" + mesh + "' -o '" + dir.file("x.png") + "' --view sideways")
            .exit_code != 0);
  CHECK(cubist::testing::run_cubist("render '" + mesh + "' -o '" + dir.file("x.jpg") + "'").exit_code != 0);
  CHECK(cubist::testing::run_cubist("render '" + mesh + "' -o '" + dir.file("x.png") + "' --camera fisheye")
            .exit_code != 0);
  CHECK_FALSE(std::filesystem::exists(dir.file("x.png")));
}
