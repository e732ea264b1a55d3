#include "report.h"

#include <cmath>
#include <cstdio>

#include "cubist/iteration_fields.h"

namespace cubist::cli {

namespace {
std::string format(const char* pattern, auto... values) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, pattern, values...);
  return buffer;
}

double sum_ms(const Stylizer& stylizer, double IterationRecord::*field) {
  double total = 0.0;
  for (const IterationRecord& r : stylizer.history()) total += r.*field;
  return total;
}

}  // namespace

// JSON has no NaN: the first iteration's energy change is null.
nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

std::string summary_text(const RunReport& r, const Stylizer& stylizer) {
  std::string text;
  text += format("%s: %d vertices, %d faces, lambda %g, backend %s\n", r.input.c_str(), r.vertices, r.faces,
                 r.options.lambda, r.backend.c_str());
  const InputSummary& in = r.input_summary;
  if (in.merged > 0)
    text += format("welded %d vertices that share a position into others (%d left)%s\n", in.merged,
                   r.vertices - in.merged,
                   in.collapsed_faces > 0 ? format("; %d faces collapsed and left out", in.collapsed_faces).c_str()
                                          : "");
  if (in.refinement_levels > 0)
    text += format("solved on a refinement: %d midpoint steps, %d -> %d vertices (the mesh is coarse for the "
                   "solve; --refine off to solve it as it is), the file's own vertices written back\n",
                   in.refinement_levels, r.vertices - in.merged, in.solved_vertices);
  for (const std::string& warning : in.warnings) text += "warning: " + warning + "\n";
  if (r.stop_reason == "reldV")
    text += format("converged after %d iterations (reldV %.3g < %g)\n", r.iterations, r.final_reldV,
                   r.options.tolerance);
  else if (r.stop_reason == "energy")
    text += format("converged after %d iterations (relative energy change < %g; reldV %.3g)\n", r.iterations,
                   r.options.energy_tolerance, r.final_reldV);
  else if (r.stop_reason == "time_budget")
    text += format("stopped at the time budget of %g s after %d iterations (reldV %.3g, tol %g)\n",
                   r.options.time_budget_s, r.iterations, r.final_reldV, r.options.tolerance);
  else
    text += format("stopped at the iteration limit, %d iterations (reldV %.3g, tol %g)\n", r.iterations,
                   r.final_reldV, r.options.tolerance);
  if (const std::vector<LevelSummary> levels = stylizer.levels(); levels.size() > 1) {
    text += "coarse to fine:";
    for (const LevelSummary& l : levels)
      text += format(" %d vertices %d iterations %.2f s%s", l.vertices, l.iterations, l.seconds,
                     l.level > 0 ? " ->" : "");
    text += "\n";
  }
  text += format(
      "time %.3f s: read %.3f, setup %.3f, iterations %.3f (local %.3f, global %.3f), "
      "write %.3f; %d threads\n",
      r.seconds.total(), r.seconds.read, r.seconds.setup, r.seconds.iterate,
      sum_ms(stylizer, &IterationRecord::local_ms) / 1e3, sum_ms(stylizer, &IterationRecord::global_ms) / 1e3,
      r.seconds.write, r.threads);
  // The same measure for a style: the mean h_P over faces, 1 when every face lies on one of P's.
  const std::string measure = r.options.style.polyhedron ? "fit to the " + r.options.style.polyhedron->name()
                                                         : std::string("cubeness");
  text += format("energy %.6g (arap %.6g, cubic %.6g), %s %.4f -> %.4f\n", r.energy.total(), r.energy.arap,
                 r.energy.style_term, measure.c_str(), r.rest_cubeness, r.result_cubeness);
  const WeightsInUse& w = stylizer.weights();
  if (w.negative > 0 || w.scheme != WeightScheme::cotan)
    text += format(
        "weights %s: %d of the mesh's cotangent weights are negative%s\n", to_string(w.scheme), w.negative,
        w.scheme == WeightScheme::cotan ? " (--weights clamped keeps every term of the energy >= 0)"
                                        : " (--weights cotan for the paper's weights)");
  if (r.flipped_faces > 0)
    text += format("warning: %d faces of the result face away from where they faced on the input\n",
                   r.flipped_faces);
  text += format("wrote %s\n", r.output.c_str());
  return text;
}

nlohmann::json iteration_json(const IterationRecord& record) {
  nlohmann::json json = nlohmann::json::object();
  for (const IterationField& field : iteration_fields()) {
    const double value = field.value(record);
    switch (field.kind) {
      case IterationField::Kind::integer:
        json[field.name] = static_cast<long long>(value);
        break;
      case IterationField::Kind::boolean:
        json[field.name] = value != 0.0;
        break;
      case IterationField::Kind::real:
        json[field.name] = number_or_null(value);
        break;
    }
  }
  return json;
}

std::string history_csv(const Stylizer& stylizer) {
  std::string csv;
  for (const IterationField& field : iteration_fields()) csv.append(csv.empty() ? "" : ",").append(field.name);
  csv.append("\n");
  for (const IterationRecord& r : stylizer.history()) {
    bool first = true;
    for (const IterationField& field : iteration_fields()) {
      if (!first) csv.append(",");
      first = false;
      const double value = field.value(r);
      if (field.kind != IterationField::Kind::real)
        csv.append(format(field.csv_format, static_cast<int>(value)));
      else if (std::isfinite(value))  // energy_change has none at the first iteration: empty
        csv.append(format(field.csv_format, value));
    }
    csv.append("\n");
  }
  return csv;
}

