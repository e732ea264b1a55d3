// `cubist render` and `cubist stylize --render`: meshes drawn offscreen with Vulkan into a PNG.
#pragma once

#include <string>
#include <vector>

#include "commands.h"
#include "cubist/mesh.h"

#ifdef CUBIST_HAVE_VULKAN
#include "vulkan_render.h"
#endif

namespace cubist::cli {

#ifdef CUBIST_HAVE_VULKAN
// --size, --view, --shading, --camera and --edges as render options; InputError for bad values.
vk::RenderOptions render_options(const ViewArgs& look);
#endif

// Throws UsageError for a bad --size, --view, --shading or --camera before any work is done.
void check_view_args(const ViewArgs& look);

// The rest mesh and the result side by side in one PNG, with one camera (`cubist stylize --render`);
// returns the line that says what was written.
std::string render_before_after(const std::string& path, const Vertices& rest, const Vertices& result,
                                const Faces& F, const ViewArgs& look, int device);

}  // namespace cubist::cli
