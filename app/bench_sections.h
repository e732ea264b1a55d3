// The parts of `cubist bench` in files of their own (bench.cpp runs them in turn): what they
// share, and the sections that spawn whole runs or compare backends.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "cubist/mesh.h"

namespace cubist::cli {

struct BenchRun {
  const BenchArgs& args;
  std::filesystem::path shared;                   // holds meshes/ and reference/
  nlohmann::json reference;                       // reference/reference.json: the authors' runs
  nlohmann::json rows = nlohmann::json::array();  // what --json writes

  std::string mesh_path(const std::string& name) const {
    return (shared / "meshes" / (name + ".obj")).string();
  }
  // --meshes names it, or names none.
  bool selected(const std::string& name) const;
  // The --scaling-mesh subdivided to each of `levels` in turn (ascending), with its name
  // ("rockerArm/sub2").
  void for_each_subdivision(
      std::vector<int> levels,
      const std::function<void(const TriangleMesh&, const std::string&, int)>& run) const;
};

// --large and --bumpy: whole `cubist stylize` runs, each in a process of its own.
void run_large_section(BenchRun& bench);
// --backend vulkan: CPU against the Vulkan device per iteration.
void run_backend_section(BenchRun& bench);

}  // namespace cubist::cli
