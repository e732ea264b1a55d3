// Non-uniform cubeness: a per-vertex lambda built from the inputs a user has.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"

namespace cubist {

// A region of the input's space with its own lambda. Inside, lambda is the region's; outside it
// blends back to what it was over `falloff` (smoothstep of the distance), 0 for a sharp edge.
struct LambdaRegion {
  enum class Shape { sphere, box } shape = Shape::sphere;
  Eigen::Vector3d a{0, 0, 0};  // sphere: centre; box: one corner
  Eigen::Vector3d b{0, 0, 0};  // box: the opposite corner
  double radius = 0.0;         // sphere
  double lambda = 0.0;
  double falloff = 0.0;
};

// "sphere:CX,CY,CZ,R,LAMBDA[,FALLOFF]" or "box:X0,Y0,Z0,X1,Y1,Z1,LAMBDA[,FALLOFF]"; throws
// InputError naming what is wrong.
LambdaRegion parse_lambda_region(const std::string& text);

// The same shapes with `value_count` values where LAMBDA stands (`option` names the option in
// errors); the values land in `values`, region.lambda is left 0.
LambdaRegion parse_region(const std::string& text, const std::string& option, int value_count,
                          std::vector<double>& values);

// 1 inside the region, 0 at `falloff` or further outside, smooth between.
double region_weight(const LambdaRegion& region, const Eigen::Vector3d& p);

// Blends each region over `lambda` in turn, at the vertex positions V (input frame).
void apply_regions(const Vertices& V, const std::vector<LambdaRegion>& regions, Eigen::VectorXd& lambda);

}  // namespace cubist
