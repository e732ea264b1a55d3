#include "vulkan_kernel.h"

#include "vulkan_error.h"

namespace cubist::vk {

ShaderModule create_shader_module(VkDevice device, std::span<const uint32_t> spirv) {
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = spirv.size_bytes();
  info.pCode = spirv.data();
  return make_owned<ShaderModule>(device, [&](VkShaderModule* module) {
    VK_CHECK(vkCreateShaderModule(device, &info, nullptr, module));
  });
}

BufferSet::BufferSet(const Context& context, uint32_t binding_count) : device_(context.device()) {
  std::vector<VkDescriptorSetLayoutBinding> bindings(binding_count);
  for (uint32_t b = 0; b < binding_count; ++b)
    bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  info.bindingCount = binding_count;
  info.pBindings = bindings.data();
  layout_ = make_owned<DescriptorSetLayout>(device_, [&](VkDescriptorSetLayout* layout) {
    VK_CHECK(vkCreateDescriptorSetLayout(device_, &info, nullptr, layout));
  });
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, binding_count};
  VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool.maxSets = 1;
  pool.poolSizeCount = 1;
  pool.pPoolSizes = &size;
  pool_ = make_owned<DescriptorPool>(device_, [&](VkDescriptorPool* created) {
    VK_CHECK(vkCreateDescriptorPool(device_, &pool, nullptr, created));
  });
  VkDescriptorSetAllocateInfo allocate{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  allocate.descriptorPool = pool_.get();
  allocate.descriptorSetCount = 1;
  allocate.pSetLayouts = layout_.address();
  VK_CHECK(vkAllocateDescriptorSets(device_, &allocate, &set_));
}

void BufferSet::bind(uint32_t binding, const Buffer& buffer, VkDeviceSize offset, VkDeviceSize range) {
  const VkDescriptorBufferInfo info{buffer.handle(), offset, range};
  VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  write.dstSet = set_;
  write.dstBinding = binding;
  write.descriptorCount = 1;
  write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  write.pBufferInfo = &info;
  vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

Kernel::Kernel(const Context& context, std::span<const uint32_t> spirv, const BufferSet& buffers,
               uint32_t push_constant_bytes)
    : device_(context.device()), push_bytes_(push_constant_bytes) {
  module_ = create_shader_module(device_, spirv);
  const VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
  VkPipelineLayoutCreateInfo layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  const VkDescriptorSetLayout set_layout = buffers.layout();
  layout.setLayoutCount = 1;
  layout.pSetLayouts = &set_layout;
  layout.pushConstantRangeCount = push_constant_bytes > 0 ? 1 : 0;
  layout.pPushConstantRanges = &range;
  layout_ = make_owned<PipelineLayout>(device_, [&](VkPipelineLayout* created) {
    VK_CHECK(vkCreatePipelineLayout(device_, &layout, nullptr, created));
  });
  VkComputePipelineCreateInfo pipeline{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  pipeline.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  pipeline.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pipeline.stage.module = module_.get();
  pipeline.stage.pName = "main";
  pipeline.layout = layout_.get();
  pipeline_ = make_owned<Pipeline>(device_, [&](VkPipeline* created) {
    VK_CHECK(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &pipeline, nullptr, created));
  });
}

void Kernel::record(VkCommandBuffer commands, const BufferSet& buffers, const void* push,
                    uint32_t groups) const {
  vkCmdBindPipeline(commands, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
  const VkDescriptorSet set = buffers.set();
  vkCmdBindDescriptorSets(commands, VK_PIPELINE_BIND_POINT_COMPUTE, layout_.get(), 0, 1, &set, 0, nullptr);
  if (push_bytes_ > 0)
    vkCmdPushConstants(commands, layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
  vkCmdDispatch(commands, groups, 1, 1);
}

}  // namespace cubist::vk
