// Pixels of the preview window as rays into the mesh's frame and back: picking a vertex on the
// shape as drawn, and the plane a dragged handle moves in.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "cubist/mesh.h"

namespace cubist::cli {

struct Ray {
  Eigen::Vector3d origin, direction;  // direction: unit, away from the camera
};

// The ray through pixel (x, y) of a width x height window (from the top left, in pixels)
// under `view_projection` (the mesh's frame to Vulkan's clip space).
Ray pixel_ray(const Eigen::Matrix4d& view_projection, double x, double y, int width, int height);
// Where a point shows in the window, in pixels; its depth (0 .. 1) in z.
Eigen::Vector3d pixel_of(const Eigen::Matrix4d& view_projection, const Eigen::Vector3d& point, int width,
                         int height);

// The screen's axes in the mesh's frame: right, up, and forward (away from the camera, through
// the window's centre).
struct ViewAxes {
  Eigen::Vector3d right, up, forward;
};
ViewAxes view_axes(const Eigen::Matrix4d& view_projection);

struct SurfaceHit {
  int face = -1;
  double distance = 0.0;  // along the ray
  Eigen::Vector3d point;
  int nearest_vertex = -1;  // of the face's corners, the one nearest the point
};
// The first face the ray meets, either side facing.
std::optional<SurfaceHit> first_hit(const Ray& ray, const Vertices& V, const Faces& F);

// Where the ray meets the plane through `point` with normal `normal`; none when it runs along it.
std::optional<Eigen::Vector3d> on_plane(const Ray& ray, const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

}  // namespace cubist::cli
