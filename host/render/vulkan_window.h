// A GLFW window that shows a mesh through a Vulkan swapchain, for `cubist preview`. Built only
// where GLFW is (CUBIST_HAVE_PREVIEW); everything else renders offscreen without it.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vulkan_buffer.h"
#include "vulkan_context.h"
#include "vulkan_render.h"

struct GLFWwindow;

namespace cubist::vk {

// Input as the preview reads it, as GLFW gives it: keys and buttons by GLFW code with GLFW_MOD_*
// bits, the cursor in framebuffer pixels from the top left, the wheel in notches.
struct WindowInput {
  std::function<void(int key, int mods)> key;
  std::function<void(int button, bool pressed, int mods, double x, double y)> button;
  std::function<void(double x, double y)> move;
  std::function<void(double notches, int mods)> scroll;
};

class PreviewWindow {
public:
  // Opens the window and a Vulkan device that can present to it. Throws VulkanUnavailable with
  // the reason when there is no display, no GLFW Vulkan support, or no device that presents.
  PreviewWindow(int width, int height, const std::string& title, const ContextOptions& device,
                WindowInput input);
  ~PreviewWindow();
  PreviewWindow(const PreviewWindow&) = delete;
  PreviewWindow& operator=(const PreviewWindow&) = delete;

  bool should_close() const;
  void close();
  void poll();  // handles pending events, calling the input callbacks
  void set_title(const std::string& title);

  // What the following frames show: triangle corners as mesh_corners makes them. Copied once,
  // after the frame in flight is done with the last ones.
  void set_mesh(const std::vector<float>& corners);
  // Shows the mesh with `view`'s camera and look, framed on `framing`; the view's width and
  // height are replaced by the window's. Waits for the previous frame only. With `screenshot`,
  // also copies the frame out of the swapchain image before presenting it and waits for it:
  // RGBA8 rows top to bottom, width() by height().
  void draw(const Eigen::AlignedBox3d& framing, RenderOptions view,
            std::vector<uint8_t>* screenshot = nullptr);
  const Context& context() const { return *context_; }
  int width() const { return static_cast<int>(extent_.width); }
  int height() const { return static_cast<int>(extent_.height); }

private:
  void listen();  // the input callbacks
  void cursor(double& x, double& y) const;
  VkSurfaceFormatKHR surface_format() const;
  void create_swapchain();
  void destroy_swapchain();

  // glfwInit .. glfwTerminate, around everything else.
  struct GlfwSession {
    GlfwSession();
    ~GlfwSession();
    GlfwSession(const GlfwSession&) = delete;
    GlfwSession& operator=(const GlfwSession&) = delete;
  };
  struct WindowDeleter {
    void operator()(GLFWwindow* window) const;
  };

  // Destroyed in reverse order of declaration, after the destructor has waited for the device:
  // the frame's objects, the swapchain, the surface, the device, the window, GLFW.
  GlfwSession glfw_;
  std::unique_ptr<GLFWwindow, WindowDeleter> window_;
  WindowInput input_;
  std::unique_ptr<Context> context_;
  Surface surface_;
  VkSurfaceFormatKHR format_{};
  std::unique_ptr<MeshPipeline> pipeline_;
  Swapchain swapchain_;
  VkExtent2D extent_{0, 0};
  bool copyable_ = false;        // the swapchain images can be copied from (screenshots)
  std::vector<VkImage> images_;  // the swapchain's own
  std::vector<ImageView> views_;
  std::vector<Framebuffer> framebuffers_;
  std::optional<AttachmentImage> depth_;
  std::vector<Semaphore> rendered_;  // one per swapchain image: presentation may still wait on it
  CommandBuffer commands_;
  Semaphore acquired_;
  Fence done_;
  Buffer corners_;
  size_t corner_capacity_ = 0, corner_count_ = 0;  // in corners
};

}  // namespace cubist::vk
