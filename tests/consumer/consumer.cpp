// Stylizes a sample mesh through the installed API only, writes and reads it back, and checks
// that none of cubist's own build flags reached this target.
// Before any header: Eigen defines EIGEN_NO_DEBUG itself under NDEBUG.
#if defined(EIGEN_NO_DEBUG) || defined(__NO_MATH_ERRNO__) || defined(_OPENMP)
#error "cubist's private build flags leaked into a consumer"
#endif

#include <cstdio>
#include <filesystem>

#include <cubist/cubist.h>

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "consumer_blob.obj";
  const cubist::TriangleMesh blob = cubist::sample_mesh("blob", 3);
  cubist::StylizeOptions options;
  options.lambda = 0.4;
  options.threads = 1;
  const cubist::StylizeResult result = cubist::stylize(blob.V, blob.F, options);
  // Mean |n|_1 over the faces: 1 where every face is axis-aligned, about 1.5 on a sphere.
  const double rest_cubeness = cubist::evaluate_energy(blob.V, blob.F, blob.V, options.lambda).cubeness;
  const double cubeness = cubist::evaluate_energy(blob.V, blob.F, result.U, options.lambda).cubeness;

  cubist::Stylizer stylizer(blob.V, blob.F, options);
  stylizer.run();
  const bool same = stylizer.positions() == result.U;

  cubist::write_mesh(out.string(), cubist::make_mesh_file(blob.V, blob.F), result.U);
  const cubist::MeshFile back = cubist::read_mesh(out.string());
  std::printf(
      "cubist %s: %d vertices, %zu iterations, converged %d, energy %.6f, cubeness %.4f -> %.4f, "
      "read back %d vertices, Stylizer and stylize() agree: %d\n",
      CUBIST_VERSION_STRING, static_cast<int>(blob.V.rows()), result.history.size(), result.converged,
      result.energy.total(), rest_cubeness, cubeness, static_cast<int>(back.V.rows()), same);
  const bool ok = result.converged && result.U.allFinite() && cubeness < rest_cubeness - 0.1 &&
                  back.V.rows() == blob.V.rows() && same;
  return ok ? 0 : 1;
}
