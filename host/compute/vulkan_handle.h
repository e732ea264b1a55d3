// Vulkan objects owned the one way: a move-only handle that destroys what it holds, so that a
// throw part way through a set-up frees whatever was created before it.
#pragma once

#include <utility>

#include <volk.h>

namespace cubist::vk {

// An object made from `Owner` (a VkDevice or a VkInstance) and destroyed by `*Destroy` (the
// address of volk's function pointer, say &vkDestroyFence: the pointer itself is loaded at run
// time).
template <class Owner, class Handle, auto* Destroy>
class ChildHandle {
public:
  using handle_type = Handle;
  ChildHandle() = default;
  ChildHandle(Owner owner, Handle handle) : owner_(owner), handle_(handle) {}
  ChildHandle(ChildHandle&& other) noexcept
      : owner_(other.owner_), handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  ChildHandle& operator=(ChildHandle&& other) noexcept {
    if (this != &other) {
      reset();
      owner_ = other.owner_;
      handle_ = std::exchange(other.handle_, VK_NULL_HANDLE);
    }
    return *this;
  }
  ChildHandle(const ChildHandle&) = delete;
  ChildHandle& operator=(const ChildHandle&) = delete;
  ~ChildHandle() { reset(); }

  void reset() {
    if (handle_ != VK_NULL_HANDLE) (*Destroy)(owner_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  Handle get() const { return handle_; }
  const Handle* address() const { return &handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }

private:
  Owner owner_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
};

template <class Handle, auto* Destroy>
using DeviceHandle = ChildHandle<VkDevice, Handle, Destroy>;
template <class Handle, auto* Destroy>
using InstanceHandle = ChildHandle<VkInstance, Handle, Destroy>;

// The instance and the device, which nothing owns: destroyed by `*Destroy(handle, nullptr)`.
template <class Handle, auto* Destroy>
class RootHandle {
public:
  RootHandle() = default;
  explicit RootHandle(Handle handle) : handle_(handle) {}
  RootHandle(RootHandle&& other) noexcept : handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  RootHandle& operator=(RootHandle&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, VK_NULL_HANDLE);
    }
    return *this;
  }
  RootHandle(const RootHandle&) = delete;
  RootHandle& operator=(const RootHandle&) = delete;
  ~RootHandle() { reset(); }

  void reset() {
    if (handle_ != VK_NULL_HANDLE) (*Destroy)(handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  Handle get() const { return handle_; }

private:
  Handle handle_ = VK_NULL_HANDLE;
};

using Instance = RootHandle<VkInstance, &vkDestroyInstance>;
using Device = RootHandle<VkDevice, &vkDestroyDevice>;
using DebugMessenger = InstanceHandle<VkDebugUtilsMessengerEXT, &vkDestroyDebugUtilsMessengerEXT>;
using Surface = InstanceHandle<VkSurfaceKHR, &vkDestroySurfaceKHR>;
using CommandPool = DeviceHandle<VkCommandPool, &vkDestroyCommandPool>;
using Swapchain = DeviceHandle<VkSwapchainKHR, &vkDestroySwapchainKHR>;
using Fence = DeviceHandle<VkFence, &vkDestroyFence>;
using QueryPool = DeviceHandle<VkQueryPool, &vkDestroyQueryPool>;
using DescriptorSetLayout = DeviceHandle<VkDescriptorSetLayout, &vkDestroyDescriptorSetLayout>;
using DescriptorPool = DeviceHandle<VkDescriptorPool, &vkDestroyDescriptorPool>;  // frees its sets
using ShaderModule = DeviceHandle<VkShaderModule, &vkDestroyShaderModule>;
using PipelineLayout = DeviceHandle<VkPipelineLayout, &vkDestroyPipelineLayout>;
using Pipeline = DeviceHandle<VkPipeline, &vkDestroyPipeline>;
using RenderPass = DeviceHandle<VkRenderPass, &vkDestroyRenderPass>;
using BufferHandle = DeviceHandle<VkBuffer, &vkDestroyBuffer>;
using DeviceMemory = DeviceHandle<VkDeviceMemory, &vkFreeMemory>;  // unmapped as it is freed
using Image = DeviceHandle<VkImage, &vkDestroyImage>;
using ImageView = DeviceHandle<VkImageView, &vkDestroyImageView>;
using Framebuffer = DeviceHandle<VkFramebuffer, &vkDestroyFramebuffer>;
using Semaphore = DeviceHandle<VkSemaphore, &vkDestroySemaphore>;

// `create(&handle)` runs one vkCreate* call (through VK_CHECK); what it made is owned from then on.
template <class Owned, class Owner, class Create>
Owned make_owned(Owner owner, Create create) {
  typename Owned::handle_type handle = VK_NULL_HANDLE;
  create(&handle);
  return Owned(owner, handle);
}

// A primary command buffer, given back to its pool.
class CommandBuffer {
public:
  CommandBuffer() = default;
  CommandBuffer(VkDevice device, VkCommandPool pool, VkCommandBuffer buffer)
      : device_(device), pool_(pool), buffer_(buffer) {}
  CommandBuffer(CommandBuffer&& other) noexcept
      : device_(other.device_), pool_(other.pool_), buffer_(std::exchange(other.buffer_, VK_NULL_HANDLE)) {}
  CommandBuffer& operator=(CommandBuffer&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      pool_ = other.pool_;
      buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
    }
    return *this;
  }
  CommandBuffer(const CommandBuffer&) = delete;
  CommandBuffer& operator=(const CommandBuffer&) = delete;
  ~CommandBuffer() { reset(); }

  void reset() {
    if (buffer_ != VK_NULL_HANDLE) vkFreeCommandBuffers(device_, pool_, 1, &buffer_);
    buffer_ = VK_NULL_HANDLE;
  }
  VkCommandBuffer get() const { return buffer_; }
  const VkCommandBuffer* address() const { return &buffer_; }

private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer buffer_ = VK_NULL_HANDLE;
};

}  // namespace cubist::vk
