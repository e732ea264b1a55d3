#include "vulkan_render.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <numbers>
#include <span>

#include <Eigen/Geometry>

#include "render_frag.spv.h"
#include "render_vert.spv.h"
#include "geometry/vertex_geometry.h"
#include "vulkan_buffer.h"
#include "vulkan_error.h"
#include "vulkan_kernel.h"

namespace cubist::vk {

static_assert(sizeof(MeshPush) == 96 && offsetof(MeshPush, light) == 64 && offsetof(MeshPush, flags) == 80,
              "MeshPush as std430 lays it out (layout.h)");

namespace {
constexpr VkFormat kColourFormat = VK_FORMAT_R8G8B8A8_UNORM;
}  // namespace

Eigen::AlignedBox3d bounds_of(const Vertices& V) {
  return Eigen::AlignedBox3d(V.colwise().minCoeff().transpose(), V.colwise().maxCoeff().transpose());
}

namespace {
// The camera's parts: the mesh's up axis turned onto z, then the view and the projection.
struct Camera {
  Eigen::Matrix3d to_z_up;
  Eigen::Vector3d dir, up, right;  // toward the camera, and the view's axes (z up)
  Eigen::Matrix4d view_projection;  // of the mesh's own frame
};

Camera camera(const Eigen::AlignedBox3d& framing, const RenderOptions& o) {
  // The camera is set up with z up; `to_z_up` turns the meshes' own up axis onto z first (a
  // proper rotation: y up takes the front, +z, to -y, where the default azimuth looks from).
  Eigen::Matrix3d to_z_up = Eigen::Matrix3d::Identity();
  if (o.up_axis == 1) to_z_up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  if (o.up_axis == 0) to_z_up << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  const Eigen::Vector3d centre = to_z_up * framing.center();
  const double radius = std::max(framing.diagonal().norm() / 2, 1e-12);
  constexpr double degree = std::numbers::pi / 180.0;
  const double az = o.azimuth_deg * degree, el = o.elevation_deg * degree;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3d up_hint =
      std::abs(dir.z()) > 0.99 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d right = up_hint.cross(dir).normalized();
  const Eigen::Vector3d up = dir.cross(right);
  const double aspect = static_cast<double>(o.width) / o.height;
  const double zoom = std::clamp(o.zoom, 0.05, 50.0);
  // Half the view's height at the centre: the sphere fits the shorter side with 5% to spare.
  const double half_h = 1.05 * radius * std::max(1.0, 1.0 / aspect) / zoom, half_w = half_h * aspect;
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = right.transpose();
  view.block<1, 3>(1, 0) = up.transpose();
  view.block<1, 3>(2, 0) = dir.transpose();
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  if (o.projection == Projection::orthographic) {
    view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * centre;
    projection(0, 0) = 1.0 / half_w;
    projection(1, 1) = -1.0 / half_h;  // Vulkan's y points down
    projection(2, 2) = -0.5 / radius;  // view z in [-r, r] -> depth in [0, 1], near first
    projection(2, 3) = 0.5;
    projection(3, 3) = 1.0;
  } else {
    // A 30 degree lens on the shorter side, backed off until the bounding sphere fits it.
    const double tan_half = std::tan(15.0 * degree) * std::max(1.0, 1.0 / aspect);
    const double distance = 1.05 * radius / (std::sin(std::atan(tan_half)) * zoom);
    const Eigen::Vector3d eye = centre + distance * dir;
    view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * eye;
    const double near = std::max(distance - 1.1 * radius, 1e-3 * distance), far = distance + 1.1 * radius;
    projection(0, 0) = 1.0 / (tan_half * aspect);
    projection(1, 1) = -1.0 / tan_half;
    projection(2, 2) = far / (near - far);
    projection(2, 3) = near * far / (near - far);
    projection(3, 2) = -1.0;
  }
  Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
  turn.topLeftCorner<3, 3>() = to_z_up;
  return {to_z_up, dir, up, right, projection * view * turn};
}
}  // namespace

Eigen::Matrix4d view_projection(const Eigen::AlignedBox3d& framing, const RenderOptions& options) {
  return camera(framing, options).view_projection;
}

MeshPush mesh_push(const Eigen::AlignedBox3d& framing, const RenderOptions& o) {
  const auto [to_z_up, dir, up, right, view_projection] = camera(framing, o);
  const Eigen::Matrix4f vp = view_projection.cast<float>();
  MeshPush push{};
  std::memcpy(push.view_projection.m, vp.data(), sizeof push.view_projection.m);  // column-major
  const Eigen::Vector3d light = to_z_up.transpose() * (dir + 0.5 * up + 0.3 * right).normalized();  // world
  push.light = {static_cast<float>(light(0)), static_cast<float>(light(1)), static_cast<float>(light(2)),
                0.0f};
  push.flags.x = o.shading == Shading::smooth ? 1u : 0u;
  push.flags.y = o.edges ? 1u : 0u;
  return push;
}

std::vector<float> mesh_corners(const Vertices& V, const Faces& F, const Eigen::VectorXf& paint) {
  const Vertices N = area_weighted_vertex_normals(V, F);
  std::vector<float> corners(kFloatsPerCorner * 3 * static_cast<size_t>(F.rows()));
  float* out = corners.data();
  const bool painted = paint.size() == V.rows();
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      for (int c = 0; c < 3; ++c) *out++ = static_cast<float>(V(v, c));
      for (int c = 0; c < 3; ++c) *out++ = static_cast<float>(N(v, c));
      for (int c = 0; c < 3; ++c) *out++ = c == k ? 1.0f : 0.0f;
      *out++ = painted ? std::clamp(paint(v), 0.0f, 1.0f) : kUnpainted;
    }
  return corners;
}

