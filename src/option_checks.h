// The checks that StylizeOptions::validate() and the Stylizer's setters share. Internal.
#pragma once

#include <cmath>
#include <string>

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

}  // namespace cubist
