// --backend auto|cpu|vulkan: which StepBackend a command's Stylizer gets.
#pragma once

#include <memory>
#include <string>

#include "cubist/mesh.h"
#include "cubist/stylizer.h"

namespace cubist::cli {

struct BackendRequest {
  std::string backend = "auto";  // auto | cpu | vulkan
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

// `vulkan` without a usable device throws InputError naming what is missing; `auto` takes a
// real GPU when there is one and the CPU otherwise (lavapipe emulates a GPU on the same cores,
// so it serves tests, not speed).
BackendChoice choose_backend(const BackendRequest& request);

// `cubist devices`: the Vulkan devices with type, driver and limits.
int run_devices();

}  // namespace cubist::cli
