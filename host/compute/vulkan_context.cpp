#include "vulkan_context.h"

#include <algorithm>
#include <cstdlib>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "layout.h"
#include "vulkan_error.h"

namespace cubist::vk {

namespace {

void load_loader() {
  static const VkResult loaded = volkInitialize();
  if (loaded != VK_SUCCESS)
    throw VulkanUnavailable(
        "no Vulkan loader (libvulkan.so.1); install libvulkan1 and a driver, "
        "for example mesa-vulkan-drivers");
}

bool has_layer(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

Instance create_instance(bool validation, const std::vector<std::string>& required) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "cubist";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  const char* layer = "VK_LAYER_KHRONOS_validation";
  std::vector<const char*> extensions;
  for (const std::string& e : required) extensions.push_back(e.c_str());
  if (validation) {
    if (!has_layer(layer))
      throw VulkanUnavailable(
          "validation requested but VK_LAYER_KHRONOS_validation is not "
          "installed (Debian: vulkan-validationlayers)");
    info.enabledLayerCount = 1;
    info.ppEnabledLayerNames = &layer;
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult result = vkCreateInstance(&info, nullptr, &instance);
  if (result == VK_ERROR_EXTENSION_NOT_PRESENT)
    throw VulkanUnavailable("the Vulkan loader lacks an instance extension a window needs");
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER || result == VK_ERROR_INITIALIZATION_FAILED)
    throw VulkanUnavailable(std::string("no Vulkan driver (vkCreateInstance: ") + result_name(result) +
                            "); install mesa-vulkan-drivers or a GPU driver");
  VK_CHECK(result);
  volkLoadInstance(instance);
  return Instance(instance);
}

const char* type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "CPU";
    default:
      return "other";
  }
}

// Higher is better: discrete, integrated, virtual, then a CPU implementation.
int preference(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 1;
    default:
      return 0;
  }
}

// A family that computes, drawing too where one can (the renderer and the preview share it).
int compute_queue_family(VkPhysicalDevice device) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  const VkQueueFlags both = VK_QUEUE_COMPUTE_BIT | VK_QUEUE_GRAPHICS_BIT;
  for (uint32_t f = 0; f < count; ++f)
    if ((families[f].queueFlags & both) == both) return static_cast<int>(f);
  for (uint32_t f = 0; f < count; ++f)
    if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) return static_cast<int>(f);
  return -1;
}

bool has_device_extension(VkPhysicalDevice device, const std::string& name) {
  uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data());
  return std::any_of(extensions.begin(), extensions.end(),
                     [&](const VkExtensionProperties& e) { return name == e.extensionName; });
}

DeviceInfo describe(VkPhysicalDevice device, int index) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(device, &p);
  VkPhysicalDeviceMemoryProperties memory;
  vkGetPhysicalDeviceMemoryProperties(device, &memory);
  DeviceInfo info;
  info.index = index;
  info.name = p.deviceName;
  info.type = type_name(p.deviceType);
  info.real_gpu = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
                  p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU;
  info.api_version = std::to_string(VK_API_VERSION_MAJOR(p.apiVersion)) + "." +
                     std::to_string(VK_API_VERSION_MINOR(p.apiVersion)) + "." +
                     std::to_string(VK_API_VERSION_PATCH(p.apiVersion));
  info.driver = std::to_string(p.driverVersion);
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  if (p.apiVersion >= VK_API_VERSION_1_2 && vkGetPhysicalDeviceProperties2) {
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &driver;
    vkGetPhysicalDeviceProperties2(device, &p2);
    info.driver = std::string(driver.driverName) + " " + driver.driverInfo;
  }
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  if (p.apiVersion >= VK_API_VERSION_1_1) {
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &subgroup;
    vkGetPhysicalDeviceProperties2(device, &p2);
  }
  info.subgroup_size = subgroup.subgroupSize;
  const bool subgroup_sums = (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) &&
                             (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);
  info.max_workgroup_invocations = p.limits.maxComputeWorkGroupInvocations;
  info.max_storage_buffer_range = p.limits.maxStorageBufferRange;
  if (const char* limit = std::getenv("CUBIST_VK_MAX_STORAGE_RANGE"))
    info.max_storage_buffer_range =
        std::min<unsigned long long>(info.max_storage_buffer_range, std::strtoull(limit, nullptr, 10));
  info.storage_offset_alignment = p.limits.minStorageBufferOffsetAlignment;
  for (uint32_t h = 0; h < memory.memoryHeapCount; ++h)
    if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_local_bytes += memory.memoryHeaps[h].size;
  if (p.apiVersion < VK_API_VERSION_1_1)
    info.rejected_because = "Vulkan " + info.api_version + " < 1.1";
  else if (compute_queue_family(device) < 0)
    info.rejected_because = "no compute queue";
  else if (p.limits.maxComputeWorkGroupSize[0] < 64 || p.limits.maxComputeWorkGroupInvocations < 64)
    info.rejected_because = "workgroups of 64 invocations not supported";
  else if (p.limits.maxPerStageDescriptorStorageBuffers < gpu::kBindingCount)
    info.rejected_because =
        "fewer than " + std::to_string(gpu::kBindingCount) + " storage buffers per shader stage";
  else if (!subgroup_sums || subgroup.subgroupSize == 0)
    info.rejected_because = "no subgroup arithmetic in compute shaders";
  info.usable = info.rejected_because.empty();
  return info;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  return devices;
}

