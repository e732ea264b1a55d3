#include "cubist/lambda_field.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "cubist/error.h"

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
      throw InputError("'" + text + "': cannot read a finite number from '" +
                       text.substr(start, end - start) + "'");
    values.push_back(value);
    start = end + 1;
  }
  return values;
}
}  // namespace

Region parse_region(const std::string& text, int value_count, std::vector<double>& values) {
  const std::string what = "'" + text + "': ";
  const size_t colon = text.find(':');
  const std::string shape = text.substr(0, colon);
  if (colon == std::string::npos || (shape != "sphere" && shape != "box"))
    throw InputError(what + "expected sphere:CX,CY,CZ,R,... or box:X0,Y0,Z0,X1,Y1,Z1,...");
  const std::vector<double> v = numbers_after(text, colon);
  Region r;
  const size_t geometry = shape == "sphere" ? 4 : 6;
  if (v.size() != geometry + value_count && v.size() != geometry + value_count + 1)
    throw InputError(what + "a " + shape + " takes " + std::to_string(geometry) + " numbers, then " +
                     std::to_string(value_count) + ", then an optional falloff");
  if (shape == "sphere") {
    r.shape = Region::Shape::sphere;
    r.a = {v[0], v[1], v[2]};
    r.radius = v[3];
    if (!(r.radius > 0.0)) throw InputError(what + "the radius must be > 0");
  } else {
    r.shape = Region::Shape::box;
    r.a = Eigen::Vector3d(v[0], v[1], v[2]).cwiseMin(Eigen::Vector3d(v[3], v[4], v[5]));
    r.b = Eigen::Vector3d(v[0], v[1], v[2]).cwiseMax(Eigen::Vector3d(v[3], v[4], v[5]));
    if (!((r.b - r.a).minCoeff() > 0.0)) throw InputError(what + "the box is flat");
  }
  values.assign(v.begin() + static_cast<long>(geometry),
                v.begin() + static_cast<long>(geometry + value_count));
  r.falloff = v.size() > geometry + value_count ? v.back() : 0.0;
  if (r.falloff < 0.0) throw InputError(what + "the falloff must be >= 0");
  return r;
}

LambdaRegion parse_lambda_region(const std::string& text) {
  std::vector<double> values;
  LambdaRegion r{parse_region(text, 1, values), values[0]};
  if (r.lambda < 0.0) throw InputError("'" + text + "': lambda must be >= 0");
  return r;
}

double region_weight(const Region& region, const Eigen::Vector3d& p) {
  double distance = 0.0;  // outside the region; 0 inside
  if (region.shape == Region::Shape::sphere) {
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
      const double w = region_weight(region.region, V.row(i).transpose());
      lambda(i) = (1.0 - w) * lambda(i) + w * region.lambda;
    }
}

}  // namespace cubist
