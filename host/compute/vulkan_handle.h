// Vulkan objects owned the one way: a move-only handle that destroys what it holds, so that a
// throw part way through a set-up frees whatever was created before it.
#pragma once

#include <utility>

#include <volk.h>

namespace cubist::vk {

// A device-level object destroyed by `*Destroy` (the address of volk's function pointer, say
// &vkDestroyFence: the pointer itself is loaded at run time).
template <class Handle, auto* Destroy>
class DeviceHandle {
public:
  using handle_type = Handle;
  DeviceHandle() = default;
  DeviceHandle(VkDevice device, Handle handle) : device_(device), handle_(handle) {}
  DeviceHandle(DeviceHandle&& other) noexcept
      : device_(other.device_), handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  DeviceHandle& operator=(DeviceHandle&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      handle_ = std::exchange(other.handle_, VK_NULL_HANDLE);
    }
    return *this;
  }
  DeviceHandle(const DeviceHandle&) = delete;
  DeviceHandle& operator=(const DeviceHandle&) = delete;
  ~DeviceHandle() { reset(); }

  void reset() {
    if (handle_ != VK_NULL_HANDLE) (*Destroy)(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  Handle get() const { return handle_; }
  const Handle* address() const { return &handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }

private:
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
};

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
template <class Owned, class Create>
Owned make_owned(VkDevice device, Create create) {
  typename Owned::handle_type handle = VK_NULL_HANDLE;
  create(&handle);
  return Owned(device, handle);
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