std::string rejection_summary(const std::vector<DeviceInfo>& infos) {
  if (infos.empty()) return "the Vulkan loader found no device";
  std::string text;
  for (const DeviceInfo& d : infos)
    text += (text.empty() ? "" : "; ") + ("device " + std::to_string(d.index) + " (" + d.name +
                                          "): " + (d.usable ? "usable" : d.rejected_because));
  return text;
}

// The device `requested` (-1: the preferred kind among the usable ones), or why there is none.
int choose_device(const std::vector<VkPhysicalDevice>& devices, const std::vector<DeviceInfo>& infos,
                  int requested) {
  if (requested >= 0) {
    if (requested >= static_cast<int>(infos.size()))
      throw NoSuchDevice("device " + std::to_string(requested) + ": there are " +
                         std::to_string(infos.size()) + " Vulkan devices (cubist devices lists them)");
    if (!infos[requested].usable)
      throw VulkanUnavailable("device " + std::to_string(requested) + " (" + infos[requested].name +
                              ") cannot be used: " + infos[requested].rejected_because);
    return requested;
  }
  int chosen = -1, best = 0;
  for (const DeviceInfo& d : infos) {
    if (!d.usable) continue;
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[d.index], &p);
    if (preference(p.deviceType) + 1 > best) {
      best = preference(p.deviceType) + 1;
      chosen = d.index;
    }
  }
  if (chosen < 0) throw VulkanUnavailable("no usable Vulkan device: " + rejection_summary(infos));
  return chosen;
}

// One compute queue of `family` and the extensions asked for, each checked first.
Device create_device(VkPhysicalDevice physical, const DeviceInfo& info, uint32_t family,
                     const std::vector<std::string>& wanted) {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = family;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  std::vector<const char*> extensions;
  for (const std::string& e : wanted) {
    if (!has_device_extension(physical, e))
      throw VulkanUnavailable("device " + std::to_string(info.index) + " (" + info.name + ") lacks " + e);
    extensions.push_back(e.c_str());
  }
  VkDeviceCreateInfo create{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  create.queueCreateInfoCount = 1;
  create.pQueueCreateInfos = &queue;
  create.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  create.ppEnabledExtensionNames = extensions.data();
  VkDevice device = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDevice(physical, &create, nullptr, &device));
  volkLoadDevice(device);
  return Device(device);
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  load_loader();
  const Instance instance = create_instance(false, {});
  const auto devices = physical_devices(instance.get());
  std::vector<DeviceInfo> infos;
  for (size_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], static_cast<int>(i)));
  return infos;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self) {
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    ++static_cast<Context*>(self)->validation_errors_;
    std::fprintf(stderr, "cubist: Vulkan validation error: %s\n", data->pMessage);
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    std::fprintf(stderr, "cubist: Vulkan validation warning: %s\n", data->pMessage);
  }
  return VK_FALSE;
}

// Each handle is owned as soon as it is made, so a throw part way frees what came before.
Context::Context(const ContextOptions& options) {
  load_loader();
  instance_ = create_instance(options.validation, options.instance_extensions);
  if (options.validation) {
    VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
    info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    info.pfnUserCallback = on_message;
    info.pUserData = this;
    messenger_ = make_owned<DebugMessenger>(instance_.get(), [&](VkDebugUtilsMessengerEXT* messenger) {
      VK_CHECK(vkCreateDebugUtilsMessengerEXT(instance_.get(), &info, nullptr, messenger));
    });
  }
  const auto devices = physical_devices(instance_.get());
  std::vector<DeviceInfo> infos;
  for (size_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], static_cast<int>(i)));
  const int chosen = choose_device(devices, infos, options.device_index);
  physical_ = devices[chosen];
  info_ = infos[chosen];
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  queue_family_ = static_cast<uint32_t>(compute_queue_family(physical_));
  device_ = create_device(physical_, info_, queue_family_, options.device_extensions);
  vkGetDeviceQueue(device(), queue_family_, 0, &queue_);
  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = queue_family_;
  pool_ = make_owned<CommandPool>(
      device(), [&](VkCommandPool* made) { VK_CHECK(vkCreateCommandPool(device(), &pool, nullptr, made)); });
}

}  // namespace cubist::vk
