// The checks that StylizeOptions::validate() and the Stylizer's setters share. Internal.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>  // determinant()

#include "cubist/error.h"

namespace cubist {

inline void require_finite_nonnegative(double value, const char* name) {
  if (!std::isfinite(value) || value < 0.0)
    throw InputError(std::string(name) + " must be a finite number >= 0, got " + std::to_string(value));
}

// A proper rotation to 1e-9: what the cube's axes, global or per vertex, must be.
inline bool is_rotation(const Eigen::Matrix3d& A) {
  return A.allFinite() && (A.transpose() * A).isIdentity(1e-9) && std::abs(A.determinant() - 1.0) < 1e-9;
}

// Vertex indices are the caller's: the Stylizer checks them before it renames them into its
// own order, so that a message names the vertex the caller passed.
inline void check_pin_indices(const std::vector<int>& vertices, int vertex_count) {
  std::vector<bool> seen(vertex_count, false);
  for (int v : vertices) {
    if (v < 0 || v >= vertex_count)
      throw InputError("pinned vertex " + std::to_string(v) + " out of range (the mesh has " +
                       std::to_string(vertex_count) + " vertices, numbered from 0)");
    if (seen[v]) throw InputError("vertex " + std::to_string(v) + " is pinned twice");
    seen[v] = true;
  }
}

// None, or one rotation per vertex.
inline void check_vertex_axes(const std::vector<Eigen::Matrix3d>& axes, int vertex_count) {
  if (!axes.empty() && axes.size() != static_cast<size_t>(vertex_count))
    throw InputError("per-vertex orientations: " + std::to_string(axes.size()) + " for " +
                     std::to_string(vertex_count) + " vertices");
  for (size_t i = 0; i < axes.size(); ++i)
    if (!is_rotation(axes[i]))
      throw InputError("the orientation of vertex " + std::to_string(i) + " is not a rotation");
}

}  // namespace cubist