// The style polyhedron's face directions and distances; "cube" alone for the closed form.
nlohmann::json style_json(const StyleFrame& style) {
  if (!style.polyhedron) return {{"name", "cube"}};
  nlohmann::json faces = nlohmann::json::array();
  const PolyhedralStyle& P = *style.polyhedron;
  for (std::size_t k = 0; k < P.directions().size(); ++k)
    faces.push_back({P.directions()[k](0), P.directions()[k](1), P.directions()[k](2), P.distances()[k]});
  return {{"name", P.name()}, {"directions_and_distances", faces}};
}

// The levels of a coarse-to-fine solve, coarsest first; one entry without.
nlohmann::json levels_json(const Stylizer& stylizer) {
  nlohmann::json levels = nlohmann::json::array();
  for (const LevelSummary& l : stylizer.levels())
    levels.push_back({{"level", l.level},
                      {"vertices", l.vertices},
                      {"iterations", l.iterations},
                      {"setup_s", l.setup_s},
                      {"seconds", l.seconds},
                      {"stop_reason", to_string(l.stop)}});
  return levels;
}

nlohmann::json stats_json(const RunReport& r, const Stylizer& stylizer) {
  nlohmann::json history = nlohmann::json::array();
  for (const IterationRecord& record : stylizer.history()) history.push_back(iteration_json(record));
  const AdmmParameters& admm = r.options.admm;
  return {
      {"cubist_version", CUBIST_VERSION},
      {"input", r.input},
      {"backend", r.backend},
      {"output", r.output},
      {"mesh",
       {{"vertices", r.vertices},
        {"faces", r.faces},
        {"polygons", r.polygons},
        {"pinned", stylizer.pinned().size()}}},
      {"options",
       {{"lambda", r.options.lambda},
        {"tolerance", r.options.tolerance},
        {"max_iterations", r.options.max_iterations},
        {"energy_tolerance", r.options.energy_tolerance},
        {"time_budget_s", r.options.time_budget_s},
        {"warm_start", r.options.warm_start},
        {"threads", r.threads},
        {"anderson_history", r.options.anderson_history},
        {"coarse_levels", r.options.coarse_levels},
        {"anchor", to_string(stylizer.anchor())},
        {"up_axis", std::string(1, "xyz"[r.options.up_axis])},
        {"admm_per_vertex_area", r.options.admm_per_vertex_area},
        {"cube_axes",
         {{r.options.style.axes(0, 0), r.options.style.axes(0, 1), r.options.style.axes(0, 2)},
          {r.options.style.axes(1, 0), r.options.style.axes(1, 1), r.options.style.axes(1, 2)},
          {r.options.style.axes(2, 0), r.options.style.axes(2, 1), r.options.style.axes(2, 2)}}},
        {"axis_weights",
         {r.options.style.weights(0), r.options.style.weights(1), r.options.style.weights(2)}},
        {"style", style_json(r.options.style)},
        {"user_pins", r.user_pins},
        {"controls", r.controls},
        {"admm",
         {{"rho0", admm.rho0},
          {"eps_abs", admm.eps_abs},
          {"eps_rel", admm.eps_rel},
          {"mu", admm.mu},
          {"tau", admm.tau},
          {"max_iterations", admm.max_iterations}}}}},
      {"iterations", r.iterations},
      {"levels", levels_json(stylizer)},
      {"converged", r.converged},
      {"stop_reason", r.stop_reason},
      {"final_reldV", r.final_reldV},
      {"energy",
       {{"energy", r.energy.total()},
        {"arap", r.energy.arap},
        {"l1", r.energy.style_term},
        {"frame", "normalized"}}},
      {"cubeness", {{"rest", r.rest_cubeness}, {"result", r.result_cubeness}}},
      {"weights",
       {{"scheme", to_string(stylizer.weights().scheme)},
        {"negative", stylizer.weights().negative},
        {"intrinsic_flips", stylizer.weights().flips}}},
      {"flipped_faces", r.flipped_faces},
      {"weld",
       {{"tolerance", r.weld_fraction < 0.0 ? nlohmann::json() : nlohmann::json(r.weld_fraction)},
        {"merged", r.input_summary.merged},
        {"collapsed_faces", r.input_summary.collapsed_faces},
        {"components", r.input_summary.pieces}}},
      {"pieces", r.input_summary.pieces},
      {"non_manifold_edges", r.input_summary.non_manifold_edges},
      {"refinement", {{"levels", r.input_summary.refinement_levels}, {"vertices", r.input_summary.solved_vertices}}},
      {"warnings", r.input_summary.warnings},
      {"seconds",
       {{"total", r.seconds.total()},
        {"read", r.seconds.read},
        {"setup", r.seconds.setup},
        {"iterations", r.seconds.iterate},
        {"local", sum_ms(stylizer, &IterationRecord::local_ms) / 1e3},
        {"global", sum_ms(stylizer, &IterationRecord::global_ms) / 1e3},
        {"write", r.seconds.write}}},
      {"history", history},
  };
}

}  // namespace cubist::cli
