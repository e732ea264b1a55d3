// `cubist bench`: the stylizer on the shared meshes against the authors' published runs, and on
// subdivided meshes for scaling. Figures, not pass/fail: the machines are shared and noisy.
#include <omp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "bench_sections.h"
#include "cubist/energy.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "cubist/subdivide.h"
#include "util/timer.h"
#include "geometry/vertex_geometry.h"
#include "solve_study.h"
#include "weights_study.h"

namespace cubist::cli {

namespace {

struct Row {
  std::string mesh;
  int vertices = 0, iterations = 0;
  bool converged = false;
  double total_s = 0.0, setup_s = 0.0, local_ms = 0.0, global_ms = 0.0, energy = 0.0;
  double authors_s = 0.0, authors_energy = 0.0;
  int authors_iterations = 0;
};

// Iterations, convergence and mean step times of a finished run.
void record_run(const Stylizer& s, Row& row) {
  row.iterations = s.iterations();
  row.converged = s.converged();
  for (const IterationRecord& r : s.history()) {
    row.local_ms += r.local_ms;
    row.global_ms += r.global_ms;
  }
  if (s.iterations() > 0) {
    row.local_ms /= s.iterations();
    row.global_ms /= s.iterations();
  }
}

// Times what the authors' wall_s times: read, precompute, iterate, write the result.
Row run_shared(const std::string& path, const std::string& name, double lambda) {
  Row row;
  row.mesh = name;
  const std::string out =
      (std::filesystem::temp_directory_path() / ("cubist-bench-" + name + ".obj")).string();
  const auto start = Clock::now();
  const MeshFile mesh = read_mesh(path);
  StylizeOptions options;
  options.lambda = lambda;
  const auto setup_start = Clock::now();
  Stylizer stylizer(mesh.V, mesh.F, options);
  row.setup_s = seconds_since(setup_start);
  stylizer.run();
  write_mesh(out, mesh, stylizer.positions());
  row.total_s = seconds_since(start);
  std::filesystem::remove(out);
  row.vertices = static_cast<int>(mesh.V.rows());
  record_run(stylizer, row);
  // With the paper's cotangent weights, as the authors' energies are evaluated (the run itself
  // uses clamped ones where a mesh has negative weights).
  const Frame frame = normalising_frame(mesh.V, mesh.F);
  row.energy =
      evaluate_energy(frame.to_normalised(mesh.V), mesh.F, frame.to_normalised(stylizer.positions()), lambda)
          .energy();
  return row;
}

Row run_scaling(const TriangleMesh& m, const std::string& name, int max_iterations) {
  Row row;
  row.mesh = name;
  row.vertices = static_cast<int>(m.V.rows());
  StylizeOptions options;
  options.max_iterations = max_iterations;
  const auto start = Clock::now();
  Stylizer stylizer(m.V, m.F, options);
  row.setup_s = seconds_since(start);
  stylizer.run();
  row.total_s = seconds_since(start);
  record_run(stylizer, row);
  row.energy = stylizer.energy().total();
  return row;
}

void print_header() {
  std::printf("%-22s %8s %6s %9s %8s %9s %9s %11s | %7s %8s %11s %7s %7s\n", "mesh", "vertices", "iters",
              "total_s", "setup_s", "local_ms", "global_ms", "energy", "a_iters", "a_wall_s", "a_energy",
              "speedup", "per_it");
}

void print_row(const Row& r) {
  std::printf("%-22s %8d %5d%s %9.3f %8.3f %9.3f %9.3f %11.6g", r.mesh.c_str(), r.vertices, r.iterations,
              r.converged ? " " : "*", r.total_s, r.setup_s, r.local_ms, r.global_ms, r.energy);
  if (r.authors_s > 0.0)
    std::printf(" | %7d %8.3f %11.6g %6.1fx %6.1fx\n", r.authors_iterations, r.authors_s, r.authors_energy,
                r.authors_s / r.total_s, (r.authors_s / r.authors_iterations) / (r.total_s / r.iterations));
  else
    std::printf(" |\n");
  std::fflush(stdout);
}

struct IdleRun {
  std::string path, name;
  double lambda, total_s;
};

// The shared meshes again with one ordinary busy loop per core running beside them (a user's
// machine at work): the time against the idle run's, where a fair share of the cores is 2x.
void compare_under_load(const std::vector<IdleRun>& idle, nlohmann::json& rows) {
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  std::vector<pid_t> loops;
  char sh[] = "sh", dash_c[] = "-c", loop[] = "while :; do :; done";
  char* argv[] = {sh, dash_c, loop, nullptr};
  for (long k = 0; k < cores; ++k) {
    pid_t pid = 0;
    if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv, environ) == 0) loops.push_back(pid);
  }
  std::printf("\nbeside %zu busy loops (one per core): total_s loaded, and loaded / idle\n", loops.size());
  for (const IdleRun& run : idle) {
    const Row loaded = run_shared(run.path, run.name, run.lambda);
    std::printf("%-22s %9.3f %6.2fx\n", run.name.c_str(), loaded.total_s, loaded.total_s / run.total_s);
    std::fflush(stdout);
    rows.push_back({{"mesh", run.name}, {"loaded_total_s", loaded.total_s}, {"idle_total_s", run.total_s}});
  }
  for (pid_t pid : loops) kill(pid, SIGKILL);
  for (pid_t pid : loops) waitpid(pid, nullptr, 0);
}

