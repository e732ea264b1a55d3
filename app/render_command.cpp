#include "render_command.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "usage_error.h"

#ifdef CUBIST_HAVE_VULKAN
#include "png_writer.h"
#include "stylize_inputs.h"
#include "vulkan_context.h"
#include "vulkan_error.h"
#endif

namespace cubist::cli {

#ifdef CUBIST_HAVE_VULKAN
namespace {

struct Panel {
  const Vertices* V;
  const Faces* F;
};

// The panels left to right in one PNG, each `options.width` wide, one camera framed on all of them.
// Returns the image's size, WxH.
std::string write_panels(const std::string& path, const std::vector<Panel>& panels,
                         const vk::RenderOptions& options, int device, const char* what) {
  Eigen::AlignedBox3d all;  // empty; grows to hold every panel's mesh
  for (const Panel& p : panels) all.extend(vk::bounds_of(*p.V));
  const size_t width = panels.size() * static_cast<size_t>(options.width);
  if (width > 16384) throw UsageError(std::string(what) + ": the panels would be wider than 16384 pixels");
  std::vector<uint8_t> image(4 * width * static_cast<size_t>(options.height));
  try {
    const vk::Context context(vk::ContextOptions{device, false});
    const size_t row = 4 * static_cast<size_t>(options.width);
    for (size_t k = 0; k < panels.size(); ++k) {
      const std::vector<uint8_t> panel = vk::render(context, *panels[k].V, *panels[k].F, options, &all);
      for (int y = 0; y < options.height; ++y)
        std::copy_n(panel.begin() + y * row, row, image.begin() + (y * panels.size() + k) * row);
    }
  } catch (const vk::NoSuchDevice& why) {
    throw UsageError(std::string("--device: ") + why.what());
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(std::string(what) + " needs a Vulkan device: " + why.what());
  }
  write_png(path, static_cast<int>(width), options.height, image);
  return std::to_string(width) + "x" + std::to_string(options.height);
}

// The whole of `text` as a number, or false.
bool whole_number(std::string_view text, long long& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && error == std::errc() && end == text.data() + text.size();
}
bool finite_number(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && error == std::errc() && end == text.data() + text.size() && std::isfinite(value);
}

}  // namespace

vk::RenderOptions render_options(const ViewArgs& look) {
  vk::RenderOptions options;
  options.up_axis = look.up_axis;
  // Each number read whole and range-checked before it is narrowed ('4294967360x64' wrapped to
  // 64x64 through %d; '64x64junk' and '10,20junk' must be refused).
  const std::string_view size = look.size;
  const size_t x = size.find('x');
  long long width = 0, height = 0;
  if (x == std::string_view::npos || !whole_number(size.substr(0, x), width) ||
      !whole_number(size.substr(x + 1), height) || width < 16 || height < 16 || width > 8192 || height > 8192)
    throw UsageError("--size: expected WxH between 16x16 and 8192x8192, got '" + look.size + "'");
  options.width = static_cast<int>(width);
  options.height = static_cast<int>(height);
  if (look.view == "front")
    options.azimuth_deg = -90, options.elevation_deg = 0;
  else if (look.view == "side")
    options.azimuth_deg = 0, options.elevation_deg = 0;
  else if (look.view == "top")
    options.azimuth_deg = -90, options.elevation_deg = 90;
  else if (look.view == "iso")
    options.azimuth_deg = -45, options.elevation_deg = 35.264;
  else if (const size_t comma = look.view.find(',');
           comma == std::string::npos ||
           !finite_number(std::string_view(look.view).substr(0, comma), options.azimuth_deg) ||
           !finite_number(std::string_view(look.view).substr(comma + 1), options.elevation_deg))
    throw UsageError("--view: expected front, side, top, iso or AZIMUTH,ELEVATION in degrees, got '" +
                     look.view + "'");
  if (look.shading != "flat" && look.shading != "smooth")
    throw UsageError("--shading: expected flat or smooth, got '" + look.shading + "'");
  options.shading = look.shading == "smooth" ? vk::Shading::smooth : vk::Shading::flat;
  if (look.camera != "orthographic" && look.camera != "perspective")
    throw UsageError("--camera: expected orthographic or perspective, got '" + look.camera + "'");
  options.projection =
      look.camera == "perspective" ? vk::Projection::perspective : vk::Projection::orthographic;
  options.edges = look.edges;
  return options;
}
#endif

void check_view_args(const ViewArgs& look) {
#ifdef CUBIST_HAVE_VULKAN
  render_options(look);
#else
  (void)look;
#endif
}

int run_render(const RenderArgs& args) {
#ifdef CUBIST_HAVE_VULKAN
  ViewArgs look = args.look;
  look.up_axis = up_axis(args.up, args.inputs.front());
  const vk::RenderOptions options = render_options(look);
  require_png_path(args.output, "the output of cubist render is a .png file");
  std::vector<MeshFile> meshes;
  for (const std::string& input : args.inputs) meshes.push_back(read_mesh(input));
  std::vector<Panel> panels;
  for (const MeshFile& m : meshes) panels.push_back({&m.V, &m.F});
  const std::string size = write_panels(args.output, panels, options, args.device, "cubist render");
  if (!args.quiet) std::printf("wrote %s (%s)\n", args.output.c_str(), size.c_str());
  return 0;
#else
  (void)args;
  throw InputError("this cubist was built without Vulkan (CUBIST_VULKAN=OFF), which render needs");
#endif
}

std::string render_before_after(const std::string& path, const Vertices& rest, const Vertices& result,
                                const Faces& F, const ViewArgs& look, int device) {
#ifdef CUBIST_HAVE_VULKAN
  const std::string size =
      write_panels(path, {{&rest, &F}, {&result, &F}}, render_options(look), device, "--render");
  return "wrote " + path + " (input and result side by side, " + size + ")";
#else
  (void)path, (void)rest, (void)result, (void)F, (void)look, (void)device;
  throw InputError("--render: this cubist was built without Vulkan (CUBIST_VULKAN=OFF)");
#endif
}

}  // namespace cubist::cli
