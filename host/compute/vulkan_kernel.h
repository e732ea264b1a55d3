// A compute pipeline over one descriptor set of storage buffers and a push-constant block.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <volk.h>

#include "vulkan_buffer.h"
#include "vulkan_context.h"
#include "vulkan_handle.h"

namespace cubist::vk {

// A shader module from embedded SPIR-V.
ShaderModule create_shader_module(VkDevice device, std::span<const uint32_t> spirv);

// A descriptor set layout with `binding_count` storage buffers (bindings 0 .. count-1) and a
// set allocated from its own pool: the buffers several kernels share.
class BufferSet {
public:
  BufferSet(const Context& context, uint32_t binding_count);

  // The whole buffer, or `range` bytes of it from `offset` (a multiple of the device's
  // minStorageBufferOffsetAlignment).
  void bind(uint32_t binding, const Buffer& buffer, VkDeviceSize offset = 0,
            VkDeviceSize range = VK_WHOLE_SIZE);
  VkDescriptorSetLayout layout() const { return layout_.get(); }
  VkDescriptorSet set() const { return set_; }

private:
  VkDevice device_;
  DescriptorSetLayout layout_;
  DescriptorPool pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;  // freed with the pool
};

class Kernel {
public:
  Kernel(const Context& context, std::span<const uint32_t> spirv, const BufferSet& buffers,
         uint32_t push_constant_bytes);

  // Binds the pipeline and the set, pushes the constants, dispatches `groups` workgroups.
  void record(VkCommandBuffer commands, const BufferSet& buffers, const void* push, uint32_t groups) const;

private:
  VkDevice device_;
  uint32_t push_bytes_;
  ShaderModule module_;
  PipelineLayout layout_;
  Pipeline pipeline_;
};

}  // namespace cubist::vk
