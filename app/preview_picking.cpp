#include "preview_picking.h"

#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace cubist::cli {

namespace {
Eigen::Vector3d unproject(const Eigen::Matrix4d& inverse, double ndc_x, double ndc_y, double depth) {
  const Eigen::Vector4d p = inverse * Eigen::Vector4d(ndc_x, ndc_y, depth, 1.0);
  return p.head<3>() / p(3);
}
}  // namespace

Ray pixel_ray(const Eigen::Matrix4d& view_projection, double x, double y, int width, int height) {
  // Vulkan's clip space has y down, as pixels do, and depth 0 at the near plane.
  const double ndc_x = 2.0 * x / width - 1.0, ndc_y = 2.0 * y / height - 1.0;
  const Eigen::Matrix4d inverse = view_projection.inverse();
  const Eigen::Vector3d near = unproject(inverse, ndc_x, ndc_y, 0.0), far = unproject(inverse, ndc_x, ndc_y, 1.0);
  return {near, (far - near).normalized()};
}

Eigen::Vector3d pixel_of(const Eigen::Matrix4d& view_projection, const Eigen::Vector3d& point, int width,
                         int height) {
  const Eigen::Vector4d clip = view_projection * point.homogeneous();
  const Eigen::Vector3d ndc = clip.head<3>() / clip(3);
  return {(ndc(0) + 1.0) * 0.5 * width, (ndc(1) + 1.0) * 0.5 * height, ndc(2)};
}

ViewAxes view_axes(const Eigen::Matrix4d& view_projection) {
  const Eigen::Matrix4d inverse = view_projection.inverse();
  const Eigen::Vector3d centre = unproject(inverse, 0.0, 0.0, 0.5);
  return {(unproject(inverse, 1.0, 0.0, 0.5) - centre).normalized(),
          (centre - unproject(inverse, 0.0, 1.0, 0.5)).normalized(),
          (unproject(inverse, 0.0, 0.0, 1.0) - unproject(inverse, 0.0, 0.0, 0.0)).normalized()};
}

std::optional<SurfaceHit> first_hit(const Ray& ray, const Vertices& V, const Faces& F) {
  // Möller and Trumbore's test on every face: a pick is one ray, so no acceleration structure
  // pays for itself (a million faces take a few milliseconds).
  SurfaceHit best;
  best.distance = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d ab = b - a, ac = c - a, p = ray.direction.cross(ac);
    const double det = ab.dot(p);
    if (std::abs(det) < 1e-300) continue;
    const Eigen::Vector3d s = ray.origin - a;
    const double u = s.dot(p) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(ab);
    const double v = ray.direction.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = ac.dot(q) / det;
    if (t < 0.0 || t >= best.distance) continue;
    best.face = static_cast<int>(f);
    best.distance = t;
  }
  if (best.face < 0) return std::nullopt;
  best.point = ray.origin + best.distance * ray.direction;
  double nearest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const int vertex = F(best.face, k);
    const double d = (V.row(vertex).transpose() - best.point).squaredNorm();
    if (d < nearest) nearest = d, best.nearest_vertex = vertex;
  }
  return best;
}

std::optional<Eigen::Vector3d> on_plane(const Ray& ray, const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  const double along = ray.direction.dot(normal);
  if (std::abs(along) < 1e-12) return std::nullopt;
  return ray.origin + ((point - ray.origin).dot(normal) / along) * ray.direction;
}

}  // namespace cubist::cli
