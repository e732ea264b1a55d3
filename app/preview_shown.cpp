#include "preview_shown.h"

#include <algorithm>

#include "geometry/coarsen.h"
#include "vulkan_render.h"

namespace cubist::cli {

namespace {
// A mesh of more faces than this gets a display level, of about this many faces, and uses it
// while moving once a full frame has taken longer than kSlowFrameMs.
constexpr Eigen::Index kDisplayFaces = 40'000;
constexpr double kSlowFrameMs = 40.0;
}  // namespace

Shown::Shown(vk::PreviewWindow& window, const MeshFile& mesh, const PreviewInput& input, PreviewTimeline* timeline)
    : window_(window), mesh_(mesh), input_(input), timeline_(timeline), U_(mesh.V), framing_(vk::bounds_of(mesh.V)) {
  upload(true);
  if (mesh.F.rows() > kDisplayFaces)
    building_ = std::async(std::launch::async, [&mesh] {
      // Simplified on the rest shape: the level's vertices are mesh vertices, so it follows any
      // deformation by taking their positions.
      CoarseLevel level = coarsen(mesh.V, mesh.F, static_cast<int>(kDisplayFaces / 2));
      return DisplayLevel{std::move(level.mesh.F), std::move(level.fine_vertex)};
    });
}

// The level's simplification may still run: wait for it, it holds references into the mesh.
Shown::~Shown() {
  if (building_.valid()) building_.wait();
}

const Shown::DisplayLevel* Shown::display_level() {
  if (!level_ && building_.valid() && building_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    try {
      level_ = building_.get();
    } catch (const std::exception&) {
      building_ = {};  // nothing left to simplify to: the full mesh it is
    }
  }
  return level_ ? &*level_ : nullptr;
}

bool Shown::update(bool moving) {
  const bool coarse = moving && full_draw_ms_ > kSlowFrameMs && display_level();
  if (revision_ != input_.revision() || coarse == detailed_)
    unshown_ = true;  // handles, overlay, detail: at once
  else if (!unshown_ || Clock::now() - uploaded_ < 4 * upload_cost_)
    return false;
  upload(!coarse);
  return true;
}

void Shown::draw(const vk::RenderOptions& view, std::vector<uint8_t>* screenshot) {
  if (screenshot && (unshown_ || !detailed_ || revision_ != input_.revision())) upload(true);
  const Clock::time_point start = Clock::now();
  window_.draw(framing_, view, screenshot);
  if (detailed_) full_draw_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (timeline_) timeline_->record(detailed_ ? "drawn" : "drawn coarse", controls_);
}

void Shown::upload(bool detailed) {
  const Clock::time_point start = Clock::now();
  revision_ = input_.revision();
  const Eigen::VectorXf paint = input_.paint();
  std::vector<float> corners;
  const DisplayLevel* level = detailed ? nullptr : display_level();
  if (level) {
    const Eigen::Index n = static_cast<Eigen::Index>(level->mesh_vertex.size());
    Vertices V(n, 3);
    Eigen::VectorXf level_paint(paint.size() > 0 ? n : 0);
    for (Eigen::Index c = 0; c < n; ++c) {
      V.row(c) = U_.row(level->mesh_vertex[c]);
      if (paint.size() > 0) level_paint(c) = paint(level->mesh_vertex[c]);
    }
    corners = vk::mesh_corners(V, level->F, level_paint);
  } else {
    corners = vk::mesh_corners(U_, mesh_.F, paint);
  }
  vk::append_markers(corners, input_.controls().targets, input_.marker_size());
  window_.set_mesh(corners);
  if (timeline_) timeline_->record(level ? "shown coarse" : "shown", controls_);
  detailed_ = level == nullptr;
  uploaded_ = Clock::now();
  upload_cost_ = uploaded_ - start;
  unshown_ = false;
}

}  // namespace cubist::cli
