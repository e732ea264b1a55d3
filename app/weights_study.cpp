#include "weights_study.h"

#include <cstdio>
#include <filesystem>

#include "geometry/coarsen.h"
#include "cubist/energy.h"
#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "util/timer.h"
#include "geometry/vertex_geometry.h"

namespace cubist::cli {

namespace {

void run_case(const std::string& mesh, const std::string& variant, const TriangleMesh& m) {
  for (const Weights w : {Weights::cotan, Weights::clamped, Weights::intrinsic}) {
    StylizeOptions options;
    options.weights = w;
    const auto start = Clock::now();
    Stylizer s(m.V, m.F, options);
    s.run();
    const double seconds = seconds_since(start);
    const EnergyTerms e = s.energy();
    const Vertices U = s.positions();
    std::printf("%-12s %-10s %8d %7.2f%% %-9s %5d%s %10.5f %10.5f %7d %9.4f %8.2f\n", mesh.c_str(),
                variant.c_str(), static_cast<int>(m.V.rows()),
                100.0 * s.weights().negative / std::max<double>(1.0, 1.5 * static_cast<double>(m.F.rows())),
                to_string(s.weights().scheme), s.iterations(), s.converged() ? " " : "*", e.total(), e.arap,
                flipped_faces(m.V, U, m.F), cubeness(U, m.F), seconds);
    std::fflush(stdout);
  }
}

}  // namespace

void run_weights_study(const std::filesystem::path& shared, const std::vector<std::string>& names) {
  std::printf(
      "edge weight schemes on meshes with obtuse triangles, lambda 0.2, every other option its default;\n"
      "simplified: meshoptimizer to a tenth of the vertices; jittered: vertices moved in their tangent\n"
      "planes by up to 0.6 of their mean edge length (seed 1); neg: edges with a negative cotangent weight\n"
      "(of ~1.5 per face); * = iteration cap hit; flipped: faces turned over against the input\n");
  std::printf("%-12s %-10s %8s %8s %-9s %6s %10s %10s %7s %9s %8s\n", "mesh", "variant", "vertices", "neg",
              "scheme", "iters", "energy", "arap", "flipped", "cubeness", "seconds");
  for (const std::string& name : names) {
    const MeshFile file = read_mesh((shared / "meshes" / (name + ".obj")).string());
    const TriangleMesh m{file.V, file.F};
    run_case(name, "original", m);
    run_case(name, "simplified", coarsen(m.V, m.F, static_cast<int>(m.V.rows()) / 10).mesh);
    run_case(name, "jittered", jittered(m, 0.6, 1));
  }
}

}  // namespace cubist::cli
