// `cubist bench --large/--bumpy`: whole runs to convergence as a user runs them, each in a
// process of its own so that its peak memory is its own.
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "bench_sections.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "util/timer.h"

namespace cubist::cli {

namespace {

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

}  // namespace

void run_large_section(BenchRun& bench) {
  const BenchArgs& args = bench.args;
  std::printf(
      "\nwhole runs of `cubist stylize` to convergence, each a process of its own: total_s its wall "
      "time, peak_MiB its peak resident memory;\nsetup_s reading and set-up, iterate_s the "
      "iterations (the fine factorisation runs beside the coarse levels); levels: vertices:iterations, "
      "coarsest first\n");
  std::printf("%-22s %-8s %9s %6s %8s %9s %8s %9s %11s %8s  %s\n", "mesh", "mode", "vertices", "iters",
              "setup_s", "iterate_s", "total_s", "peak_MiB", "energy", "cubeness", "levels");
  bench.for_each_subdivision(
      args.large_levels, [&](const TriangleMesh& m, const std::string& name, int level) {
        const LargeRun fast = run_large(m, name, false);
        print_large(fast);
        nlohmann::json row = large_json(fast);
        if (std::find(args.large_plain_levels.begin(), args.large_plain_levels.end(), level) !=
            args.large_plain_levels.end()) {
          const LargeRun plain = run_large(m, name, true);
          print_large(plain);
          std::printf("%-22s plain/default: %.1fx the time, energy %+.3f%%\n", "",
                      plain.total_s / fast.total_s, 100.0 * (fast.energy - plain.energy) / plain.energy);
          row["plain"] = large_json(plain);
        }
        bench.rows.push_back(row);
      });
  if (args.bumpy_vertices > 0) {
    const TriangleMesh bumpy = sample_mesh("bumpy", 0, args.bumpy_vertices);
    const LargeRun fast = run_large(bumpy, "bumpy", false);
    print_large(fast);
    bench.rows.push_back(large_json(fast));
  }
}

}  // namespace cubist::cli
