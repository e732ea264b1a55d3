// The preview window under a virtual X server (Xvfb): scripted keys, a screenshot, a saved mesh,
// a clean exit with the validation layer on; and a clear refusal without a display.
#include <cstdlib>
#include <filesystem>

#include <doctest/doctest.h>
#include <png.h>

#include "cubist/mesh_io.h"
#include "test_files.h"
#include "xvfb.h"

using cubist::testing::read_text;
using cubist::testing::run_command;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::xvfb_run;

namespace {

// The fraction of a PNG's pixels that are not the white background, and whether any of them
// touches the border; a fraction below 0 when the file does not decode.
std::pair<double, bool> foreground(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return {-1.0, false};
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) return {-1.0, false};
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  int covered = 0;
  bool border = false;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = &rgb[3 * (static_cast<size_t>(y) * w + x)];
      if (p[0] < 250 || p[1] < 250 || p[2] < 250) {
        ++covered;
        border |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
      }
    }
  return {static_cast<double>(covered) / (w * h), border};
}

}  // namespace

TEST_CASE("preview: scripted keys under Xvfb, a screenshot, a saved mesh, no validation errors") {
  const std::string xvfb = xvfb_run();
  if (xvfb.empty()) return;
  TempDir dir;
  const std::string mesh = dir.file("blob.obj"), saved = dir.file("saved.obj"), shot = dir.file("shot.png");
  REQUIRE(run_cubist("generate blob --detail 3 -o '" + mesh + "'").exit_code == 0);
  // Lambda up twice, edges on, the cube turned, smooth shading, perspective, save, then a pause
  // and single steps.
  const auto run = run_command(xvfb + "'" + CUBIST_EXE + "' preview '" + mesh + "' -o '" + saved +
                               "' --frames 60 --keys '....++..w..>..f..c.......s.. n.n.n' --screenshot '" +
                               shot + "' --size 320x240 --validation --backend cpu");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("closed after 60 frames") != std::string::npos);
  CHECK(run.output.find("saved " + saved) != std::string::npos);
  CHECK(run.output.find("validation error") == std::string::npos);
  CHECK(run.output.find("validation warning") == std::string::npos);
  // The solver ran: the saved mesh is the input moved, with the same connectivity.
  const cubist::MeshFile rest = cubist::read_mesh(mesh), result = cubist::read_mesh(saved);
  REQUIRE(result.V.rows() == rest.V.rows());
  CHECK(result.F == rest.F);
  CHECK((result.V - rest.V).cwiseAbs().maxCoeff() > 1e-3);
  // The screenshot is the window's size.
  const std::string png = read_text(shot);
  CHECK(png.rfind("\x89PNG\r\n\x1a\n", 0) == 0);
  CHECK(png.substr(16, 8) == std::string("\0\0\x01\x40\0\0\0\xf0", 8));  // 320 x 240
  // Copied out of the window's swapchain: the mesh, framed, not a blank image.
  const auto [fraction, on_border] = foreground(shot);
  MESSAGE("the screenshot's foreground covers " << fraction << " of it");
  CHECK(fraction > 0.05);
  CHECK(fraction < 0.9);
  CHECK_FALSE(on_border);

  // The solver on the Vulkan backend beside the window's own device, a style turned, a restart.
  const auto gpu =
      run_command(xvfb + "'" + CUBIST_EXE + "' preview '" + mesh + "' -o '" + saved +
                  "' --frames 40 --keys '...<..r...s' --size 200x150 --validation --backend vulkan "
                  "--style octahedron");
  CAPTURE(gpu.output);
  CHECK(gpu.exit_code == 0);
  CHECK(gpu.output.find("closed after 40 frames") != std::string::npos);
  CHECK(gpu.output.find("validation error") == std::string::npos);
}

TEST_CASE("preview without a display or with bad options says why and exits non-zero") {
  TempDir dir;
  const std::string mesh = dir.file("blob.obj");
  REQUIRE(run_cubist("generate blob --detail 1 -o '" + mesh + "'").exit_code == 0);
  const auto headless = run_command("env -u DISPLAY -u WAYLAND_DISPLAY '" + std::string(CUBIST_EXE) +
                                    "' preview '" + mesh + "' --frames 3");
  CAPTURE(headless.output);
  CHECK(headless.exit_code != 0);
  CHECK(headless.output.find("cubist preview: cannot open a window") != std::string::npos);
  const auto keys = run_cubist("preview '" + mesh + "' --keys 'x'");
  CHECK(keys.exit_code != 0);
  CHECK(keys.output.find("--keys: unknown key 'x'") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.file("blob_preview.obj")));
}
