#include "vulkan_window.h"

#include <algorithm>
#include <cstring>

#include "glfw_library.h"
#include "vulkan_error.h"

namespace cubist::vk {

namespace {

std::string& last_glfw_error() {
  static std::string message;
  return message;
}

void on_glfw_error(int, const char* description) { last_glfw_error() = description ? description : "?"; }

PreviewWindow& owner(GLFWwindow* window) {
  return *static_cast<PreviewWindow*>(glfw_library().GetWindowUserPointer(window));
}

}  // namespace

PreviewWindow::GlfwSession::GlfwSession() {
  glfw_library().SetErrorCallback(on_glfw_error);
  if (!glfw_library().Init())
    throw VulkanUnavailable("cannot open a window: " + last_glfw_error() +
                            " (no display? run it under xvfb-run, or draw PNGs with cubist render)");
}

PreviewWindow::GlfwSession::~GlfwSession() { glfw_library().Terminate(); }

void PreviewWindow::WindowDeleter::operator()(GLFWwindow* window) const {
  glfw_library().DestroyWindow(window);
}

PreviewWindow::PreviewWindow(int width, int height, const std::string& title, const ContextOptions& device,
                             WindowInput input)
    : input_(std::move(input)) {
  if (!glfw_library().VulkanSupported()) throw VulkanUnavailable("GLFW finds no Vulkan loader for a window");
  uint32_t count = 0;
  const char** names = glfw_library().GetRequiredInstanceExtensions(&count);
  if (!names) throw VulkanUnavailable("GLFW knows no Vulkan surface for this display: " + last_glfw_error());
  ContextOptions options = device;
  for (uint32_t k = 0; k < count; ++k) options.instance_extensions.push_back(names[k]);
  options.device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  glfw_library().WindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  window_.reset(glfw_library().CreateWindow(width, height, title.c_str(), nullptr, nullptr));
  if (!window_) throw VulkanUnavailable("cannot open a window: " + last_glfw_error());
  listen();

  context_ = std::make_unique<Context>(options);
  const VkDevice d = context_->device();
  surface_ = make_owned<Surface>(context_->instance(), [&](VkSurfaceKHR* made) {
    if (glfw_library().CreateWindowSurface(context_->instance(), window_.get(), nullptr, made) != VK_SUCCESS)
      throw VulkanUnavailable("cannot make a Vulkan surface for the window: " + last_glfw_error());
  });
  format_ = surface_format();
  pipeline_ = std::make_unique<MeshPipeline>(*context_, format_.format, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
  commands_ = allocate_command_buffer(*context_);
  VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  acquired_ = make_owned<Semaphore>(
      d, [&](VkSemaphore* made) { VK_CHECK(vkCreateSemaphore(d, &semaphore, nullptr, made)); });
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  fence.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  done_ = make_owned<Fence>(d, [&](VkFence* made) { VK_CHECK(vkCreateFence(d, &fence, nullptr, made)); });
  create_swapchain();
}

// The members free themselves in order (see the header) once no frame uses them.
PreviewWindow::~PreviewWindow() {
  if (context_) vkDeviceWaitIdle(context_->device());
}

// The cursor in framebuffer pixels (GLFW reports screen coordinates, which differ on HiDPI).
void PreviewWindow::cursor(double& x, double& y) const {
  int window_w = 0, window_h = 0;
  glfw_library().GetWindowSize(window_.get(), &window_w, &window_h);
  glfw_library().GetCursorPos(window_.get(), &x, &y);
  if (window_w > 0 && window_h > 0 && extent_.width > 0) {
    x *= static_cast<double>(extent_.width) / window_w;
    y *= static_cast<double>(extent_.height) / window_h;
  }
}

void PreviewWindow::listen() {
  GLFWwindow* window = window_.get();
  glfw_library().SetWindowUserPointer(window, this);
  glfw_library().SetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if ((action == GLFW_PRESS || action == GLFW_REPEAT) && owner(w).input_.key)
      owner(w).input_.key(key, mods);
  });
  glfw_library().SetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int mods) {
    const PreviewWindow& self = owner(w);
    if (!self.input_.button) return;
    double x = 0, y = 0;
    self.cursor(x, y);
    self.input_.button(button, action == GLFW_PRESS, mods, x, y);
  });
  glfw_library().SetCursorPosCallback(window, [](GLFWwindow* w, double, double) {
    const PreviewWindow& self = owner(w);
    if (!self.input_.move) return;
    double x = 0, y = 0;
    self.cursor(x, y);
    self.input_.move(x, y);
  });
  glfw_library().SetScrollCallback(window, [](GLFWwindow* w, double, double notches) {
    if (!owner(w).input_.scroll) return;
    int mods = 0;
    if (glfw_library().GetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
        glfw_library().GetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS)
      mods |= GLFW_MOD_SHIFT;
    if (glfw_library().GetKey(w, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
        glfw_library().GetKey(w, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS)
      mods |= GLFW_MOD_CONTROL;
    owner(w).input_.scroll(notches, mods);
  });
}

// Plain 8-bit UNORM where the surface offers it, as the offscreen renderer writes, so that a
// screenshot and the window agree; checks first that the device presents to the surface.
VkSurfaceFormatKHR PreviewWindow::surface_format() const {
  const VkPhysicalDevice physical = context_->physical_device();
  VkBool32 presents = VK_FALSE;
  VK_CHECK(
      vkGetPhysicalDeviceSurfaceSupportKHR(physical, context_->queue_family(), surface_.get(), &presents));
  if (!presents) throw VulkanUnavailable(context_->info().name + " cannot present to this window");
  uint32_t format_count = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_.get(), &format_count, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(format_count);
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_.get(), &format_count, formats.data()));
  if (formats.empty()) throw VulkanUnavailable("the window's surface offers no pixel format");
  VkSurfaceFormatKHR chosen = formats[0];
  for (const VkSurfaceFormatKHR& f : formats)
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) chosen = f;
  return chosen;
}

