// Offscreen rendering of a mesh with Vulkan graphics, for `cubist render`: no window and no
// display, so it runs on lavapipe too.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh.h"
#include "vulkan_context.h"

namespace cubist::vk {

struct RenderOptions {
  int width = 800, height = 600;
  double azimuth_deg = -60.0, elevation_deg = 20.0;  // camera direction around z (z is up)
};

// RGBA8 pixels, rows top to bottom: the mesh flat-shaded on white, an orthographic camera framed
// on its bounding sphere.
// `framing` (by default V itself) sets the camera, so that two meshes can share one.
std::vector<uint8_t> render(const Context& context, const Vertices& V, const Faces& F,
                            const RenderOptions& options, const Vertices* framing = nullptr);

}  // namespace cubist::vk
