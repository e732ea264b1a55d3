// The Vulkan path against the CPU reference, on whatever Vulkan device there is (Mesa's lavapipe
// in CI). Outside CI the suite skips with a message when there is no device; in CI (CI set in the
// environment) a missing device is a failure, so the GPU tests cannot silently not run.
#include <cstdlib>
#include <memory>
#include <random>

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include "skip.h"

#include "geometry/cotmatrix.h"
#include "cubist/energy.h"
#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "layout.h"
#include "util/svd3.h"
#include "svd_test.spv.h"
#include "test_files.h"
#include "geometry/vertex_geometry.h"
#include "vulkan_device.h"
#include "vulkan_backend.h"
#include "vulkan_error.h"
#include "vulkan_kernel.h"

using namespace cubist;
using cubist::testing::device;

namespace {

struct Mesh {
  std::string name;
  Vertices V;
  Faces F;
};

// A shared mesh by name, or cubist's own blob when ../shared is absent.
Mesh mesh_or_blob(const std::string& name) {
  const auto shared = cubist::testing::shared_dir();
  if (!shared.empty()) {
    const MeshFile m = read_mesh((shared / "meshes" / (name + ".obj")).string());
    return {name, m.V, m.F};
  }
  const TriangleMesh b = bumpy_sphere(20);  // bumps at many scales, as a scanned mesh has
  return {"bumpy", b.V, b.F};
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> gauss;
  return Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized().toRotationMatrix();
}

double diagonal(const Vertices& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

}  // namespace

TEST_CASE("the GLSL SVD agrees with the CPU SVD on the hard matrices") {
  const auto context = device();
  if (!context) return;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<Eigen::Matrix3d> A;
  for (int k = 0; k < 256; ++k) {  // random
    Eigen::Matrix3d M;
    for (int e = 0; e < 9; ++e) M.data()[e] = uniform(rng);
    A.push_back(M);
  }
  auto shaped = [&](double s0, double s1, double s2) {
    return Eigen::Matrix3d(random_rotation(rng) * Eigen::Vector3d(s0, s1, s2).asDiagonal() *
                           random_rotation(rng).transpose());
  };
  for (int k = 0; k < 64; ++k) {
    A.push_back(shaped(2.0, 0.0, 0.0));         // rank 1
    A.push_back(shaped(3.0, 1.5, 0.0));         // rank 2
    A.push_back(shaped(2.0, 2.0, 0.5));         // repeated
    A.push_back(shaped(3.0, 2.0, -1.0));        // reflection
    A.push_back(1e-8 * shaped(1.0, 0.6, 0.2));  // tiny
  }
  A.push_back(Eigen::Matrix3d::Zero());
  A.push_back(Eigen::Matrix3d::Identity());

  const uint32_t count = static_cast<uint32_t>(A.size());
  std::vector<gpu::vec4> input(3 * A.size());
  for (size_t k = 0; k < A.size(); ++k)
    for (int r = 0; r < 3; ++r)
      input[3 * k + r] = {float(A[k](r, 0)), float(A[k](r, 1)), float(A[k](r, 2)), 0.0f};
  vk::Buffer in(*context, input.size() * sizeof(gpu::vec4), vk::MemoryUse::device);
  vk::Buffer out(*context, 10 * A.size() * sizeof(gpu::vec4), vk::MemoryUse::device);
  vk::write_buffer(*context, in, input.data(), input.size() * sizeof(gpu::vec4));
  vk::BufferSet set(*context, 2);
  set.bind(0, in);
  set.bind(1, out);
  const vk::Kernel kernel(*context, std::span<const uint32_t>(svd_test_spirv), set, sizeof(uint32_t));
  vk::run_once(*context, [&](VkCommandBuffer commands) {
    kernel.record(commands, set, &count, (count + gpu::kWorkgroupSize - 1) / gpu::kWorkgroupSize);
  });
  std::vector<gpu::vec4> result(10 * A.size());
  vk::read_buffer(*context, out, result.data(), result.size() * sizeof(gpu::vec4));

  auto matrix = [&](size_t base) {
    Eigen::Matrix3d M;
    for (int r = 0; r < 3; ++r) M.row(r) << result[base + r].x, result[base + r].y, result[base + r].z;
    return M;
  };
  for (size_t k = 0; k < A.size(); ++k) {
    CAPTURE(k);
    const Eigen::Matrix3d& M = A[k];
    const double scale = std::max(M.cwiseAbs().maxCoeff(), 1e-30);
    const Eigen::Matrix3d U = matrix(10 * k), V = matrix(10 * k + 3), R = matrix(10 * k + 7);
    const Eigen::Vector3d sigma(result[10 * k + 6].x, result[10 * k + 6].y, result[10 * k + 6].z);
    const svd3::Decomposition cpu = svd3::svd(M);
    for (int i = 0; i < 3; ++i) CHECK(std::abs(sigma(i) - cpu.sigma(i)) < 2e-6 * scale);
    CHECK((U * sigma.asDiagonal() * V.transpose() - M).cwiseAbs().maxCoeff() < 4e-6 * scale);
    CHECK((U.transpose() * U - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 2e-6);
    CHECK((V.transpose() * V - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 2e-6);
    CHECK(R.determinant() == doctest::Approx(1.0).epsilon(1e-5));
    // Where the rotation is well defined (singular values apart), it is the CPU's.
    const double gap = std::min(cpu.sigma(0) - cpu.sigma(1), cpu.sigma(1) + cpu.sigma(2));
    if (gap > 0.05 * scale) CHECK((R - svd3::closest_rotation(M)).cwiseAbs().maxCoeff() < 1e-4);
  }
}

TEST_CASE("one local step on the GPU agrees with the CPU: S_pre, rotations, right-hand side") {
  const auto context = device();
  if (!context) return;
  const Mesh m = mesh_or_blob("spot");
  StylizeOptions options = StylizeOptions::plain();
  options.max_iterations = 10;
  Stylizer warm(m.V, m.F, options);
  warm.run();  // a deformed U to evaluate at
  const Vertices& V = warm.normalised_rest();
  const Vertices& U = warm.normalised_positions();
  const FaceWeights C = cotangent_weights(V, m.F);
  const LocalStepData data =
      local_step_data(V, m.F, cotangent_laplacian(static_cast<int>(V.rows()), m.F, C), 0.2);
  const RhsGather rhs = rhs_gather(V, m.F, C);
  const AdmmParameters admm;
  const StepInput input{data, rhs, admm};
  auto cpu = make_cpu_backend(input);
  vk::VulkanBackend gpu(input, context);
  Vertices b_cpu(V.rows(), 3), b_gpu(V.rows(), 3);
  const LocalStepSums cpu_sums = cpu->run(U, b_cpu);
  const LocalStepSums gpu_sums = gpu.run(U, b_gpu);

  const std::vector<Eigen::Matrix3d> S = gpu.covariances();
  const std::vector<Eigen::Matrix3d> R_cpu = cpu->rotations(), R_gpu = gpu.rotations();
  // Every vertex: a rotation is determined to float's accuracy over the gap between S_pre's
  // singular values (the sensitivity of the polar factor), so the two agree to that, and where
  // the gap closes (R not unique) they are held to the ADMM objective they reach instead.
  double worst_rotation = 0.0, worst_objective = 0.0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const int v = static_cast<int>(i);
    const Eigen::Matrix3d S_cpu = gather_covariance(data.edges, v, U).S;
    const double scale = S_cpu.cwiseAbs().maxCoeff();
    CHECK((S[i] - S_cpu).cwiseAbs().maxCoeff() <= 1e-5 * scale);
    const Eigen::Vector3d sigma = svd3::svd(S_cpu).sigma;
    const double gap = std::min(sigma(0) - sigma(1), sigma(1) + sigma(2)) / std::max(sigma(0), 1e-300);
    worst_rotation =
        std::max(worst_rotation, (R_gpu[i] - R_cpu[i]).cwiseAbs().maxCoeff() * std::min(gap, 1.0));
    auto objective = [&](const Eigen::Matrix3d& R) {
      return -(R * S_cpu).trace() + style_energy(data, v, R);
    };
    worst_objective = std::max(worst_objective, std::abs(objective(R_gpu[i]) - objective(R_cpu[i])) /
                                                    (S_cpu.norm() + data.style_weight(i)));
  }
  MESSAGE(m.name << ": over all " << V.rows() << " vertices, rotations within " << worst_rotation
                 << " / gap, ADMM objectives within " << worst_objective << " relative");
  CHECK(worst_rotation < 1e-4);   // measured on lavapipe (spot): 3.1e-5
  CHECK(worst_objective < 2e-5);  // 7.2e-6
  CHECK(gpu_sums.arap == doctest::Approx(cpu_sums.arap).epsilon(1e-3));
  CHECK(gpu_sums.style_term == doctest::Approx(cpu_sums.style_term).epsilon(1e-3));

  // The right-hand side for the same (CPU) rotations.
  Vertices b_from_cpu_rotations(V.rows(), 3);
  gpu.rhs_for(R_cpu, b_from_cpu_rotations);
  CHECK((b_from_cpu_rotations - b_cpu).cwiseAbs().maxCoeff() <= 1e-5 * b_cpu.cwiseAbs().maxCoeff());
}

TEST_CASE("whole runs on spot, bunny and rockerArm: the GPU ends where the CPU does") {
  const auto context = device();
  if (!context) return;
  const bool have_shared = !cubist::testing::shared_dir().empty();
  for (const char* name : {"spot", "bunny", "rockerArm"}) {
    const Mesh m = mesh_or_blob(name);
    CAPTURE(m.name);
    // DESIGN's iteration to 2e-3 of the diagonal (two CPU runs of rockerArm, the same but for the
    // vertices' order and so for rounding, stop 4.8e-4 apart); the accelerated default, run to reldV < 1e-4,
    // to its energy and cubeness (the same stylization) and 1e-2 of the diagonal: where it stops
    // depends on which extrapolated steps float and double keep, and a slowly turning shape stops
    // a little more or less turned (at the default 1e-3, rockerArm's two runs stopped 70 and 123
    // iterations in, 2.9e-2 of the diagonal apart; at 1e-4, 4.1e-3).
    for (const bool plain : {true, false}) {
      CAPTURE(plain);
      StylizeOptions options = plain ? StylizeOptions::plain() : StylizeOptions{};
      if (!plain) options.tolerance = 1e-4;
      const StylizeResult cpu = stylize(m.V, m.F, options);
      const StylizeResult gpu = stylize(m.V, m.F, options, vk::vulkan_backend(context));
      CHECK(gpu.converged);
      const double difference = (gpu.U - cpu.U).cwiseAbs().maxCoeff() / diagonal(m.V);
      MESSAGE(m.name << std::string(plain ? ", plain" : ", accelerated") << ": energy cpu "
                     << cpu.energy.total() << " gpu " << gpu.energy.total() << ", " << cpu.history.size()
                     << " vs " << gpu.history.size() << " iterations, largest position difference "
                     << difference << " of the diagonal");
      // Measured on lavapipe: within 1.3e-5 (plain) and 6.5e-5 (accelerated) relative.
      CHECK(gpu.energy.total() == doctest::Approx(cpu.energy.total()).epsilon(plain ? 1e-4 : 5e-4));
      CHECK(std::abs(cubeness(gpu.U, m.F) - cubeness(cpu.U, m.F)) < 0.005);
      CHECK(difference < (plain ? 2e-3 : 1e-2));
    }
    if (!have_shared) break;  // the bumpy sphere stands in for all three
  }
}

TEST_CASE("a full run raises no validation-layer message of severity error") {
  const auto context = device(true);
  if (!context) return;
  const TriangleMesh m = blob(3);
  Stylizer stylizer(m.V, m.F, StylizeOptions{}, vk::vulkan_backend(context));
  stylizer.run();
  stylizer.set_lambda(0.5);  // exercises the weight upload
  for (int k = 0; k < 3; ++k) stylizer.step();
  CHECK(stylizer.rotations().size() == static_cast<size_t>(m.V.rows()));
  CHECK(context->validation_errors() == 0);
}

TEST_CASE("the command line: --backend vulkan without a driver fails clearly, auto falls back") {
  cubist::testing::TempDir dir;
  const std::string sample = dir.file("s.obj"), out = dir.file("o.obj");
  REQUIRE(cubist::testing::run_cubist("generate sphere --detail 2 -o '" + sample + "'").exit_code == 0);
  const std::string no_driver = "VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json ";
  const std::string command = std::string("'") + CUBIST_EXE + "' stylize '" + sample + "' -o '" + out + "'";
  auto run = [](const std::string& line) {
    FILE* pipe = popen((line + " 2>&1").c_str(), "r");
    std::string text;
    char buffer[4096];
    while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
    const int status = pclose(pipe);
    return std::make_pair(WEXITSTATUS(status), text);
  };
  const auto [refused, message] = run(no_driver + command + " --backend vulkan");
  CAPTURE(message);
  CHECK(refused != 0);
  CHECK(message.find("--backend vulkan: ") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
  const auto [fallback, note] = run(no_driver + command + " --backend auto");
  CAPTURE(note);
  CHECK(fallback == 0);
  CHECK(std::filesystem::exists(out));
}

TEST_CASE("the command line: auto starts no Vulkan for a small mesh, vulkan does") {
  cubist::testing::TempDir dir;
  const std::string sample = dir.file("s.obj"), out = dir.file("o.obj");
  REQUIRE(cubist::testing::run_cubist("generate sphere --detail 2 -o '" + sample + "'").exit_code == 0);
  // The loader's own log shows whether a process started Vulkan at all.
  const std::string command = std::string("VK_LOADER_DEBUG=all '") + CUBIST_EXE + "' stylize '" + sample +
                              "' -o '" + out + "' -q";
  const std::string with_vulkan = cubist::testing::run_command(command + " --backend vulkan").output;
  if (with_vulkan.find("Vulkan Loader") == std::string::npos) {
    CUBIST_SKIP("this Vulkan loader prints nothing under VK_LOADER_DEBUG=all");
    return;
  }
  const std::string with_auto = cubist::testing::run_command(command + " --backend auto").output;
  CAPTURE(with_auto);
  CHECK(with_auto.empty());
}

TEST_CASE("the GPU follows a turned, weighted cube and pins as the CPU does") {
  const auto context = device();
  if (!context) return;
  const TriangleMesh m = blob(3);
  StylizeOptions options = StylizeOptions::plain();
  options.style.axes = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  options.style.weights = Eigen::Vector3d(1.0, 0.5, 1.5);
  Stylizer cpu(m.V, m.F, options), gpu(m.V, m.F, options, vk::vulkan_backend(context));
  Vertices targets(1, 3);
  targets << m.V.row(11) * 1.1;
  cpu.set_pins({11}, targets);
  gpu.set_pins({11}, targets);
  cpu.run();
  gpu.run();
  const double difference = (gpu.positions() - cpu.positions()).cwiseAbs().maxCoeff() / diagonal(m.V);
  MESSAGE("turned cube: energy cpu " << cpu.energy().total() << " gpu " << gpu.energy().total()
                                     << ", position difference " << difference << " of the diagonal");
  CHECK(gpu.energy().total() == doctest::Approx(cpu.energy().total()).epsilon(5e-3));
  CHECK(difference < 1e-3);
  CHECK(gpu.positions().row(11) == targets.row(0));
}

TEST_CASE("polyhedral styles on the GPU agree with the CPU, turned and with local lambda") {
  const auto context = device();
  if (!context) return;
  const TriangleMesh m = blob(3);
  for (const std::string name : {"octahedron", "dodecahedron"}) {
    CAPTURE(name);
    StylizeOptions options = StylizeOptions::plain();
    options.lambda = 0.4;
    options.style.polyhedron = named_style(name);
    options.style.axes = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 0, 1).normalized()).toRotationMatrix();
    Stylizer cpu(m.V, m.F, options), gpu(m.V, m.F, options, vk::vulkan_backend(context));
    Eigen::VectorXd lambda = Eigen::VectorXd::Constant(m.V.rows(), 0.4);
    for (Eigen::Index i = 0; i < m.V.rows(); ++i)
      if (m.V(i, 0) < 0.0) lambda(i) = 0.0;  // half the shape keeps its form: prox at t = 0
    cpu.set_lambda(lambda);
    gpu.set_lambda(lambda);
    cpu.run();
    gpu.run();
    const double difference = (gpu.positions() - cpu.positions()).cwiseAbs().maxCoeff() / diagonal(m.V);
    MESSAGE(name << ": energy cpu " << cpu.energy().total() << " gpu " << gpu.energy().total() << " after "
                 << cpu.history().size() << " / " << gpu.history().size()
                 << " iterations, position difference " << difference << " of the diagonal");
    CHECK(gpu.energy().total() == doctest::Approx(cpu.energy().total()).epsilon(5e-3));
    CHECK(gpu.history().back().style_term == doctest::Approx(cpu.history().back().style_term).epsilon(5e-3));
    CHECK(difference < 1e-3);
  }
}

TEST_CASE("local orientations on the GPU agree with the CPU") {
  const auto context = device();
  if (!context) return;
  const TriangleMesh m = blob(3);
  std::vector<Eigen::Matrix3d> axes(m.V.rows());
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    axes[i] = Eigen::AngleAxisd(0.8 * m.V(i, 2), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const StylizeOptions options = StylizeOptions::plain();
  Stylizer cpu(m.V, m.F, options), gpu(m.V, m.F, options, vk::vulkan_backend(context));
  cpu.set_vertex_axes(axes);
  gpu.set_vertex_axes(axes);
  cpu.run();
  gpu.run();
  const double difference = (gpu.positions() - cpu.positions()).cwiseAbs().maxCoeff() / diagonal(m.V);
  MESSAGE("twisted cube axes: energy cpu " << cpu.energy().total() << " gpu " << gpu.energy().total()
                                           << ", position difference " << difference);
  CHECK(gpu.energy().total() == doctest::Approx(cpu.energy().total()).epsilon(5e-3));
  CHECK(difference < 1e-3);
}

TEST_CASE("meshes past the binding limit run in chunks, the same bit for bit as in one dispatch") {
  const TriangleMesh m = bumpy_sphere(24);  // 3458 vertices, about 40k edge terms of 32 bytes
  std::vector<Vertices> results;
  std::vector<double> energies;
  for (const char* limit : {"", "65536"}) {
    CAPTURE(limit);
    if (*limit) setenv("CUBIST_VK_MAX_STORAGE_RANGE", limit, 1);
    const auto context = device(true);  // validation: every window within the limit
    unsetenv("CUBIST_VK_MAX_STORAGE_RANGE");
    if (!context) return;
    if (*limit) {
      CHECK(context->info().max_storage_buffer_range == 65536);
      const Vertices V = normalising_frame(m.V, m.F).to_normalised(m.V);
      const FaceWeights C = cotangent_weights(V, m.F);
      const LocalStepData data =
          local_step_data(V, m.F, cotangent_laplacian(static_cast<int>(V.rows()), m.F, C), 0.2);
      const RhsGather rhs = rhs_gather(V, m.F, C);
      const AdmmParameters admm;
      const vk::VulkanBackend split(StepInput{data, rhs, admm}, context);
      MESSAGE("a 64 KiB binding limit: " << split.dispatch_chunks() << " dispatches a local step");
      CHECK(split.dispatch_chunks() > 10);
    }
    StylizeOptions options = StylizeOptions::plain();
    options.max_iterations = 30;
    Stylizer gpu(m.V, m.F, options, vk::vulkan_backend(context));
    gpu.run();
    results.push_back(gpu.positions());
    energies.push_back(gpu.energy().total());
    CHECK(context->validation_errors() == 0);
  }
  CHECK(results[0] == results[1]);  // each vertex's arithmetic does not depend on its dispatch
  const StylizeResult cpu = stylize(m.V, m.F, [] {
    StylizeOptions o = StylizeOptions::plain();
    o.max_iterations = 30;
    return o;
  }());
  const double difference = (results[1] - cpu.U).cwiseAbs().maxCoeff() / diagonal(m.V);
  MESSAGE("chunked: energy " << energies[1] << " against the CPU's " << cpu.energy.total()
                             << ", positions within " << difference << " of the diagonal");
  CHECK(energies[1] == doctest::Approx(cpu.energy.total()).epsilon(5e-3));
  CHECK(difference < 1e-3);
}
