#include "backend_choice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <new>

#include "cubist/error.h"

#ifdef CUBIST_HAVE_VULKAN
#include "commands.h"
#include "vulkan_backend.h"
#include "vulkan_context.h"
#include "vulkan_error.h"
#endif

namespace cubist::cli {

namespace {

// Whether the kernel shows a device a GPU driver could use: a DRM render node (Mesa's and AMD's
// drivers, Intel's, NVIDIA's open module), NVIDIA's own device files, or WSL's paravirtualised GPU.
// Without one, every Vulkan device is a CPU implementation, which `auto` would not take anyway.
bool gpu_device_node_present() {
#ifdef __linux__
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/dri", error))
    if (entry.path().filename().string().rfind("renderD", 0) == 0) return true;
  return std::filesystem::exists("/dev/nvidiactl", error) || std::filesystem::exists("/dev/dxg", error);
#else
  return true;  // no cheap test elsewhere: ask Vulkan
#endif
}

constexpr Choice<Backend> kBackends[] = {{"auto", Backend::automatic}, {"cpu", Backend::cpu}, {"vulkan", Backend::vulkan}};

}  // namespace

std::span<const Choice<Backend>> backend_choices() { return kBackends; }

BackendChoice choose_backend(const BackendRequest& request, long long vertices) {
  BackendChoice choice;
  if (request.backend == Backend::cpu) return choice;
#ifdef CUBIST_HAVE_VULKAN
  if (request.backend == Backend::automatic && request.device < 0) {
    if (vertices < kAutoGpuMinVertices) return choice;  // as --help says: no note, nothing odd
    if (!gpu_device_node_present()) {
      choice.note = "no GPU device (no /dev/dri/renderD*, /dev/nvidiactl or /dev/dxg); using the CPU";
      return choice;
    }
  }
  try {
    auto context = std::make_shared<vk::Context>(vk::ContextOptions{request.device, request.validation});
    if (request.backend == Backend::automatic && !context->info().real_gpu && request.device < 0) {
      choice.note = "no GPU (only " + context->info().name + ", a " + context->info().type +
                    " implementation); using the CPU";
      return choice;
    }
    choice.factory = vk::vulkan_backend(context);
    choice.name = "vulkan: " + context->info().name;
    choice.validation_errors = [context] { return context->validation_errors(); };
    choice.keep_alive = context;
    return choice;
  } catch (const vk::NoSuchDevice& why) {
    throw UsageError(std::string("--device: ") + why.what());
  } catch (const vk::VulkanUnavailable& why) {
    if (request.backend == Backend::vulkan) throw InputError(std::string("--backend vulkan: ") + why.what());
    choice.note = std::string("no Vulkan device (") + why.what() + "); using the CPU";
    return choice;
  } catch (const std::bad_alloc&) {
    if (request.backend == Backend::vulkan) throw InputError("--backend vulkan: out of memory while starting Vulkan");
    choice.note = "out of memory while starting Vulkan; using the CPU";
    return choice;
  } catch (const std::exception& why) {  // a driver that fails to start (VK_ERROR_OUT_OF_HOST_MEMORY, ...)
    if (request.backend == Backend::vulkan) throw;
    choice.note = std::string("Vulkan did not start (") + why.what() + "); using the CPU";
    return choice;
  }
#else
  if (request.backend == Backend::vulkan)
    throw InputError("--backend vulkan: this cubist was built without Vulkan (CUBIST_VULKAN=OFF)");
  choice.note = "built without Vulkan; using the CPU";
  return choice;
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
    std::printf(
        "   max workgroup invocations %u, max storage buffer %llu MiB, device-local memory "
        "%llu MiB\n",
        d.max_workgroup_invocations, d.max_storage_buffer_range >> 20, d.device_local_bytes >> 20);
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