void append_markers(std::vector<float>& corners, const Vertices& centres, double size) {
  // An octahedron each: six tips, eight faces, drawn flat (no vertex normal).
  static constexpr int tips[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static constexpr int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                      {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  corners.reserve(corners.size() + kFloatsPerCorner * 24 * static_cast<size_t>(centres.rows()));
  for (Eigen::Index m = 0; m < centres.rows(); ++m)
    for (const auto& face : faces)
      for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c) corners.push_back(static_cast<float>(centres(m, c) + size * tips[face[k]][c]));
        for (int c = 0; c < 3; ++c) corners.push_back(0.0f);
        for (int c = 0; c < 3; ++c) corners.push_back(c == k ? 1.0f : 0.0f);
        corners.push_back(kMarkerPaint);
      }
}

AttachmentImage::AttachmentImage(const Context& c, VkExtent2D extent, VkFormat format,
                                 VkImageUsageFlags usage, VkImageAspectFlags aspect)
    : device_(c.device()) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {extent.width, extent.height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  image_ = make_owned<Image>(
      device_, [&](VkImage* created) { VK_CHECK(vkCreateImage(device_, &info, nullptr, created)); });
  VkMemoryRequirements needs;
  vkGetImageMemoryRequirements(device_, image_.get(), &needs);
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
  memory_ = make_owned<DeviceMemory>(device_, [&](VkDeviceMemory* created) {
    VK_CHECK(vkAllocateMemory(device_, &allocate, nullptr, created));
  });
  VK_CHECK(vkBindImageMemory(device_, image_.get(), memory_.get(), 0));
  VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view_info.image = image_.get();
  view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view_info.format = format;
  view_info.subresourceRange = {aspect, 0, 1, 0, 1};
  view_ = make_owned<ImageView>(device_, [&](VkImageView* created) {
    VK_CHECK(vkCreateImageView(device_, &view_info, nullptr, created));
  });
}

