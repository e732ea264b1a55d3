#include "vulkan_render.h"

#include <cmath>
#include <cstring>
#include <span>

#include <Eigen/Geometry>

#include "render_frag.spv.h"
#include "render_vert.spv.h"
#include "vulkan_buffer.h"
#include "vulkan_error.h"
#include "vulkan_kernel.h"

namespace cubist::vk {

namespace {

constexpr VkFormat kColourFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct Push {
  float view_projection[16];  // column-major, as GLSL reads a mat4
  float light[4];
};

// The handles of one render, destroyed in reverse order of creation.
struct Resources {
  VkDevice device;
  VkImage colour = VK_NULL_HANDLE, depth = VK_NULL_HANDLE;
  VkDeviceMemory colour_memory = VK_NULL_HANDLE, depth_memory = VK_NULL_HANDLE;
  VkImageView colour_view = VK_NULL_HANDLE, depth_view = VK_NULL_HANDLE;
  VkRenderPass pass = VK_NULL_HANDLE;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  VkShaderModule vertex = VK_NULL_HANDLE, fragment = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  ~Resources() {
    if (pipeline) vkDestroyPipeline(device, pipeline, nullptr);
    if (layout) vkDestroyPipelineLayout(device, layout, nullptr);
    if (fragment) vkDestroyShaderModule(device, fragment, nullptr);
    if (vertex) vkDestroyShaderModule(device, vertex, nullptr);
    if (framebuffer) vkDestroyFramebuffer(device, framebuffer, nullptr);
    if (pass) vkDestroyRenderPass(device, pass, nullptr);
    if (depth_view) vkDestroyImageView(device, depth_view, nullptr);
    if (colour_view) vkDestroyImageView(device, colour_view, nullptr);
    if (depth) vkDestroyImage(device, depth, nullptr);
    if (colour) vkDestroyImage(device, colour, nullptr);
    if (depth_memory) vkFreeMemory(device, depth_memory, nullptr);
    if (colour_memory) vkFreeMemory(device, colour_memory, nullptr);
  }
};

void create_image(const Context& c, int width, int height, VkFormat format, VkImageUsageFlags usage,
                  VkImageAspectFlags aspect, VkImage& image, VkDeviceMemory& memory, VkImageView& view) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {static_cast<uint32_t>(width), static_cast<uint32_t>(height), 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VK_CHECK(vkCreateImage(c.device(), &info, nullptr, &image));
  VkMemoryRequirements needs;
  vkGetImageMemoryRequirements(c.device(), image, &needs);
  uint32_t type = 0;
  while (type < c.memory().memoryTypeCount && !(needs.memoryTypeBits & (1u << type))) ++type;
  for (uint32_t t = 0; t < c.memory().memoryTypeCount; ++t)
    if ((needs.memoryTypeBits & (1u << t)) &&
        (c.memory().memoryTypes[t].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)) {
      type = t;
      break;
    }
  VkMemoryAllocateInfo allocate{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  allocate.allocationSize = needs.size;
  allocate.memoryTypeIndex = type;
  VK_CHECK(vkAllocateMemory(c.device(), &allocate, nullptr, &memory));
  VK_CHECK(vkBindImageMemory(c.device(), image, memory, 0));
  VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view_info.image = image;
  view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view_info.format = format;
  view_info.subresourceRange = {aspect, 0, 1, 0, 1};
  VK_CHECK(vkCreateImageView(c.device(), &view_info, nullptr, &view));
}

// Orthographic, framed on the bounding sphere; Vulkan clip space (y down, depth 0..1).
Eigen::Matrix4f view_projection(const Vertices& V, const RenderOptions& o, Eigen::Vector3f& toward_camera) {
  const Eigen::Vector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const Eigen::Vector3d centre = (lo + hi) / 2;
  const double radius = std::max((hi - lo).norm() / 2, 1e-12);
  constexpr double degree = 3.14159265358979323846 / 180.0;
  const double az = o.azimuth_deg * degree, el = o.elevation_deg * degree;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3d up_hint = std::abs(dir.z()) > 0.99 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d right = up_hint.cross(dir).normalized();
  const Eigen::Vector3d up = dir.cross(right);
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = right.transpose();
  view.block<1, 3>(1, 0) = up.transpose();
  view.block<1, 3>(2, 0) = dir.transpose();
  view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * centre;
  const double aspect = static_cast<double>(o.width) / o.height;
  const double half_h = 1.05 * radius * std::max(1.0, 1.0 / aspect), half_w = half_h * aspect;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = 1.0 / half_w;
  projection(1, 1) = -1.0 / half_h;            // Vulkan's y points down
  projection(2, 2) = -0.5 / radius;            // view z in [-r, r] -> depth in [0, 1], near first
  projection(2, 3) = 0.5;
  projection(3, 3) = 1.0;
  toward_camera = (dir + 0.5 * up + 0.3 * right).normalized().cast<float>();
  return (projection * view).cast<float>();
}

}  // namespace

std::vector<uint8_t> render(const Context& c, const Vertices& V, const Faces& F,
                            const RenderOptions& o, const Vertices* framing) {
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw VulkanUnavailable("render size must be between 16 and 8192 pixels a side");
  Resources r{c.device()};
  create_image(c, o.width, o.height, kColourFormat,
               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
               VK_IMAGE_ASPECT_COLOR_BIT, r.colour, r.colour_memory, r.colour_view);
  create_image(c, o.width, o.height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
               VK_IMAGE_ASPECT_DEPTH_BIT, r.depth, r.depth_memory, r.depth_view);

  VkAttachmentDescription attachments[2] = {};
  attachments[0].format = kColourFormat;
  attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
  attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  attachments[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  attachments[1] = attachments[0];
  attachments[1].format = kDepthFormat;
  attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  const VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &colour_ref;
  subpass.pDepthStencilAttachment = &depth_ref;
  // The colour writes are done before the copy out of the image reads them.
  VkSubpassDependency done{};
  done.srcSubpass = 0;
  done.dstSubpass = VK_SUBPASS_EXTERNAL;
  done.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  done.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  done.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  done.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  pass.attachmentCount = 2;
  pass.pAttachments = attachments;
  pass.subpassCount = 1;
  pass.pSubpasses = &subpass;
  pass.dependencyCount = 1;
  pass.pDependencies = &done;
  VK_CHECK(vkCreateRenderPass(c.device(), &pass, nullptr, &r.pass));
  const VkImageView views[2] = {r.colour_view, r.depth_view};
  VkFramebufferCreateInfo framebuffer{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  framebuffer.renderPass = r.pass;
  framebuffer.attachmentCount = 2;
  framebuffer.pAttachments = views;
  framebuffer.width = static_cast<uint32_t>(o.width);
  framebuffer.height = static_cast<uint32_t>(o.height);
  framebuffer.layers = 1;
  VK_CHECK(vkCreateFramebuffer(c.device(), &framebuffer, nullptr, &r.framebuffer));

  r.vertex = create_shader_module(c.device(), std::span<const uint32_t>(render_vert_spirv));
  r.fragment = create_shader_module(c.device(), std::span<const uint32_t>(render_frag_spirv));
  const VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push)};
  VkPipelineLayoutCreateInfo layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout.pushConstantRangeCount = 1;
  layout.pPushConstantRanges = &range;
  VK_CHECK(vkCreatePipelineLayout(c.device(), &layout, nullptr, &r.layout));
  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = r.vertex;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = r.fragment;
  stages[1].pName = "main";
  const VkVertexInputBindingDescription binding{0, 3 * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
  const VkVertexInputAttributeDescription attribute{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0};
  VkPipelineVertexInputStateCreateInfo input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  input.vertexBindingDescriptionCount = 1;
  input.pVertexBindingDescriptions = &binding;
  input.vertexAttributeDescriptionCount = 1;
  input.pVertexAttributeDescriptions = &attribute;
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  const VkViewport viewport{0, 0, static_cast<float>(o.width), static_cast<float>(o.height), 0, 1};
  const VkRect2D scissor{{0, 0}, {static_cast<uint32_t>(o.width), static_cast<uint32_t>(o.height)}};
  VkPipelineViewportStateCreateInfo viewport_state{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport_state.viewportCount = 1;
  viewport_state.pViewports = &viewport;
  viewport_state.scissorCount = 1;
  viewport_state.pScissors = &scissor;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = VK_CULL_MODE_NONE;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = VK_TRUE;
  depth.depthWriteEnable = VK_TRUE;
  depth.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                         VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo blending{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blending.attachmentCount = 1;
  blending.pAttachments = &blend;
  VkGraphicsPipelineCreateInfo pipeline{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  pipeline.stageCount = 2;
  pipeline.pStages = stages;
  pipeline.pVertexInputState = &input;
  pipeline.pInputAssemblyState = &assembly;
  pipeline.pViewportState = &viewport_state;
  pipeline.pRasterizationState = &raster;
  pipeline.pMultisampleState = &multisample;
  pipeline.pDepthStencilState = &depth;
  pipeline.pColorBlendState = &blending;
  pipeline.layout = r.layout;
  pipeline.renderPass = r.pass;
  VK_CHECK(vkCreateGraphicsPipelines(c.device(), VK_NULL_HANDLE, 1, &pipeline, nullptr, &r.pipeline));

  std::vector<float> positions(3 * static_cast<size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) positions[3 * i + k] = static_cast<float>(V(i, k));
  std::vector<uint32_t> indices(3 * static_cast<size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<uint32_t>(F(f, k));
  Buffer vertex_buffer(c, positions.size() * sizeof(float), MemoryUse::upload, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  Buffer index_buffer(c, indices.size() * sizeof(uint32_t), MemoryUse::upload, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  write_buffer(c, vertex_buffer, positions.data(), positions.size() * sizeof(float));
  write_buffer(c, index_buffer, indices.data(), indices.size() * sizeof(uint32_t));
  const size_t pixel_bytes = 4 * static_cast<size_t>(o.width) * static_cast<size_t>(o.height);
  Buffer pixels(c, pixel_bytes, MemoryUse::readback);

  Push push{};
  Eigen::Vector3f light;
  const Eigen::Matrix4f vp = view_projection(framing ? *framing : V, o, light);
  std::memcpy(push.view_projection, vp.data(), sizeof push.view_projection);  // column-major
  push.light[0] = light.x();
  push.light[1] = light.y();
  push.light[2] = light.z();

  run_once(c, [&](VkCommandBuffer commands) {
    VkClearValue clear[2];
    clear[0].color = {{1.0f, 1.0f, 1.0f, 1.0f}};
    clear[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = r.pass;
    begin.framebuffer = r.framebuffer;
    begin.renderArea = scissor;
    begin.clearValueCount = 2;
    begin.pClearValues = clear;
    vkCmdBeginRenderPass(commands, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(commands, VK_PIPELINE_BIND_POINT_GRAPHICS, r.pipeline);
    vkCmdPushConstants(commands, r.layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof push, &push);
    const VkBuffer vb = vertex_buffer.handle();
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(commands, 0, 1, &vb, &offset);
    vkCmdBindIndexBuffer(commands, index_buffer.handle(), 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(commands, static_cast<uint32_t>(indices.size()), 1, 0, 0, 0);
    vkCmdEndRenderPass(commands);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {static_cast<uint32_t>(o.width), static_cast<uint32_t>(o.height), 1};
    vkCmdCopyImageToBuffer(commands, r.colour, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, pixels.handle(), 1, &copy);
    // The copied pixels are visible to the host read after the wait.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier,
                         0, nullptr, 0, nullptr);
  });
  std::vector<uint8_t> rgba(pixel_bytes);
  std::memcpy(rgba.data(), pixels.mapped(), pixel_bytes);
  return rgba;
}

}  // namespace cubist::vk
