#include "lambda_field.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "error.h"

namespace cubist {

namespace {
std::vector<double> numbers_after(const std::string& text, size_t colon) {
  std::vector<double> values;
  size_t start = colon + 1;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    double value = 0.0;
    const auto [ptr, error] = std::from_chars(text.data() + start, text.data() + end, value);
    if (error != std::errc() || ptr != text.data() + end || !std::isfinite(value))
      throw InputError("--lambda-region '" + text + "': cannot read a finite number from '" +
                       text.substr(start, end - start) + "'");
    values.push_back(value);
    start = end + 1;
  }
  return values;
}
}  // namespace

LambdaRegion parse_lambda_region(const std::string& text) {
  const size_t colon = text.find(':');
  const std::string shape = text.substr(0, colon);
  if (colon == std::string::npos || (shape != "sphere" && shape != "box"))
    throw InputError("--lambda-region '" + text + "': expected sphere:CX,CY,CZ,R,LAMBDA[,FALLOFF] or "
                     "box:X0,Y0,Z0,X1,Y1,Z1,LAMBDA[,FALLOFF]");
  const std::vector<double> v = numbers_after(text, colon);
  LambdaRegion r;
  if (shape == "sphere") {
    if (v.size() != 5 && v.size() != 6)
      throw InputError("--lambda-region '" + text + "': a sphere takes CX,CY,CZ,R,LAMBDA[,FALLOFF]");
    r.shape = LambdaRegion::Shape::sphere;
    r.a = {v[0], v[1], v[2]};
    r.radius = v[3];
    r.lambda = v[4];
    r.falloff = v.size() == 6 ? v[5] : 0.0;
    if (!(r.radius > 0.0)) throw InputError("--lambda-region '" + text + "': the radius must be > 0");
  } else {
    if (v.size() != 7 && v.size() != 8)
      throw InputError("--lambda-region '" + text + "': a box takes X0,Y0,Z0,X1,Y1,Z1,LAMBDA[,FALLOFF]");
    r.shape = LambdaRegion::Shape::box;
    r.a = Eigen::Vector3d(v[0], v[1], v[2]).cwiseMin(Eigen::Vector3d(v[3], v[4], v[5]));
    r.b = Eigen::Vector3d(v[0], v[1], v[2]).cwiseMax(Eigen::Vector3d(v[3], v[4], v[5]));
    r.lambda = v[6];
    r.falloff = v.size() == 8 ? v[7] : 0.0;
    if (!((r.b - r.a).minCoeff() > 0.0)) throw InputError("--lambda-region '" + text + "': the box is flat");
  }
  if (r.lambda < 0.0) throw InputError("--lambda-region '" + text + "': lambda must be >= 0");
  if (r.falloff < 0.0) throw InputError("--lambda-region '" + text + "': the falloff must be >= 0");
  return r;
}

double region_weight(const LambdaRegion& region, const Eigen::Vector3d& p) {
  double distance = 0.0;  // outside the region; 0 inside
  if (region.shape == LambdaRegion::Shape::sphere) {
    distance = std::max(0.0, (p - region.a).norm() - region.radius);
  } else {
    const Eigen::Vector3d outside = (region.a - p).cwiseMax(p - region.b).cwiseMax(0.0);
    distance = outside.norm();
  }
  if (distance <= 0.0) return 1.0;
  if (!(region.falloff > 0.0) || distance >= region.falloff) return 0.0;
  const double t = 1.0 - distance / region.falloff;
  return t * t * (3.0 - 2.0 * t);
}

void apply_regions(const Vertices& V, const std::vector<LambdaRegion>& regions, Eigen::VectorXd& lambda) {
  for (const LambdaRegion& region : regions)
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const double w = region_weight(region, V.row(i).transpose());
      lambda(i) = (1.0 - w) * lambda(i) + w * region.lambda;
    }
}

}  // namespace cubist
