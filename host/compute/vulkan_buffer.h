// Storage buffers and one-off transfers.
#pragma once

#include <cstddef>

#include <volk.h>

#include "vulkan_context.h"
#include "vulkan_handle.h"

namespace cubist::vk {

enum class MemoryUse {
  device,    // read and written by shaders only: device-local where there is such memory
  upload,    // written by the host every iteration, read by a copy: host-visible, coherent
  readback,  // written by a copy, read by the host: host-visible, coherent, cached if possible
};

// A buffer with its own memory. Move-only; destroyed with its memory.
class Buffer {
public:
  Buffer() = default;
  // Storage and transfer use always; `extra_usage` adds, say, vertex or index buffer use.
  Buffer(const Context& context, VkDeviceSize size, MemoryUse use, VkBufferUsageFlags extra_usage = 0);
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  // Host pointer for upload and readback buffers (and device buffers in host-visible memory).
  void* mapped() const { return mapped_; }

private:
  DeviceMemory memory_;  // declared first: the buffer goes before its memory
  BufferHandle buffer_;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

// Copies bytes into or out of a buffer whatever its memory: directly when it is mapped, else
// through a temporary staging buffer and a copy on the queue (waited for). For set-up and tests,
// not for the per-iteration path.
void write_buffer(const Context& context, Buffer& buffer, const void* data, size_t bytes);
void read_buffer(const Context& context, const Buffer& buffer, void* data, size_t bytes);

// Records and runs one command buffer, waiting for it.
template <class Record>
void run_once(const Context& context, Record record);

// A primary command buffer from the context's pool.
CommandBuffer allocate_command_buffer(const Context& context);

}  // namespace cubist::vk

#include "vulkan_buffer_inl.h"
