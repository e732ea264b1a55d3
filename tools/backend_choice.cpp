#include "backend_choice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "error.h"

#ifdef CUBIST_HAVE_VULKAN
#include "commands.h"
#include "mesh_io.h"
#include "png_writer.h"
#include "vulkan_backend.h"
#include "vulkan_render.h"
#include "vulkan_context.h"
#include "vulkan_error.h"
#endif

namespace cubist::cli {

BackendChoice choose_backend(const BackendRequest& request) {
  BackendChoice choice;
  if (request.backend == "cpu") return choice;
#ifdef CUBIST_HAVE_VULKAN
  try {
    auto context = std::make_shared<vk::Context>(vk::ContextOptions{request.device, request.validation});
    if (request.backend == "auto" && !context->info().real_gpu && request.device < 0) {
      choice.note = "no GPU (only " + context->info().name + ", a " + context->info().type +
                    " implementation); using the CPU";
      return choice;
    }
    choice.factory = vk::vulkan_backend(context);
    choice.name = "vulkan: " + context->info().name;
    choice.validation_errors = [context] { return context->validation_errors(); };
    choice.keep_alive = context;
    return choice;
  } catch (const vk::VulkanUnavailable& why) {
    if (request.backend == "vulkan") throw InputError(std::string("--backend vulkan: ") + why.what());
    choice.note = std::string("no Vulkan device (") + why.what() + "); using the CPU";
    return choice;
  }
#else
  if (request.backend == "vulkan")
    throw InputError("--backend vulkan: this cubist was built without Vulkan (CUBIST_VULKAN=OFF)");
  choice.note = "built without Vulkan; using the CPU";
  return choice;
#endif
}

int run_render(const RenderArgs& args) {
#ifdef CUBIST_HAVE_VULKAN
  vk::RenderOptions options;
  if (std::sscanf(args.size.c_str(), "%dx%d", &options.width, &options.height) != 2 ||
      options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw InputError("--size: expected WxH between 16x16 and 8192x8192, got '" + args.size + "'");
  if (args.view == "front") options.azimuth_deg = -90, options.elevation_deg = 0;
  else if (args.view == "side") options.azimuth_deg = 0, options.elevation_deg = 0;
  else if (args.view == "top") options.azimuth_deg = -90, options.elevation_deg = 90;
  else if (args.view == "iso") options.azimuth_deg = -45, options.elevation_deg = 35.264;
  else if (std::sscanf(args.view.c_str(), "%lf,%lf", &options.azimuth_deg, &options.elevation_deg) != 2 ||
           !std::isfinite(options.azimuth_deg) || !std::isfinite(options.elevation_deg))
    throw InputError("--view: expected front, side, top, iso or AZIMUTH,ELEVATION in degrees, got '" +
                     args.view + "'");
  if (format_from_extension(args.output + ".obj") != MeshFormat::obj || args.output.size() < 4 ||
      args.output.substr(args.output.size() - 4) != ".png")
    throw InputError(args.output + ": the output of cubist render is a .png file");
  const MeshFile mesh = read_mesh(args.input);
  try {
    const vk::Context context(vk::ContextOptions{args.device, false});
    const std::vector<uint8_t> rgba = vk::render(context, mesh.V, mesh.F, options);
    write_png(args.output, options.width, options.height, rgba);
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(std::string("cubist render needs a Vulkan device: ") + why.what());
  }
  std::printf("wrote %s (%dx%d)\n", args.output.c_str(), options.width, options.height);
  return 0;
#else
  (void)args;
  throw InputError("this cubist was built without Vulkan (CUBIST_VULKAN=OFF), which render needs");
#endif
}

void render_before_after(const std::string& path, const Vertices& rest, const Vertices& result,
                         const Faces& F, int device) {
#ifdef CUBIST_HAVE_VULKAN
  vk::RenderOptions options;
  options.width = 600;
  options.height = 600;
  options.azimuth_deg = -45;
  options.elevation_deg = 35.264;
  Vertices both(rest.rows() + result.rows(), 3);
  both << rest, result;
  try {
    const vk::Context context(vk::ContextOptions{device, false});
    const std::vector<uint8_t> left = vk::render(context, rest, F, options, &both);
    const std::vector<uint8_t> right = vk::render(context, result, F, options, &both);
    std::vector<uint8_t> pair(2 * left.size());
    const size_t row = 4 * static_cast<size_t>(options.width);
    for (int y = 0; y < options.height; ++y) {
      std::copy_n(left.begin() + y * row, row, pair.begin() + 2 * y * row);
      std::copy_n(right.begin() + y * row, row, pair.begin() + (2 * y + 1) * row);
    }
    write_png(path, 2 * options.width, options.height, pair);
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(std::string("--render needs a Vulkan device: ") + why.what());
  }
#else
  (void)path, (void)rest, (void)result, (void)F, (void)device;
  throw InputError("--render: this cubist was built without Vulkan (CUBIST_VULKAN=OFF)");
#endif
}

int run_devices() {
#ifdef CUBIST_HAVE_VULKAN
  std::vector<vk::DeviceInfo> devices;
  try {
    devices = vk::list_devices();
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(why.what());
  }
  if (devices.empty()) {
    std::puts("no Vulkan devices");
    return 0;
  }
  for (const vk::DeviceInfo& d : devices) {
    std::printf("%d: %s (%s)\n", d.index, d.name.c_str(), d.type.c_str());
    std::printf("   driver %s, Vulkan %s\n", d.driver.c_str(), d.api_version.c_str());
    std::printf("   max workgroup invocations %u, max storage buffer %llu MiB, device-local memory "
                "%llu MiB\n",
                d.max_workgroup_invocations, d.max_storage_buffer_range >> 20,
                d.device_local_bytes >> 20);
    std::printf("   %s\n", d.usable ? (d.real_gpu ? "usable; chosen by --backend auto"
                                                  : "usable with --backend vulkan (auto prefers "
                                                    "the CPU path over a CPU implementation)")
                                    : ("not usable: " + d.rejected_because).c_str());
  }
  return 0;
#else
  throw InputError("this cubist was built without Vulkan (CUBIST_VULKAN=OFF)");
#endif
}

}  // namespace cubist::cli
