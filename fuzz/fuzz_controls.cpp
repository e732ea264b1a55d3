// The control files of `cubist stylize`, each reader on every input, against a tetrahedron:
// --lambda-file (one finite lambda >= 0 per vertex), --pin (indices in range, each once, finite
// targets), --orientation-file (one rotation per vertex), --style (a bounded polyhedron of unit
// face normals at positive distances, whose support function is finite).
#include <cmath>

#include "fuzz_common.h"
#include "cubist/control_files.h"

using namespace cubist;

namespace {

Vertices tetrahedron() {
  Vertices V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return V;
}

bool is_rotation(const Eigen::Matrix3d& R) {
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         std::abs(R.determinant() - 1.0) < 1e-9;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Vertices V = tetrahedron();
  const std::string path = fuzz::input_file(data, size, ".txt");
  fuzz::expect_read_or_input_error([&] {
    const Eigen::VectorXd lambda = read_vertex_values(path, 4);
    fuzz::require(lambda.size() == 4 && lambda.allFinite() && lambda.minCoeff() >= 0.0,
                  "one lambda >= 0 per vertex");
  });
  fuzz::expect_read_or_input_error([&] {
    const PinList pins = read_pins(path, V);
    const std::vector<int>& vertices = pins.vertices;
    const Vertices& targets = pins.targets;
    fuzz::require(targets.rows() == static_cast<Eigen::Index>(vertices.size()) && targets.allFinite(),
                  "a finite target per pin");
    for (size_t k = 0; k < vertices.size(); ++k) {
      fuzz::require(vertices[k] >= 0 && vertices[k] < 4, "pins index vertices");
      for (size_t j = 0; j < k; ++j) fuzz::require(vertices[j] != vertices[k], "each vertex pinned once");
    }
  });
  fuzz::expect_read_or_input_error([&] {
    const std::vector<Eigen::Matrix3d> axes = read_orientations(path, 4);
    fuzz::require(axes.size() == 4, "one orientation per vertex");
    for (const Eigen::Matrix3d& R : axes) fuzz::require(is_rotation(R), "orientations are rotations");
  });
  fuzz::expect_read_or_input_error([&] {
    const auto style = read_style_file(path);
    fuzz::require(style != nullptr && style->faces().size() >= 4, "a bounded polyhedron");
    for (const StylePlane& face : style->faces())
      fuzz::require(
          std::abs(face.normal.norm() - 1.0) < 1e-9 && std::isfinite(face.distance) && face.distance > 0.0,
          "unit face normals at positive distances");
    for (const Eigen::Vector3d& y : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.4, 0.5)})
      fuzz::require(std::isfinite(style->support(y)), "a finite support function");
  });
  return 0;
}
