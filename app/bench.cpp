// `cubist bench`: the stylizer on the shared meshes against the authors' published runs, and on
// subdivided meshes for scaling. Figures, not pass/fail: the machines are shared and noisy.
#include <omp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "backend_choice.h"
#include "commands.h"
#include "cubist/energy.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "cubist/subdivide.h"
#include "timer.h"
#include "vertex_geometry.h"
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

// A whole run to convergence in a child process: its figures and its own peak memory.
struct LargeRun {
  std::string mesh, mode;
  int vertices = 0, iterations = 0;
  bool converged = false;
  double setup_s = 0.0, iterate_s = 0.0, total_s = 0.0, energy = 0.0, cubeness = 0.0;
  double peak_mib = 0.0;
  std::string levels;  // "vertices:iterations" per level, coarsest first
};

// `cubist stylize` on the mesh, written to a temporary OBJ, in a process of its own (a fork of this
// one would inherit its OpenMP threads' locks): the whole process timed as a user runs it, its
// peak memory its own, its figures from --stats.
LargeRun run_large(const TriangleMesh& m, const std::string& name, bool plain) {
  LargeRun row;
  row.mesh = name;
  row.mode = plain ? "plain" : "default";
  row.vertices = static_cast<int>(m.V.rows());
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string stem = (dir / ("cubist-bench-" + std::to_string(getpid()))).string();
  const std::string input = stem + ".obj", output = stem + "-out.obj", stats = stem + ".json";
  write_mesh(input, make_mesh_file(m.V, m.F), m.V);
  std::vector<std::string> arguments = {"cubist",  "stylize", input, "-o",        output,
                                        "--stats", stats,     "-q",  "--backend", "cpu"};
  if (plain) arguments.push_back("--plain");
  std::vector<char*> argv;
  for (std::string& a : arguments) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const auto start = Clock::now();
  pid_t child = 0;
  if (posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, argv.data(), environ) != 0)
    throw InternalError("bench: cannot start cubist stylize");
  int status = 0;
  rusage usage{};
  wait4(child, &status, 0, &usage);
  row.total_s = seconds_since(start);
  row.peak_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
  std::ifstream in(stats);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  for (const std::string& path : {input, output, stats}) std::filesystem::remove(path);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || j.is_discarded())
    throw InternalError("bench: cubist stylize failed on " + name);
  row.iterations = j["iterations"];
  row.converged = j["converged"];
  row.setup_s = j["seconds"]["read"].get<double>() + j["seconds"]["setup"].get<double>();
  row.iterate_s = j["seconds"]["iterations"];
  row.energy = j["energy"]["energy"];
  row.cubeness = j["cubeness"]["result"];
  for (const auto& level : j["levels"]) {
    if (!row.levels.empty()) row.levels += ' ';
    row.levels +=
        std::to_string(level["vertices"].get<int>()) + ":" + std::to_string(level["iterations"].get<int>());
  }
  return row;
}

void print_large(const LargeRun& r) {
  std::printf("%-22s %-8s %9d %6d%s %8.2f %9.2f %8.2f %9.0f %11.6g %8.4f  %s\n", r.mesh.c_str(),
              r.mode.c_str(), r.vertices, r.iterations, r.converged ? " " : "*", r.setup_s, r.iterate_s,
              r.total_s, r.peak_mib, r.energy, r.cubeness, r.levels.c_str());
  std::fflush(stdout);
}

