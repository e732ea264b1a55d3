// `cubist bench --backend vulkan`: the CPU against a Vulkan device, iteration for iteration.
#include <algorithm>
#include <cstdio>

#include "backend_choice.h"
#include "bench_sections.h"
#include "cubist/mesh_io.h"
#include "cubist/stylizer.h"
#include "util/timer.h"

namespace cubist::cli {

namespace {

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

struct StepTimes {
  double local_ms = 0.0, transfer_ms = 0.0, global_ms = 0.0;  // medians over iterations
  double setup_s = 0.0;
};

// A fixed number of iterations (no stopping test), so both backends do the same work.
StepTimes time_steps(const TriangleMesh& m, int iterations, const BackendFactory& backend) {
  StylizeOptions options = StylizeOptions::plain();  // the same work per iteration on both backends
  options.max_iterations = iterations;
  options.tolerance = 0.0;
  const auto start = Clock::now();
  Stylizer stylizer(m.V, m.F, options, backend);
  StepTimes t;
  t.setup_s = seconds_since(start);
  stylizer.run();
  std::vector<double> local, transfer, global;
  for (const IterationRecord& r : stylizer.history()) {
    local.push_back(r.local_ms);
    transfer.push_back(r.transfer_ms);
    global.push_back(r.global_ms);
  }
  t.local_ms = median(local);
  t.transfer_ms = median(transfer);
  t.global_ms = median(global);
  return t;
}

// CPU against the chosen Vulkan device, per iteration: local step (with the right-hand side),
// the transfers inside it, and the CPU solve.
void compare_backends(const std::string& name, const TriangleMesh& m, int iterations,
                      const BackendChoice& vulkan, nlohmann::json& rows) {
  const StepTimes cpu = time_steps(m, iterations, BackendFactory{});
  std::printf("%-22s %9lld %11.3f", name.c_str(), static_cast<long long>(m.V.rows()), cpu.local_ms);
  std::fflush(stdout);
  nlohmann::json row = {{"mesh", name},
                        {"vertices", m.V.rows()},
                        {"cpu_local_ms", cpu.local_ms},
                        {"cpu_global_ms", cpu.global_ms}};
  try {
    const StepTimes gpu = time_steps(m, iterations, vulkan.factory);
    std::printf(" %11.3f %11.3f %10.3f %10.3f %8.2f\n", gpu.local_ms, gpu.transfer_ms, cpu.global_ms,
                gpu.global_ms, gpu.local_ms / cpu.local_ms);
    row.update({{"vulkan_local_ms", gpu.local_ms},
                {"vulkan_transfer_ms", gpu.transfer_ms},
                {"vulkan_global_ms", gpu.global_ms}});
  } catch (const std::exception& e) {  // a mesh too large for the device, say
    std::printf("  vulkan: %s\n", e.what());
    row["vulkan_error"] = e.what();
  }
  rows.push_back(row);
}

}  // namespace

void run_backend_section(BenchRun& bench) {
  const BenchArgs& args = bench.args;
  const BackendChoice vulkan = choose_backend(args.backend, kAutoGpuMinVertices);  // the meshes of every size
  std::printf(
      "\nper iteration, medians of %d iterations at lambda 0.2; vulkan on %s; local "
      "includes the right-hand side and, for vulkan, the transfers\n",
      args.scaling_max_iterations, vulkan.name.c_str());
  std::printf("%-22s %9s %11s %11s %11s %10s %10s %8s\n", "mesh", "vertices", "cpu_local", "vk_local",
              "vk_transfer", "cpu_global", "vk_global", "vk/cpu");
  for (const auto& entry : bench.reference) {
    const std::string name = entry.at("mesh");
    if (entry.at("lambda") != 0.2 || !bench.selected(name)) continue;
    const MeshFile mesh = read_mesh(bench.mesh_path(name));
    compare_backends(name, TriangleMesh{mesh.V, mesh.F}, args.scaling_max_iterations, vulkan, bench.rows);
  }
  bench.for_each_subdivision(args.scaling_levels, [&](const TriangleMesh& m, const std::string& name, int) {
    compare_backends(name, m, args.scaling_max_iterations, vulkan, bench.rows);
  });
}

}  // namespace cubist::cli
