#include "vulkan_buffer.h"

#include <cstring>
#include <utility>

#include "vulkan_error.h"

namespace cubist::vk {

namespace {
int find_memory_type(const VkPhysicalDeviceMemoryProperties& memory, uint32_t allowed,
                     VkMemoryPropertyFlags wanted) {
  for (uint32_t t = 0; t < memory.memoryTypeCount; ++t)
    if ((allowed & (1u << t)) && (memory.memoryTypes[t].propertyFlags & wanted) == wanted)
      return static_cast<int>(t);
  return -1;
}
}  // namespace

Buffer::Buffer(const Context& context, VkDeviceSize size, MemoryUse use, VkBufferUsageFlags extra_usage)
    : size_(size) {
  const VkDevice device = context.device();
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size > 0 ? size : 16;  // a zero-sized buffer is invalid; keep bindings valid
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
               VK_BUFFER_USAGE_TRANSFER_DST_BIT | extra_usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  buffer_ = make_owned<BufferHandle>(
      device, [&](VkBuffer* created) { VK_CHECK(vkCreateBuffer(device, &info, nullptr, created)); });
  VkMemoryRequirements needs;
  vkGetBufferMemoryRequirements(device, buffer_.get(), &needs);
  const VkMemoryPropertyFlags visible =
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  int type = -1;
  switch (use) {
    case MemoryUse::device:
      type = find_memory_type(context.memory(), needs.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
      break;
    case MemoryUse::upload:
      type = find_memory_type(context.memory(), needs.memoryTypeBits, visible);
      break;
    case MemoryUse::readback:
      type = find_memory_type(context.memory(), needs.memoryTypeBits,
                              visible | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
      if (type < 0) type = find_memory_type(context.memory(), needs.memoryTypeBits, visible);
      break;
  }
  if (type < 0) type = find_memory_type(context.memory(), needs.memoryTypeBits, 0);
  if (type < 0) throw VulkanError(VK_ERROR_FEATURE_NOT_PRESENT, "find_memory_type");
  VkMemoryAllocateInfo allocate{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  allocate.allocationSize = needs.size;
  allocate.memoryTypeIndex = static_cast<uint32_t>(type);
  memory_ = make_owned<DeviceMemory>(device, [&](VkDeviceMemory* created) {
    VK_CHECK(vkAllocateMemory(device, &allocate, nullptr, created));
  });
  VK_CHECK(vkBindBufferMemory(device, buffer_.get(), memory_.get(), 0));
  const VkMemoryPropertyFlags flags = context.memory().memoryTypes[type].propertyFlags;
  if ((flags & visible) == visible)
    VK_CHECK(vkMapMemory(device, memory_.get(), 0, VK_WHOLE_SIZE, 0, &mapped_));
}

Buffer::Buffer(Buffer&& other) noexcept
    : memory_(std::move(other.memory_)),
      buffer_(std::move(other.buffer_)),
      size_(std::exchange(other.size_, 0)),
      mapped_(std::exchange(other.mapped_, nullptr)) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    buffer_ = BufferHandle();  // the old buffer before the old memory
    memory_ = std::move(other.memory_);
    buffer_ = std::move(other.buffer_);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void write_buffer(const Context& context, Buffer& buffer, const void* data, size_t bytes) {
  if (bytes == 0) return;
  if (buffer.mapped()) {
    std::memcpy(buffer.mapped(), data, bytes);
    return;
  }
  Buffer staging(context, bytes, MemoryUse::upload);
  std::memcpy(staging.mapped(), data, bytes);
  run_once(context, [&](VkCommandBuffer commands) {
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(commands, staging.handle(), buffer.handle(), 1, &region);
  });
}

void read_buffer(const Context& context, const Buffer& buffer, void* data, size_t bytes) {
  if (bytes == 0) return;
  if (buffer.mapped()) {
    std::memcpy(data, buffer.mapped(), bytes);
    return;
  }
  Buffer staging(context, bytes, MemoryUse::readback);
  run_once(context, [&](VkCommandBuffer commands) {
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(commands, buffer.handle(), staging.handle(), 1, &region);
    // The copy's writes become visible to the host read below.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier,
                         0, nullptr, 0, nullptr);
  });
  std::memcpy(data, staging.mapped(), bytes);
}

CommandBuffer allocate_command_buffer(const Context& context) {
  VkCommandBufferAllocateInfo allocate{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  allocate.commandPool = context.command_pool();
  allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocate.commandBufferCount = 1;
  VkCommandBuffer allocated = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateCommandBuffers(context.device(), &allocate, &allocated));
  return CommandBuffer(context.device(), context.command_pool(), allocated);
}

}  // namespace cubist::vk
