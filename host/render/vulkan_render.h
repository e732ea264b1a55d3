// Mesh rendering with Vulkan graphics: offscreen into RGBA pixels for `cubist render` (no window
// and no display, so it runs on lavapipe too), and the pipeline the preview window draws with.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "cubist/mesh.h"
#include "layout.h"
#include "vulkan_context.h"
#include "vulkan_handle.h"
#include "vulkan_kernel.h"

namespace cubist::vk {

enum class Shading { flat, smooth };
enum class Projection { orthographic, perspective };

struct RenderOptions {
  int width = 800, height = 600;
  // The meshes' up axis (0 x, 1 y, 2 z): the camera's azimuth turns about it and its elevation
  // lifts toward it, so a y-up mesh stands as a z-up one does.
  int up_axis = 2;
  double azimuth_deg = -60.0, elevation_deg = 20.0;  // camera direction around the up axis
  Shading shading = Shading::flat;
  bool edges = false;  // draw every triangle's edges
  Projection projection = Projection::orthographic;
  double zoom = 1.0;  // > 1 brings the camera closer than the framing of the bounding sphere
  bool operator==(const RenderOptions&) const = default;
};

using gpu::MeshPush;  // layout.h, shared with render.vert and render.frag

// The box a camera frames: one mesh's bounds, or the union of several meshes' that share it.
Eigen::AlignedBox3d bounds_of(const Vertices& V);

// The camera framed on the bounding sphere of `framing`, looking from azimuth and elevation, in
// Vulkan's clip space (y down, depth 0..1).
MeshPush mesh_push(const Eigen::AlignedBox3d& framing, const RenderOptions& options);

// The camera of mesh_push in double precision, from the mesh's own frame to clip space, for
// turning a pixel back into a ray (the preview's picking).
Eigen::Matrix4d view_projection(const Eigen::AlignedBox3d& framing, const RenderOptions& options);

// What the pipeline draws: per triangle corner, position, area-weighted vertex normal,
// barycentric coordinate and paint: a value 0 .. 1 drawn as a colour ramp (the preview's
// lambda overlay), kUnpainted for the plain surface or kMarkerPaint for a marker.
inline constexpr uint32_t kFloatsPerCorner = 10;
inline constexpr float kUnpainted = -1.0f, kMarkerPaint = 2.0f;
// `paint`: one value per vertex of V, or empty for none.
std::vector<float> mesh_corners(const Vertices& V, const Faces& F, const Eigen::VectorXf& paint = {});
// A small octahedron of `size` (half its width) at each row of `centres`, drawn in the marker colour.
void append_markers(std::vector<float>& corners, const Vertices& centres, double size);

// A colour and depth render pass cleared to white, and the mesh pipeline in it.
class MeshPipeline {
public:
  // `final_layout`: what the colour image is left in (transfer source offscreen, present source
  // in a window).
  MeshPipeline(const Context& context, VkFormat colour_format, VkImageLayout final_layout);

  VkRenderPass pass() const { return pass_.get(); }
  static constexpr VkFormat depth_format = VK_FORMAT_D32_SFLOAT;

  // Begins the pass on `framebuffer`, draws `corner_count` corners from `corners`, ends it.
  void record(VkCommandBuffer commands, VkFramebuffer framebuffer, VkExtent2D extent, const MeshPush& push,
              VkBuffer corners, uint32_t corner_count) const;

private:
  void create_pipeline();
  VkDevice device_;
  RenderPass pass_;
  ShaderModule vertex_, fragment_;
  PipelineLayout layout_;
  Pipeline pipeline_;
};

// A 2D image in device memory with a view, for a colour or depth attachment.
class AttachmentImage {
public:
  AttachmentImage(const Context& context, VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                  VkImageAspectFlags aspect);
  VkImage image() const { return image_.get(); }
  VkImageView view() const { return view_.get(); }

private:
  VkDevice device_;
  DeviceMemory memory_;  // destroyed last: declared first
  Image image_;
  ImageView view_;
};

// RGBA8 pixels, rows top to bottom: the mesh on white, framed on `framing` (by default V's bounds).
std::vector<uint8_t> render(const Context& context, const Vertices& V, const Faces& F,
                            const RenderOptions& options, const Eigen::AlignedBox3d* framing = nullptr);

}  // namespace cubist::vk
