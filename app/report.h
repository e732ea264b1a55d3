// What `cubist stylize` tells the user: the summary lines and the --stats JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cubist/mesh_stylizer.h"
#include "cubist/stylizer.h"

namespace cubist::cli {

struct RunTimes {
  double read = 0.0, setup = 0.0, iterate = 0.0, write = 0.0;  // seconds
  double total() const { return read + setup + iterate + write; }
};

struct RunReport {
  std::string input, output, backend = "cpu";
  int vertices = 0, faces = 0, polygons = 0, user_pins = 0;
  StylizeOptions options;
  int threads = 0;
  bool converged = false;
  std::string stop_reason = "running";
  int iterations = 0;
  double final_reldV = 0.0;
  EnergyTerms energy;
  double rest_cubeness = 0.0, result_cubeness = 0.0;
  int flipped_faces = 0;  // of the result against the rest mesh
  InputSummary input_summary;  // the weld, pieces, refinement and warnings of the library's pipeline
  double weld_fraction = 0.0;  // --weld-tolerance, of the diagonal; < 0: --no-weld
  RunTimes seconds;
  nlohmann::json controls = nlohmann::json::object();  // the artistic controls as given
};

// The per-iteration records as CSV, one row per iteration.
std::string history_csv(const Stylizer& stylizer);
std::string summary_text(const RunReport& report, const Stylizer& stylizer);
nlohmann::json stats_json(const RunReport& report, const Stylizer& stylizer);
nlohmann::json iteration_json(const IterationRecord& record);

}  // namespace cubist::cli