nlohmann::json row_json(const Row& r) {
  return {{"mesh", r.mesh},
          {"vertices", r.vertices},
          {"iterations", r.iterations},
          {"converged", r.converged},
          {"total_s", r.total_s},
          {"setup_s", r.setup_s},
          {"local_ms", r.local_ms},
          {"global_ms", r.global_ms},
          {"energy", r.energy},
          {"authors_wall_s", r.authors_s},
          {"authors_energy", r.authors_energy},
          {"authors_iterations", r.authors_iterations}};
}
}  // namespace

bool BenchRun::selected(const std::string& name) const {
  return args.meshes.empty() || std::find(args.meshes.begin(), args.meshes.end(), name) != args.meshes.end();
}

void BenchRun::for_each_subdivision(
    std::vector<int> levels,
    const std::function<void(const TriangleMesh&, const std::string&, int)>& run) const {
  if (levels.empty()) return;
  std::sort(levels.begin(), levels.end());
  const MeshFile mesh = read_mesh(mesh_path(args.scaling_mesh));
  TriangleMesh m{mesh.V, mesh.F};
  int done = 0;
  for (int level : levels) {
    for (; done < level; ++done) m = subdivide_midpoint(m.V, m.F);
    run(m, args.scaling_mesh + "/sub" + std::to_string(level), level);
  }
}

namespace {

// The shared meshes at the authors' lambdas, against their runs; returns the idle times for
// --load.
std::vector<IdleRun> run_shared_section(BenchRun& bench) {
  std::printf(
      "cubist bench: %d threads; lambda 0.2, tol 1e-3 unless named; * = iteration cap hit\n"
      "total_s: read + setup + iterations + write (as the authors' wall_s); energy by "
      "`cubist energy`'s evaluator;\nspeedup: a_wall_s / total_s; per_it: the same per "
      "iteration; a_*: the authors' run (shared/reference)\n",
      omp_get_max_threads());
  print_header();
  std::vector<IdleRun> idle;
  for (const auto& entry : bench.reference) {
    const std::string name = entry.at("mesh");
    const double lambda = entry.at("lambda");
    if (!bench.selected(name)) continue;
    Row row = run_shared(bench.mesh_path(name), lambda == 0.2 ? name : name + "@" + entry.at("lambda").dump(),
                         lambda);
    row.authors_s = entry.at("wall_s");
    row.authors_energy = entry.at("eval").at("energy");
    row.authors_iterations = entry.at("iterations");
    print_row(row);
    bench.rows.push_back(row_json(row));
    idle.push_back({bench.mesh_path(name), row.mesh, lambda, row.total_s});
  }
  return idle;
}

}  // namespace

int run_bench(const BenchArgs& args) {
  if (args.threads > 0) omp_set_num_threads(args.threads);
  const std::filesystem::path shared = args.shared_dir.empty() ? std::filesystem::path(CUBIST_SHARED_DIR)
                                                               : std::filesystem::path(args.shared_dir);
  BenchRun bench{args, shared, nlohmann::json(), nlohmann::json::array()};
  const std::filesystem::path reference_path = bench.shared / "reference" / "reference.json";
  std::ifstream in(reference_path);
  if (!in) throw InputError(reference_path.string() + ": cannot open (pass --shared DIR)");
  bench.reference = nlohmann::json::parse(in, nullptr, false);
  if (bench.reference.is_discarded()) throw InputError(reference_path.string() + ": not valid JSON");

  if (args.weights_study) {
    std::vector<std::string> names = args.meshes;
    for (const auto& entry : bench.reference)
      if (args.meshes.empty() && std::find(names.begin(), names.end(), entry.at("mesh")) == names.end())
        names.push_back(entry.at("mesh"));
    run_weights_study(bench.shared, names);
    return 0;
  }
  if (args.solve_study) {
    const MeshFile mesh = read_mesh(bench.mesh_path(args.scaling_mesh));
    run_solve_study(TriangleMesh{mesh.V, mesh.F}, args.scaling_mesh, args.scaling_levels);
    return 0;
  }
  const std::vector<IdleRun> idle = run_shared_section(bench);
  if (args.load) compare_under_load(idle, bench.rows);
  bench.for_each_subdivision(args.scaling_levels, [&](const TriangleMesh& m, const std::string& name, int) {
    const Row row = run_scaling(m, name, args.scaling_max_iterations);
    print_row(row);
    bench.rows.push_back(row_json(row));
  });
  if (!args.large_levels.empty() || args.bumpy_vertices > 0) run_large_section(bench);
  if (args.backend.backend == Backend::vulkan) run_backend_section(bench);
  if (!args.json.empty()) write_file_atomically(args.json, bench.rows.dump(1) + "\n");
  return 0;
}

}  // namespace cubist::cli