nlohmann::json large_json(const LargeRun& r) {
  return {{"mesh", r.mesh},           {"mode", r.mode},
          {"vertices", r.vertices},   {"iterations", r.iterations},
          {"converged", r.converged}, {"setup_s", r.setup_s},
          {"iterate_s", r.iterate_s}, {"total_s", r.total_s},
          {"peak_mib", r.peak_mib},   {"energy", r.energy},
          {"cubeness", r.cubeness},   {"levels", r.levels}};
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

int run_bench(const BenchArgs& args) {
  if (args.threads > 0) omp_set_num_threads(args.threads);
  const std::filesystem::path shared = args.shared_dir.empty() ? std::filesystem::path(CUBIST_SHARED_DIR)
                                                               : std::filesystem::path(args.shared_dir);
  const std::filesystem::path reference_path = shared / "reference" / "reference.json";
  std::ifstream in(reference_path);
  if (!in) throw InputError(reference_path.string() + ": cannot open (pass --shared DIR)");
  const nlohmann::json reference = nlohmann::json::parse(in, nullptr, false);
  if (reference.is_discarded()) throw InputError(reference_path.string() + ": not valid JSON");

  if (args.weights_study) {
    std::vector<std::string> names = args.meshes;
    for (const auto& entry : reference)
      if (args.meshes.empty() && std::find(names.begin(), names.end(), entry.at("mesh")) == names.end())
        names.push_back(entry.at("mesh"));
    run_weights_study(shared, names);
    return 0;
  }
  if (args.solve_study) {
    const std::string path = (shared / "meshes" / (args.scaling_mesh + ".obj")).string();
    const MeshFile mesh = read_mesh(path);
    run_solve_study(TriangleMesh{mesh.V, mesh.F}, args.scaling_mesh, args.scaling_levels);
    return 0;
  }
  std::printf(
      "cubist bench: %d threads; lambda 0.2, tol 1e-3 unless named; * = iteration cap hit\n"
      "total_s: read + setup + iterations + write (as the authors' wall_s); energy by "
      "`cubist energy`'s evaluator;\nspeedup: a_wall_s / total_s; per_it: the same per "
      "iteration; a_*: the authors' run (shared/reference)\n",
      omp_get_max_threads());
  print_header();
  nlohmann::json rows = nlohmann::json::array();
  std::vector<IdleRun> idle;
  for (const auto& entry : reference) {
    const std::string name = entry.at("mesh");
    const double lambda = entry.at("lambda");
    if (!args.meshes.empty() && std::find(args.meshes.begin(), args.meshes.end(), name) == args.meshes.end())
      continue;
    Row row = run_shared((shared / "meshes" / (name + ".obj")).string(),
                         lambda == 0.2 ? name : name + "@" + entry.at("lambda").dump(), lambda);
    row.authors_s = entry.at("wall_s");
    row.authors_energy = entry.at("eval").at("energy");
    row.authors_iterations = entry.at("iterations");
    print_row(row);
    rows.push_back(row_json(row));
    idle.push_back({(shared / "meshes" / (name + ".obj")).string(), row.mesh, lambda, row.total_s});
  }
  if (args.load) compare_under_load(idle, rows);
  if (!args.scaling_levels.empty()) {
    const std::string path = (shared / "meshes" / (args.scaling_mesh + ".obj")).string();
    const MeshFile mesh = read_mesh(path);
    TriangleMesh m{mesh.V, mesh.F};
    int done = 0;
    for (int level : args.scaling_levels) {
      for (; done < level; ++done) m = subdivide_midpoint(m.V, m.F);
      const Row row =
          run_scaling(m, args.scaling_mesh + "/sub" + std::to_string(level), args.scaling_max_iterations);
      print_row(row);
      rows.push_back(row_json(row));
    }
  }
  if (!args.large_levels.empty() || args.bumpy_vertices > 0) {
    std::printf(
        "\nwhole runs of `cubist stylize` to convergence, each a process of its own: total_s its wall "
        "time, peak_MiB its peak resident memory;\nsetup_s reading and set-up, iterate_s the "
        "iterations (the fine factorisation runs beside the coarse levels); levels: vertices:iterations, "
        "coarsest first\n");
    std::printf("%-22s %-8s %9s %6s %8s %9s %8s %9s %11s %8s  %s\n", "mesh", "mode", "vertices", "iters",
                "setup_s", "iterate_s", "total_s", "peak_MiB", "energy", "cubeness", "levels");
    const MeshFile mesh = read_mesh((shared / "meshes" / (args.scaling_mesh + ".obj")).string());
    TriangleMesh m{mesh.V, mesh.F};
    int done = 0;
    std::vector<int> levels = args.large_levels;
    std::sort(levels.begin(), levels.end());
    for (int level : levels) {
      for (; done < level; ++done) m = subdivide_midpoint(m.V, m.F);
      const std::string name = args.scaling_mesh + "/sub" + std::to_string(level);
      const LargeRun fast = run_large(m, name, false);
      print_large(fast);
      nlohmann::json row = large_json(fast);
      if (std::find(args.large_plain_levels.begin(), args.large_plain_levels.end(), level) !=
          args.large_plain_levels.end()) {
        const LargeRun plain = run_large(m, name, true);
        print_large(plain);
        std::printf("%-22s plain/default: %.1fx the time, energy %+.3f%%\n", "", plain.total_s / fast.total_s,
                    100.0 * (fast.energy - plain.energy) / plain.energy);
        row["plain"] = large_json(plain);
      }
      rows.push_back(row);
    }
    if (args.bumpy_vertices > 0) {
      const TriangleMesh bumpy = sample_mesh("bumpy", 0, args.bumpy_vertices);
      const LargeRun fast = run_large(bumpy, "bumpy", false);
      print_large(fast);
      rows.push_back(large_json(fast));
    }
  }
  if (args.backend.backend == "vulkan") {
    const BackendChoice vulkan = choose_backend(args.backend);
    std::printf(
        "\nper iteration, medians of %d iterations at lambda 0.2; vulkan on %s; local "
        "includes the right-hand side and, for vulkan, the transfers\n",
        args.scaling_max_iterations, vulkan.name.c_str());
    std::printf("%-22s %9s %11s %11s %11s %10s %10s %8s\n", "mesh", "vertices", "cpu_local", "vk_local",
                "vk_transfer", "cpu_global", "vk_global", "vk/cpu");
    for (const auto& entry : reference) {
      const std::string name = entry.at("mesh");
      if (entry.at("lambda") != 0.2) continue;
      if (!args.meshes.empty() &&
          std::find(args.meshes.begin(), args.meshes.end(), name) == args.meshes.end())
        continue;
      const MeshFile mesh = read_mesh((shared / "meshes" / (name + ".obj")).string());
      compare_backends(name, TriangleMesh{mesh.V, mesh.F}, args.scaling_max_iterations, vulkan, rows);
    }
    const MeshFile mesh = read_mesh((shared / "meshes" / (args.scaling_mesh + ".obj")).string());
    TriangleMesh m{mesh.V, mesh.F};
    int done = 0;
    for (int level : args.scaling_levels) {
      for (; done < level; ++done) m = subdivide_midpoint(m.V, m.F);
      compare_backends(args.scaling_mesh + "/sub" + std::to_string(level), m, args.scaling_max_iterations,
                       vulkan, rows);
    }
  }
  if (!args.json.empty()) write_file_atomically(args.json, rows.dump(1) + "\n");
  return 0;
}

}  // namespace cubist::cli