MeshPipeline::MeshPipeline(const Context& c, VkFormat colour_format, VkImageLayout final_layout)
    : device_(c.device()) {
  VkAttachmentDescription attachments[2] = {};
  attachments[0].format = colour_format;
  attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
  attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  attachments[0].finalLayout = final_layout;
  attachments[1] = attachments[0];
  attachments[1].format = depth_format;
  attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  const VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &colour_ref;
  subpass.pDepthStencilAttachment = &depth_ref;
  VkSubpassDependency dependencies[2] = {};
  // Earlier uses of the attachments (the last frame's, in a window) end before this pass writes.
  dependencies[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[0].dstSubpass = 0;
  dependencies[0].srcStageMask =
      VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  dependencies[0].dstStageMask =
      VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
  dependencies[0].dstAccessMask =
      VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  // The colour writes are done before a copy out of the image reads them.
  dependencies[1].srcSubpass = 0;
  dependencies[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependencies[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dependencies[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  dependencies[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  pass.attachmentCount = 2;
  pass.pAttachments = attachments;
  pass.subpassCount = 1;
  pass.pSubpasses = &subpass;
  pass.dependencyCount = 2;
  pass.pDependencies = dependencies;
  pass_ = make_owned<RenderPass>(device_, [&](VkRenderPass* created) {
    VK_CHECK(vkCreateRenderPass(device_, &pass, nullptr, created));
  });
  vertex_ = create_shader_module(device_, std::span<const uint32_t>(render_vert_spirv));
  fragment_ = create_shader_module(device_, std::span<const uint32_t>(render_frag_spirv));
  const VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                  sizeof(MeshPush)};
  VkPipelineLayoutCreateInfo layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout.pushConstantRangeCount = 1;
  layout.pPushConstantRanges = &range;
  layout_ = make_owned<PipelineLayout>(device_, [&](VkPipelineLayout* created) {
    VK_CHECK(vkCreatePipelineLayout(device_, &layout, nullptr, created));
  });
  create_pipeline();
}

// The fixed-function state of the one graphics pipeline: filled triangles, no culling (open
// meshes show both sides), depth test, viewport and scissor set when recording.
void MeshPipeline::create_pipeline() {
  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vertex_.get();
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = fragment_.get();
  stages[1].pName = "main";
  const VkVertexInputBindingDescription binding{0, kFloatsPerCorner * sizeof(float),
                                                VK_VERTEX_INPUT_RATE_VERTEX};
  const VkVertexInputAttributeDescription attributes[4] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)},
      {2, 0, VK_FORMAT_R32G32B32_SFLOAT, 6 * sizeof(float)},
      {3, 0, VK_FORMAT_R32_SFLOAT, 9 * sizeof(float)}};
  VkPipelineVertexInputStateCreateInfo input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  input.vertexBindingDescriptionCount = 1;
  input.pVertexBindingDescriptions = &binding;
  input.vertexAttributeDescriptionCount = 4;
  input.pVertexAttributeDescriptions = attributes;
  VkPipelineInputAssemblyStateCreateInfo assembly{
      VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  // Viewport and scissor are set when recording, so a window can change size.
  VkPipelineViewportStateCreateInfo viewport_state{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport_state.viewportCount = 1;
  viewport_state.scissorCount = 1;
  const VkDynamicState dynamic_states[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamic_states;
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
  pipeline.pDynamicState = &dynamic;
  pipeline.layout = layout_.get();
  pipeline.renderPass = pass_.get();
  pipeline_ = make_owned<Pipeline>(device_, [&](VkPipeline* created) {
    VK_CHECK(vkCreateGraphicsPipelines(device_, VK_NULL_HANDLE, 1, &pipeline, nullptr, created));
  });
}

void MeshPipeline::record(VkCommandBuffer commands, VkFramebuffer framebuffer, VkExtent2D extent,
                          const MeshPush& push, VkBuffer corners, uint32_t corner_count) const {
  VkClearValue clear[2];
  clear[0].color = {{1.0f, 1.0f, 1.0f, 1.0f}};
  clear[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = pass_.get();
  begin.framebuffer = framebuffer;
  begin.renderArea = {{0, 0}, extent};
  begin.clearValueCount = 2;
  begin.pClearValues = clear;
  vkCmdBeginRenderPass(commands, &begin, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(commands, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
  const VkViewport viewport{0, 0, static_cast<float>(extent.width), static_cast<float>(extent.height), 0, 1};
  vkCmdSetViewport(commands, 0, 1, &viewport);
  vkCmdSetScissor(commands, 0, 1, &begin.renderArea);
  vkCmdPushConstants(commands, layout_.get(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                     sizeof push, &push);
  if (corner_count > 0) {
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(commands, 0, 1, &corners, &offset);
    vkCmdDraw(commands, corner_count, 1, 0, 0);
  }
  vkCmdEndRenderPass(commands);
}

std::vector<uint8_t> render(const Context& c, const Vertices& V, const Faces& F, const RenderOptions& o,
                            const Eigen::AlignedBox3d* framing) {
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw VulkanUnavailable("render size must be between 16 and 8192 pixels a side");
  const VkExtent2D extent{static_cast<uint32_t>(o.width), static_cast<uint32_t>(o.height)};
  const AttachmentImage colour(c, extent, kColourFormat,
                               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                               VK_IMAGE_ASPECT_COLOR_BIT);
  const AttachmentImage depth(c, extent, MeshPipeline::depth_format,
                              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  const MeshPipeline pipeline(c, kColourFormat, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
  const VkImageView views[2] = {colour.view(), depth.view()};
  VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  info.renderPass = pipeline.pass();
  info.attachmentCount = 2;
  info.pAttachments = views;
  info.width = extent.width;
  info.height = extent.height;
  info.layers = 1;
  const Framebuffer owned_framebuffer = make_owned<Framebuffer>(c.device(), [&](VkFramebuffer* created) {
    VK_CHECK(vkCreateFramebuffer(c.device(), &info, nullptr, created));
  });
  const VkFramebuffer framebuffer = owned_framebuffer.get();

  const std::vector<float> corners = mesh_corners(V, F);
  Buffer corner_buffer(c, std::max<size_t>(corners.size(), 1) * sizeof(float), MemoryUse::upload,
                       VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  write_buffer(c, corner_buffer, corners.data(), corners.size() * sizeof(float));
  const size_t pixel_bytes = 4 * static_cast<size_t>(o.width) * static_cast<size_t>(o.height);
  Buffer pixels(c, pixel_bytes, MemoryUse::readback);
  const MeshPush push = mesh_push(framing ? *framing : bounds_of(V), o);
  run_once(c, [&](VkCommandBuffer commands) {
    pipeline.record(commands, framebuffer, extent, push, corner_buffer.handle(),
                    static_cast<uint32_t>(corners.size() / kFloatsPerCorner));
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(commands, colour.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, pixels.handle(), 1,
                           &copy);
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
