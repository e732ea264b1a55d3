// Vulkan failures as exceptions that carry the VkResult and where it happened, so the command
// line can report them and fall back to the CPU instead of aborting.
#pragma once

#include <source_location>
#include <stdexcept>
#include <string>

#include <volk.h>

namespace cubist::vk {

// No usable Vulkan: no loader, no driver, no suitable device. `what()` says what is missing.
class VulkanUnavailable : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A device index past the devices there are: the caller's mistake rather than the machine's.
class NoSuchDevice : public VulkanUnavailable {
public:
  using VulkanUnavailable::VulkanUnavailable;
};

class VulkanError : public std::runtime_error {
public:
  VulkanError(VkResult result, const char* call,
              std::source_location where = std::source_location::current());
  VkResult result() const { return result_; }

private:
  VkResult result_;
};

const char* result_name(VkResult result);

}  // namespace cubist::vk

// Throws VulkanError naming the call, its VkResult, file and line unless it returned VK_SUCCESS.
#define VK_CHECK(call)                                                                          \
  do {                                                                                          \
    const VkResult vk_check_result = (call);                                                    \
    if (vk_check_result != VK_SUCCESS) throw ::cubist::vk::VulkanError(vk_check_result, #call); \
  } while (false)