void PreviewWindow::create_swapchain() {
  const VkDevice d = context_->device();
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_->physical_device(), surface_.get(), &caps));
  int width = 0, height = 0;
  glfw_library().GetFramebufferSize(window_.get(), &width, &height);
  extent_ = caps.currentExtent;
  if (extent_.width == UINT32_MAX) {  // the surface takes the swapchain's size
    extent_.width =
        std::clamp(static_cast<uint32_t>(width), caps.minImageExtent.width, caps.maxImageExtent.width);
    extent_.height =
        std::clamp(static_cast<uint32_t>(height), caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  if (extent_.width == 0 || extent_.height == 0) return;  // minimised: nothing to draw into
  VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = surface_.get();
  info.minImageCount =
      caps.maxImageCount > 0 ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
  info.imageFormat = format_.format;
  info.imageColorSpace = format_.colorSpace;
  info.imageExtent = extent_;
  info.imageArrayLayers = 1;
  // Copied from for screenshots where the surface allows it.
  info.imageUsage =
      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  for (VkCompositeAlphaFlagBitsKHR alpha :
       {VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR, VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR,
        VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR, VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
    if (caps.supportedCompositeAlpha & alpha) {
      info.compositeAlpha = alpha;
      break;
    }
  info.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always there; the solver runs on its own thread
  info.clipped = VK_TRUE;
  swapchain_ = make_owned<Swapchain>(
      d, [&](VkSwapchainKHR* made) { VK_CHECK(vkCreateSwapchainKHR(d, &info, nullptr, made)); });
  uint32_t count = 0;
  VK_CHECK(vkGetSwapchainImagesKHR(d, swapchain_.get(), &count, nullptr));
  images_.resize(count);
  VK_CHECK(vkGetSwapchainImagesKHR(d, swapchain_.get(), &count, images_.data()));
  copyable_ = (info.imageUsage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
  depth_.emplace(*context_, extent_, MeshPipeline::depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                 VK_IMAGE_ASPECT_DEPTH_BIT);
  VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  for (VkImage image : images_) {
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format_.format;
    view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    views_.push_back(make_owned<ImageView>(
        d, [&](VkImageView* made) { VK_CHECK(vkCreateImageView(d, &view, nullptr, made)); }));
    const VkImageView attachments[2] = {views_.back().get(), depth_->view()};
    VkFramebufferCreateInfo framebuffer{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    framebuffer.renderPass = pipeline_->pass();
    framebuffer.attachmentCount = 2;
    framebuffer.pAttachments = attachments;
    framebuffer.width = extent_.width;
    framebuffer.height = extent_.height;
    framebuffer.layers = 1;
    framebuffers_.push_back(make_owned<Framebuffer>(
        d, [&](VkFramebuffer* made) { VK_CHECK(vkCreateFramebuffer(d, &framebuffer, nullptr, made)); }));
    rendered_.push_back(make_owned<Semaphore>(
        d, [&](VkSemaphore* made) { VK_CHECK(vkCreateSemaphore(d, &semaphore, nullptr, made)); }));
  }
}

void PreviewWindow::destroy_swapchain() {
  vkDeviceWaitIdle(context_->device());  // no frame may still use what goes
  rendered_.clear();
  framebuffers_.clear();
  views_.clear();
  images_.clear();
  depth_.reset();
  swapchain_.reset();
}

bool PreviewWindow::should_close() const { return glfw_library().WindowShouldClose(window_.get()); }
void PreviewWindow::close() { glfw_library().SetWindowShouldClose(window_.get(), GLFW_TRUE); }
void PreviewWindow::poll() { glfw_library().PollEvents(); }
void PreviewWindow::set_title(const std::string& title) {
  glfw_library().SetWindowTitle(window_.get(), title.c_str());
}

namespace {

// Moves a swapchain image between presentation and being copied from.
void transition(VkCommandBuffer commands, VkImage image, VkImageLayout from, VkImageLayout to,
                VkAccessFlags src, VkAccessFlags dst, VkPipelineStageFlags src_stage,
                VkPipelineStageFlags dst_stage) {
  VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  barrier.srcAccessMask = src;
  barrier.dstAccessMask = dst;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image;
  barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(commands, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &barrier);
}

}  // namespace

void PreviewWindow::set_mesh(const std::vector<float>& corners) {
  VK_CHECK(
      vkWaitForFences(context_->device(), 1, done_.address(), VK_TRUE, UINT64_MAX));  // the buffer is free
  const size_t count = corners.size() / kFloatsPerCorner;
  if (count > corner_capacity_ || !corners_.handle()) {
    corner_capacity_ = std::max<size_t>(count, 1);
    corners_ = Buffer(*context_, corner_capacity_ * kFloatsPerCorner * sizeof(float), MemoryUse::upload,
                      VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  }
  std::memcpy(corners_.mapped(), corners.data(), count * kFloatsPerCorner * sizeof(float));
  corner_count_ = count;
}

void PreviewWindow::draw(const Eigen::AlignedBox3d& framing, RenderOptions view,
                         std::vector<uint8_t>* screenshot) {
  const VkDevice d = context_->device();
  int width = 0, height = 0;
  glfw_library().GetFramebufferSize(window_.get(), &width, &height);
  if (width == 0 || height == 0) return;
  if (!swapchain_ || static_cast<uint32_t>(width) != extent_.width ||
      static_cast<uint32_t>(height) != extent_.height) {
    destroy_swapchain();
    create_swapchain();
    if (!swapchain_) return;
  }
  VK_CHECK(vkWaitForFences(d, 1, done_.address(), VK_TRUE,
                           UINT64_MAX));  // the last frame is done with the buffers
  uint32_t index = 0;
  const VkResult acquired =
      vkAcquireNextImageKHR(d, swapchain_.get(), UINT64_MAX, acquired_.get(), VK_NULL_HANDLE, &index);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
    destroy_swapchain();
    return;  // made again at the next frame
  }
  if (acquired != VK_SUBOPTIMAL_KHR) VK_CHECK(acquired);
  view.width = static_cast<int>(extent_.width);
  view.height = static_cast<int>(extent_.height);
  const MeshPush push = mesh_push(framing, view);

  VK_CHECK(vkResetFences(d, 1, done_.address()));
  const VkCommandBuffer commands = commands_.get();
  VK_CHECK(vkResetCommandBuffer(commands, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(commands, &begin));
  pipeline_->record(commands, framebuffers_[index].get(), extent_, push, corners_.handle(),
                    static_cast<uint32_t>(corner_count_));
  const size_t pixel_bytes = 4 * static_cast<size_t>(extent_.width) * extent_.height;
  Buffer pixels;
  if (screenshot) {
    if (!copyable_)
      throw VulkanUnavailable("this window's surface does not let its images be copied for a screenshot");
    pixels = Buffer(*context_, pixel_bytes, MemoryUse::readback);
    transition(commands, images_[index], VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
               VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
               VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
               VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(commands, images_[index], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, pixels.handle(), 1,
                           &copy);
    transition(commands, images_[index], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
               VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_ACCESS_TRANSFER_READ_BIT, 0,
               VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    VkMemoryBarrier host{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &host, 0,
                         nullptr, 0, nullptr);
  }
  VK_CHECK(vkEndCommandBuffer(commands));
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.waitSemaphoreCount = 1;
  submit.pWaitSemaphores = acquired_.address();
  submit.pWaitDstStageMask = &wait_stage;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = commands_.address();
  submit.signalSemaphoreCount = 1;
  submit.pSignalSemaphores = rendered_[index].address();
  VK_CHECK(vkQueueSubmit(context_->queue(), 1, &submit, done_.get()));
  VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  present.waitSemaphoreCount = 1;
  present.pWaitSemaphores = rendered_[index].address();
  present.swapchainCount = 1;
  present.pSwapchains = swapchain_.address();
  present.pImageIndices = &index;
  const VkResult presented = vkQueuePresentKHR(context_->queue(), &present);
  if (screenshot) {
    VK_CHECK(vkWaitForFences(d, 1, done_.address(), VK_TRUE, UINT64_MAX));
    screenshot->resize(pixel_bytes);
    const auto* source = static_cast<const uint8_t*>(pixels.mapped());
    const bool bgra = format_.format == VK_FORMAT_B8G8R8A8_UNORM || format_.format == VK_FORMAT_B8G8R8A8_SRGB;
    for (size_t p = 0; p < pixel_bytes; p += 4) {
      (*screenshot)[p] = source[p + (bgra ? 2 : 0)];
      (*screenshot)[p + 1] = source[p + 1];
      (*screenshot)[p + 2] = source[p + (bgra ? 0 : 2)];
      (*screenshot)[p + 3] = 255;
    }
  }
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR) {
    destroy_swapchain();  // made again at the next frame
  } else {
    VK_CHECK(presented);
  }
}

}  // namespace cubist::vk
