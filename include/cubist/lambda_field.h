// Non-uniform cubeness: a per-vertex lambda built from the inputs a user has.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cubist/mesh.h"

namespace cubist {

// A sphere or box of the input's space with a soft edge: a value set inside it (a lambda, an
// orientation) blends back to what it was outside over `falloff` (smoothstep of the distance),
// 0 for a sharp edge.
struct Region {
  enum class Shape { sphere, box } shape = Shape::sphere;
  Eigen::Vector3d a{0, 0, 0};  // sphere: centre; box: one corner
  Eigen::Vector3d b{0, 0, 0};  // box: the opposite corner
  double radius = 0.0;         // sphere
  double falloff = 0.0;
};

struct LambdaRegion {
  Region region;
  double lambda = 0.0;
};

// "sphere:CX,CY,CZ,R,V1..Vk[,FALLOFF]" or "box:X0,Y0,Z0,X1,Y1,Z1,V1..Vk[,FALLOFF]" with
// k = `value_count` values, which land in `values`; throws InputError quoting the text and saying
// what is wrong.
Region parse_region(const std::string& text, int value_count, std::vector<double>& values);

// The same with one value, the lambda (>= 0).
LambdaRegion parse_lambda_region(const std::string& text);

// 1 inside the region, 0 at `falloff` or further outside, smooth between.
double region_weight(const Region& region, const Eigen::Vector3d& p);

// Blends each region over `lambda` in turn, at the vertex positions V (input frame).
void apply_regions(const Vertices& V, const std::vector<LambdaRegion>& regions, Eigen::VectorXd& lambda);

}  // namespace cubist
