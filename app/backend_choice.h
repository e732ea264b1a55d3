// --backend auto|cpu|vulkan: which StepBackend a command's Stylizer gets.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "cubist/mesh.h"
#include "cubist/options.h"
#include "cubist/stylizer.h"

namespace cubist::cli {

enum class Backend { automatic, cpu, vulkan };
// Their names, as --backend spells them.
std::span<const Choice<Backend>> backend_choices();  // auto, cpu, vulkan

struct BackendRequest {
  Backend backend = Backend::automatic;
  int device = -1;               // Vulkan device index, -1: the best one
  bool validation = false;       // Vulkan validation layer on, errors counted
};

struct BackendChoice {
  BackendFactory factory;  // empty: the CPU
  std::string name = "cpu";
  std::string note;  // one line for the user when auto fell back to the CPU
  // Vulkan validation errors so far (0 without validation or on the CPU).
  std::function<int()> validation_errors = [] { return 0; };
  std::shared_ptr<void> keep_alive;  // the Vulkan context, while a Stylizer may use it
};

// The smallest mesh `auto` looks for a GPU for. Below it the local step takes a few
// milliseconds an iteration on the CPU: less than starting Vulkan costs (loading the drivers and
// their compiler, creating the device and the pipelines; `cubist devices`, which does the first
// part, takes 0.20-0.25 s on the 2-core machine) plus the transfers. The float path has not been
// timed on a real GPU yet; until it has, this stays on the side of the CPU.
inline constexpr int kAutoGpuMinVertices = 100000;

// `vulkan` without a usable device throws InputError naming what is missing; `auto` takes a
// real GPU when there is one and the mesh has `vertices` >= kAutoGpuMinVertices, the CPU
// otherwise (lavapipe emulates a GPU on the same cores, so it serves tests, not speed). `auto`
// starts no Vulkan at all unless the mesh is that large and the kernel shows a GPU device node,
// so small runs pay nothing for the probe.
BackendChoice choose_backend(const BackendRequest& request, long long vertices);

// `cubist devices`: the Vulkan devices with type, driver and limits.
int run_devices();

}  // namespace cubist::cli
