// The Vulkan device the GPU suites run on (Mesa's lavapipe in CI): a missing one skips a test
// with a message, and fails it under CI, so that the GPU tests cannot silently not run.
#pragma once

#include <memory>

#include <doctest/doctest.h>

#include "skip.h"

#include "test_files.h"
#include "vulkan_context.h"
#include "vulkan_error.h"

namespace cubist::testing {

inline std::shared_ptr<vk::Context> device(bool validation = false) {
  try {
    return std::make_shared<vk::Context>(vk::ContextOptions{-1, validation});
  } catch (const vk::VulkanUnavailable& why) {
    if (in_ci()) FAIL("CI needs a Vulkan device (mesa-vulkan-drivers): " << why.what());
    CUBIST_SKIP("no Vulkan device: " << why.what());
    return nullptr;
  }
}

}  // namespace cubist::testing
