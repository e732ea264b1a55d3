// Where the per-vertex half of each iteration runs. The CPU runs it unless a caller passes a
// factory; the Vulkan one (host/compute/vulkan_backend.h, the cubist_vulkan library) is the other.
#pragma once

#include <functional>
#include <memory>

namespace cubist {

class StepBackend;  // src/solver/step_backend.h, internal: what a backend implements
struct StepInput;   // the rest mesh's precomputed data a backend works from

// Makes the backend of a mesh's per-vertex step. An empty factory means the CPU's.
using BackendFactory = std::function<std::unique_ptr<StepBackend>(const StepInput&)>;

}  // namespace cubist
