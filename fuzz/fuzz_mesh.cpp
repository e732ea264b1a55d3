// The mesh reader of one format (CUBIST_FUZZ_EXTENSION): a file it accepts has finite positions,
// polygons of >= 3 corners that index existing vertices, their fan triangulation, and reads back
// unchanged once written in its own format.
#include <filesystem>

#include "cubist/mesh_io.h"
#include "fuzz_common.h"
#include "io/gltf_io.h"

using namespace cubist;

namespace {

void check_mesh(const MeshFile& mesh) {
  const Eigen::Index n = mesh.V.rows();
  fuzz::require(mesh.V.allFinite(), "finite positions");
  fuzz::require(!mesh.polygon_offsets.empty() && mesh.polygon_offsets.front() == 0, "offsets start at 0");
  fuzz::require(mesh.polygon_offsets.back() == static_cast<int>(mesh.polygon_corners.size()),
                "offsets end at the corners");
  Eigen::Index triangles = 0;
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    const int corners = mesh.polygon_offsets[p + 1] - mesh.polygon_offsets[p];
    fuzz::require(corners >= 3, "polygons of >= 3 corners");
    triangles += corners - 2;
  }
  for (const int v : mesh.polygon_corners) fuzz::require(v >= 0 && v < n, "corners index vertices");
  fuzz::require(mesh.F.rows() == triangles && mesh.F.rows() > 0, "the fan triangulation of every polygon");
  fuzz::require(mesh.F.minCoeff() >= 0 && mesh.F.maxCoeff() < n, "triangles index vertices");
}

// A glTF holds float positions in each primitive's own frame: what it wrote reads back within a
// float's rounding there, stretched at most by the condition of the node transform undone.
void check_positions_read_back(const MeshFile& mesh, const MeshFile& again) {
  if (!mesh.gltf) {
    fuzz::require(again.V == mesh.V, "positions read back bit for bit");
    return;
  }
  fuzz::require(again.V.rows() == mesh.V.rows(), "as many positions read back");
  for (const GltfSpan& span : mesh.gltf->spans) {
    const Eigen::Matrix4d local = span.world.inverse();
    const auto frame = [&](const Vertices& V, int i) {
      return (local * V.row(span.first_vertex + i).transpose().homogeneous()).hnormalized().eval();
    };
    // Rounding is relative to the sizes undoing the transform goes through: the positions in
    // both frames and the translation taken off them.
    double extent = 1e-30;
    for (int i = 0; i < span.count; ++i)
      extent = std::max(
          {extent, frame(mesh.V, i).lpNorm<Eigen::Infinity>(),
           local.topLeftCorner<3, 3>().norm() * mesh.V.row(span.first_vertex + i).lpNorm<Eigen::Infinity>() +
               local.col(3).head<3>().lpNorm<Eigen::Infinity>()});
    const double allowed = 1e-6 * transform_condition(span.world) * extent;
    for (int i = 0; i < span.count; ++i)
      fuzz::require((frame(mesh.V, i) - frame(again.V, i)).lpNorm<Eigen::Infinity>() <= allowed,
                    "glTF positions read back within float rounding");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::input_file(data, size, CUBIST_FUZZ_EXTENSION);
  fuzz::expect_read_or_input_error([&] {
    const MeshFile mesh = read_mesh(path);
    check_mesh(mesh);
    const std::string copy = path + ".copy" CUBIST_FUZZ_EXTENSION;
    write_mesh(copy, mesh, mesh.V);
    MeshFile again;
    try {
      again = read_mesh(copy);
    } catch (const InputError& e) {
      std::fprintf(stderr, "cubist fuzz: %s\n", e.what());
      fuzz::broken_promise("what it wrote reads back");
    }
    std::filesystem::remove(copy);
    std::filesystem::remove(path + ".copy.bin");  // a .gltf's buffer
    check_positions_read_back(mesh, again);
    fuzz::require(
        again.polygon_offsets == mesh.polygon_offsets && again.polygon_corners == mesh.polygon_corners,
        "polygons read back unchanged");
  });
  return 0;
}
