#include "geometry/polyhedral_style.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "cubist/error.h"
#include "cubist/options.h"

namespace cubist {
namespace {

constexpr int max_directions = 32;

// The directions made unit length, once they are checked: throws InputError naming the first
// that is zero, not finite, parallel to another, or whose distance is not > 0.
std::vector<Eigen::Vector3d> unit_directions(const std::vector<Eigen::Vector3d>& directions,
                                             const std::vector<double>& distances,
                                             std::vector<std::string> labels) {
  if (labels.size() != directions.size()) {
    labels.clear();
    for (std::size_t k = 0; k < directions.size(); ++k)
      labels.push_back("direction " + std::to_string(k + 1));
  }
  if (directions.size() != distances.size()) throw InputError("a style needs one distance per direction");
  if (directions.size() < 3 || directions.size() > max_directions)
    throw InputError("a style needs 3 to " + std::to_string(max_directions) +
                     " face-normal directions, not " + std::to_string(directions.size()));
  std::vector<Eigen::Vector3d> unit;
  for (std::size_t k = 0; k < directions.size(); ++k) {
    if (!directions[k].allFinite() || !(directions[k].norm() > 1e-12))
      throw InputError(labels[k] + " is zero or not finite");
    if (!std::isfinite(distances[k]) || !(distances[k] > 0.0))
      throw InputError(labels[k] + ": the face distance must be > 0");
    unit.push_back(directions[k].normalized());
  }
  const auto [smallest, largest] = std::minmax_element(distances.begin(), distances.end());
  if (*largest > 1e6 * *smallest)
    throw InputError("the style's face distances span more than a factor of a million (" +
                     std::to_string(*smallest) + " to " + std::to_string(*largest) +
                     "): the far faces would never be reached");
  for (std::size_t j = 0; j < unit.size(); ++j)
    for (std::size_t k = j + 1; k < unit.size(); ++k)
      if (unit[j].cross(unit[k]).norm() < 1e-6)
        throw InputError(labels[j] + " and " + labels[k] +
                         " are parallel: each direction already stands for both faces +-d");
  Eigen::MatrixX3d D(unit.size(), 3);
  for (std::size_t k = 0; k < unit.size(); ++k) D.row(k) = unit[k].transpose();
  const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::MatrixX3d>(D).singularValues();
  if (sigma(2) < 1e-6 * sigma(0))
    throw InputError("the style's directions lie in one plane: the polyhedron would be unbounded");
  return unit;
}

// The vertices of P on `plane` in order around its normal; none where fewer than three lie on it.
std::vector<int> face_polygon(const StylePlane& plane, const std::vector<Eigen::Vector3d>& vertices,
                              double eps) {
  std::vector<int> on;
  for (std::size_t v = 0; v < vertices.size(); ++v)
    if (std::abs(plane.normal.dot(vertices[v]) - plane.distance) <= eps) on.push_back(static_cast<int>(v));
  if (on.size() < 3) return {};
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : on) centre += vertices[v];
  centre /= static_cast<double>(on.size());
  const Eigen::Vector3d u = (vertices[on[0]] - centre).normalized();
  const Eigen::Vector3d w = plane.normal.cross(u);
  std::vector<std::pair<double, int>> by_angle;
  for (int v : on) {
    const Eigen::Vector3d r = vertices[v] - centre;
    by_angle.emplace_back(std::atan2(r.dot(w), r.dot(u)), v);
  }
  std::sort(by_angle.begin(), by_angle.end());
  std::vector<int> ordered;
  for (const auto& [angle, v] : by_angle) ordered.push_back(v);
  return ordered;
}

}  // namespace

