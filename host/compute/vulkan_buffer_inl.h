// run_once, which takes any recording callable.
#pragma once

#include "vulkan_error.h"
#include "vulkan_handle.h"

namespace cubist::vk {

template <class Record>
void run_once(const Context& context, Record record) {
  const CommandBuffer commands = allocate_command_buffer(context);
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(commands.get(), &begin));
  // Earlier submissions' writes (shaders, copies) are visible to what this one records.
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  vkCmdPipelineBarrier(commands.get(), VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                       0, 1, &barrier, 0, nullptr, 0, nullptr);
  record(commands.get());
  VK_CHECK(vkEndCommandBuffer(commands.get()));
  VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence created = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFence(context.device(), &fence_info, nullptr, &created));
  const Fence fence(context.device(), created);
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = commands.address();
  VK_CHECK(vkQueueSubmit(context.queue(), 1, &submit, fence.get()));
  VK_CHECK(vkWaitForFences(context.device(), 1, fence.address(), VK_TRUE, UINT64_MAX));
}

}  // namespace cubist::vk
