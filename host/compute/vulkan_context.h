// A Vulkan instance and one logical device with a compute queue: what the GPU path needs.
#pragma once

#include <string>
#include <vector>

#include <volk.h>

#include "vulkan_handle.h"

namespace cubist::vk {

struct DeviceInfo {
  int index = -1;  // in the loader's enumeration: what --device takes
  std::string name, type, driver;
  std::string api_version;
  bool usable = false;
  std::string rejected_because;  // when not usable
  bool real_gpu = false;         // discrete or integrated (not a CPU implementation such as lavapipe)
  unsigned max_workgroup_invocations = 0;
  // The device's maxStorageBufferRange, or less where CUBIST_VK_MAX_STORAGE_RANGE (bytes) says
  // so: tests use it to run the chunked dispatch of large meshes on small ones.
  unsigned long long max_storage_buffer_range = 0;
  unsigned long long storage_offset_alignment = 256;
  unsigned long long device_local_bytes = 0;
  unsigned subgroup_size = 0;
};

struct ContextOptions {
  int device_index = -1;    // -1: the best usable device
  bool validation = false;  // enable VK_LAYER_KHRONOS_validation and count its errors
  std::vector<std::string> instance_extensions = {};  // a window's surface extensions
  std::vector<std::string> device_extensions = {};    // VK_KHR_swapchain for a window
};

// Owns the instance, device and a command pool, destroyed in reverse order of creation.
// Neither copied nor moved (buffers, kernels and backends keep a pointer to it; share it with a
// shared_ptr). Throws VulkanUnavailable when there is no loader, driver or suitable device.
class Context {
public:
  explicit Context(const ContextOptions& options = {});
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_.get(); }
  VkDevice device() const { return device_.get(); }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  VkCommandPool command_pool() const { return pool_.get(); }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceMemoryProperties& memory() const { return memory_; }
  // Messages of severity error the validation layer reported so far (0 without validation).
  int validation_errors() const { return validation_errors_; }

private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self);

  // Destroyed in reverse order of declaration: the pool, the device, the messenger, the instance.
  Instance instance_;
  DebugMessenger messenger_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  Device device_;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  CommandPool pool_;
  VkPhysicalDeviceMemoryProperties memory_{};
  DeviceInfo info_;
  int validation_errors_ = 0;
};

// Every Vulkan device with what it is and why it would not do; throws VulkanUnavailable when
// there is no loader or no driver at all.
std::vector<DeviceInfo> list_devices();

}  // namespace cubist::vk