PolyhedralStyle::PolyhedralStyle(std::string name, const std::vector<Eigen::Vector3d>& directions,
                                 const std::vector<double>& distances, std::vector<std::string> labels)
    : name_(std::move(name)),
      directions_(unit_directions(directions, distances, std::move(labels))),
      distances_(distances) {
  std::vector<StylePlane> planes;
  for (std::size_t k = 0; k < directions_.size(); ++k) {
    planes.push_back({directions_[k], distances[k]});
    planes.push_back({-directions_[k], distances[k]});
  }
  const double scale = *std::max_element(distances.begin(), distances.end());
  const double eps = 1e-9 * scale;

  // Vertices: the feasible intersections of three planes.
  const int count = static_cast<int>(planes.size());
  for (int a = 0; a < count; ++a)
    for (int b = a + 1; b < count; ++b)
      for (int c = b + 1; c < count; ++c) {
        Eigen::Matrix3d N;
        N << planes[a].normal.transpose(), planes[b].normal.transpose(), planes[c].normal.transpose();
        if (std::abs(N.determinant()) < 1e-9) continue;
        const Eigen::Vector3d y = N.partialPivLu().solve(
            Eigen::Vector3d(planes[a].distance, planes[b].distance, planes[c].distance));
        const bool feasible = std::all_of(planes.begin(), planes.end(), [&](const StylePlane& p) {
          return p.normal.dot(y) <= p.distance + eps;
        });
        const bool known = std::any_of(vertices_.begin(), vertices_.end(),
                                       [&](const Eigen::Vector3d& v) { return (v - y).norm() <= eps; });
        if (feasible && !known) vertices_.push_back(y);
      }

  // Faces, their sides' neighbour planes, and the edges once each.
  std::vector<std::vector<int>> polygons;
  std::vector<std::vector<StylePlane>> face_sides;
  std::vector<std::pair<int, int>> edge_ends;
  for (int m = 0; m < count; ++m) {
    const std::vector<int> polygon = face_polygon(planes[m], vertices_, eps);
    if (polygon.empty()) continue;  // this pair of faces never touches P
    std::vector<StylePlane> neighbours;
    for (std::size_t j = 0; j < polygon.size(); ++j) {
      const int va = polygon[j], vb = polygon[(j + 1) % polygon.size()];
      int across = -1;
      for (int k = 0; k < count && across < 0; ++k) {
        if (k == m) continue;
        const StylePlane& p = planes[k];
        if (std::abs(p.normal.dot(vertices_[va]) - p.distance) <= eps &&
            std::abs(p.normal.dot(vertices_[vb]) - p.distance) <= eps)
          across = k;
      }
      // Caused by the directions and distances given, so a problem with the input.
      if (across < 0)
        throw InputError(
            "the style's faces do not close into a polyhedron (a face side has no neighbouring "
            "face): the distances leave it degenerate");
      neighbours.push_back(planes[across]);
      const std::pair<int, int> ends{std::min(va, vb), std::max(va, vb)};
      if (std::find(edge_ends.begin(), edge_ends.end(), ends) == edge_ends.end()) edge_ends.push_back(ends);
    }
    faces_.push_back(planes[m]);
    max_sides_ = std::max(max_sides_, static_cast<int>(neighbours.size()));
    face_sides.push_back(std::move(neighbours));
  }
  for (const std::vector<StylePlane>& neighbours : face_sides)
    for (int j = 0; j < max_sides_; ++j)
      sides_.push_back(j < static_cast<int>(neighbours.size()) ? neighbours[j] : neighbours[0]);
  for (const auto& [a, b] : edge_ends) edges_.push_back({vertices_[a], vertices_[b] - vertices_[a]});
  if (faces_.size() < 4 || vertices_.size() < 4)
    throw InputError("the style's directions and distances make a degenerate polyhedron (" +
                     std::to_string(faces_.size()) + " faces, " + std::to_string(vertices_.size()) +
                     " vertices)");
}

double PolyhedralStyle::support(const Eigen::Vector3d& y) const {
  return cubist::support(*this, from_eigen(y));
}

Eigen::Matrix3d euler_degrees(double rx, double ry, double rz) {
  constexpr double degree = 3.14159265358979323846 / 180.0;
  return (Eigen::AngleAxisd(rz * degree, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry * degree, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx * degree, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {
constexpr const char* kStyleNames[] = {"cube", "octahedron", "dodecahedron"};
}  // namespace

std::span<const char* const> style_names() { return kStyleNames; }

std::string style_name_list() { return or_list({std::begin(kStyleNames), std::end(kStyleNames)}); }

bool is_named_style(const std::string& name) {
  return std::find(std::begin(kStyleNames), std::end(kStyleNames), name) != std::end(kStyleNames);
}

std::shared_ptr<const PolyhedralStyle> named_style(const std::string& name) {
  if (name == "cube") return nullptr;
  if (name == "octahedron")
    return std::make_shared<PolyhedralStyle>(
        name, std::vector<Eigen::Vector3d>{{1, 1, 1}, {1, -1, 1}, {-1, 1, 1}, {-1, -1, 1}},
        std::vector<double>(4, 1.0));
  if (name == "dodecahedron") {
    // A dodecahedron's face normals point at an icosahedron's vertices.
    const double phi = std::numbers::phi;
    return std::make_shared<PolyhedralStyle>(
        name,
        std::vector<Eigen::Vector3d>{
            {0, 1, phi}, {0, -1, phi}, {1, phi, 0}, {-1, phi, 0}, {phi, 0, 1}, {phi, 0, -1}},
        std::vector<double>(6, 1.0));
  }
  throw InputError("unknown style '" + name + "' (cube, octahedron, dodecahedron, or a file of directions)");
}

}  // namespace cubist
