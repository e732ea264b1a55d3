#include "commands.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <optional>
#include <sstream>

#include <Eigen/Geometry>
#include <fstream>

#include <chrono>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "energy.h"
#include "lambda_field.h"
#include "error.h"
#include "mesh_io.h"
#include "report.h"
#include "sample_meshes.h"
#include "stylizer.h"
#include "subdivide.h"
#include "vertex_geometry.h"

namespace cubist::cli {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int apply_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
}

// One value per line, one line per vertex; blank lines and # comments are skipped.
Eigen::VectorXd read_vertex_values(const std::string& path, int vertex_count) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::vector<double> values;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const size_t last = line.find_last_not_of(" \t\r");
    const std::string token = line.substr(first, last - first + 1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size())
      throw InputError(path + ":" + std::to_string(number) + ": cannot read a lambda from '" + token + "'");
    if (!std::isfinite(value) || value < 0.0)
      throw InputError(path + ":" + std::to_string(number) + ": lambda must be finite and >= 0, got " + token);
    values.push_back(value);
  }
  if (static_cast<int>(values.size()) != vertex_count)
    throw InputError(path + ": " + std::to_string(values.size()) + " values for " +
                     std::to_string(vertex_count) + " vertices");
  return Eigen::Map<const Eigen::VectorXd>(values.data(), vertex_count);
}

// Lines "index" or "index x y z"; blank lines and # comments are skipped.
void read_pins(const std::string& path, const Vertices& V, std::vector<int>& vertices, Vertices& targets) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::vector<Eigen::RowVector3d> positions;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    if (tokens.empty()) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (tokens.size() != 1 && tokens.size() != 4)
      throw InputError(where + "expected 'index' or 'index x y z', got " + std::to_string(tokens.size()) + " fields");
    long index = -1;
    const auto [end, error] = std::from_chars(tokens[0].data(), tokens[0].data() + tokens[0].size(), index);
    if (error != std::errc() || end != tokens[0].data() + tokens[0].size())
      throw InputError(where + "cannot read a vertex index from '" + tokens[0] + "'");
    if (index < 0 || index >= V.rows())
      throw InputError(where + "vertex " + tokens[0] + " out of range (the mesh has " +
                       std::to_string(V.rows()) + " vertices, numbered from 0)");
    Eigen::RowVector3d p = V.row(index);
    for (size_t c = 1; c < tokens.size(); ++c) {
      const auto [e2, err2] = std::from_chars(tokens[c].data(), tokens[c].data() + tokens[c].size(), p(c - 1));
      if (err2 != std::errc() || e2 != tokens[c].data() + tokens[c].size() || !std::isfinite(p(c - 1)))
        throw InputError(where + "cannot read a finite coordinate from '" + tokens[c] + "'");
    }
    if (std::find(vertices.begin(), vertices.end(), static_cast<int>(index)) != vertices.end())
      throw InputError(where + "vertex " + tokens[0] + " is pinned twice");
    vertices.push_back(static_cast<int>(index));
    positions.push_back(p);
  }
  targets.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (size_t k = 0; k < positions.size(); ++k) targets.row(static_cast<Eigen::Index>(k)) = positions[k];
}

// Per-vertex lambda, where any of its options is given. Precedence: --lambda everywhere, then
// --lambda-colour (lambda times a colour channel) or --lambda-file replace it (the file wins if
// both are given), then each --lambda-region blends over the result in command-line order.
std::optional<Eigen::VectorXd> vertex_lambdas(const StylizeArgs& args, const MeshFile& mesh) {
  if (args.lambda_colour.empty() && args.lambda_file.empty() && args.lambda_regions.empty()) return {};
  const int n = static_cast<int>(mesh.V.rows());
  Eigen::VectorXd lambda = Eigen::VectorXd::Constant(n, args.lambda);
  if (!args.lambda_colour.empty()) {
    if (mesh.colours.rows() != n)
      throw InputError(args.input + ": --lambda-colour needs a colour on every vertex (v x y z r g b)");
    const double scale = mesh.colours.maxCoeff() > 1.0 ? 1.0 / 255.0 : 1.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::RowVector3d c = mesh.colours.row(i) * scale;
      const double value = args.lambda_colour == "red"     ? c(0)
                           : args.lambda_colour == "green" ? c(1)
                           : args.lambda_colour == "blue"  ? c(2)
                                                           : 0.2126 * c(0) + 0.7152 * c(1) + 0.0722 * c(2);
      if (!(value >= 0.0)) throw InputError(args.input + ": vertex " + std::to_string(i) + " has a negative colour");
      lambda(i) = args.lambda * value;
    }
  }
  if (!args.lambda_file.empty()) lambda = read_vertex_values(args.lambda_file, n);
  std::vector<LambdaRegion> regions;
  for (const std::string& text : args.lambda_regions) regions.push_back(parse_lambda_region(text));
  apply_regions(mesh.V, regions, lambda);
  return lambda;
}

// The cube's axes from --orientation (Euler, degrees) or --orientation-axis.
Eigen::Matrix3d cube_axes(const StylizeArgs& args) {
  constexpr double degree = 3.14159265358979323846 / 180.0;
  if (!args.orientation.empty()) {
    for (double a : args.orientation)
      if (!std::isfinite(a)) throw InputError("--orientation: angles must be finite");
    return (Eigen::AngleAxisd(args.orientation[2] * degree, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(args.orientation[1] * degree, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(args.orientation[0] * degree, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  if (!args.orientation_axis.empty()) {
    const Eigen::Vector3d axis(args.orientation_axis[0], args.orientation_axis[1], args.orientation_axis[2]);
    if (!axis.allFinite() || !(axis.norm() > 1e-12) || !std::isfinite(args.orientation_axis[3]))
      throw InputError("--orientation-axis: the axis must be a finite, non-zero direction");
    return Eigen::AngleAxisd(args.orientation_axis[3] * degree, axis.normalized()).toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

// A one-line display on a terminal, rewritten at most ten times a second.
class Progress {
public:
  Progress(bool enabled, const StylizeOptions& options) : enabled_(enabled), options_(options) {}

  void show(const IterationRecord& r, double elapsed_s) {
    if (!enabled_) return;
    if (r.reldV > 0.0) log_reldV_.push_back(std::log(r.reldV));
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    std::printf("\r  iteration %5d  reldV %.3g  energy %.6g  %.1f s  %s   ", r.iteration, r.reldV,
                r.energy, elapsed_s, remaining(r, elapsed_s).c_str());
    std::fflush(stdout);
    shown_ = true;
  }

  void clear() {
    if (shown_) std::printf("\r%*s\r", 90, "");
    std::fflush(stdout);
  }

private:
  // reldV falls about geometrically: extrapolate the last 20 iterations' trend to the
  // tolerance, and bound by the iteration cap and the time budget.
  std::string remaining(const IterationRecord& r, double elapsed_s) const {
    const double per_iteration = elapsed_s / r.iteration;
    double iterations = options_.max_iterations - r.iteration;
    const size_t k = log_reldV_.size();
    if (k < 20) return "estimating time left";
    {
      const double slope = (log_reldV_[k - 1] - log_reldV_[k - 20]) / 19.0;
      if (slope < 0.0)
        iterations = std::min(iterations, (std::log(options_.tolerance) - log_reldV_[k - 1]) / slope);
    }
    double seconds = std::max(0.0, iterations) * per_iteration;
    if (options_.time_budget_s > 0.0) seconds = std::min(seconds, options_.time_budget_s - elapsed_s);
    char text[48];
    std::snprintf(text, sizeof text, "about %.1f s left", std::max(0.0, seconds));
    return text;
  }

  bool enabled_;
  bool shown_ = false;
  StylizeOptions options_;
  std::vector<double> log_reldV_;
  Clock::time_point last_{};
};

// Fails before any work when an output could not be written at the end, so a long run is not
// lost to a typo in a path.
void check_writable_mesh_path(const std::string& path) { format_from_extension(path); }
}  // namespace

int run_stylize(const StylizeArgs& args) {
  check_writable_mesh_path(args.output);
  if (args.mu <= 1.0) throw InputError("--mu must be > 1, got " + std::to_string(args.mu));
  if (!(args.rho0 > 0.0)) throw InputError("--rho0 must be > 0");
  RunReport report;
  report.threads = apply_threads(args.threads);
  report.input = args.input;
  report.output = args.output;
  report.options.lambda = args.lambda;
  report.options.tolerance = args.tolerance;
  report.options.max_iterations = args.max_iterations;
  report.options.energy_tolerance = args.energy_tolerance;
  report.options.time_budget_s = args.time_budget_s;
  report.options.warm_start = !args.no_warm_start;
  report.options.admm.rho0 = args.rho0;
  report.options.admm.mu = args.mu;
  report.options.cube.axes = cube_axes(args);
  if (!args.axis_weights.empty())
    report.options.cube.weights = Eigen::Vector3d(args.axis_weights[0], args.axis_weights[1], args.axis_weights[2]);
  report.options.validate();

  auto start = Clock::now();
  const MeshFile mesh = read_mesh(args.input);
  report.seconds.read = seconds_since(start);
  report.vertices = static_cast<int>(mesh.V.rows());
  report.faces = static_cast<int>(mesh.F.rows());
  report.polygons = mesh.polygon_count();

  const BackendChoice backend = choose_backend(args.backend);
  report.backend = backend.name;

  start = Clock::now();
  Stylizer stylizer = [&] {
    try {
      return Stylizer(mesh.V, mesh.F, report.options, backend.factory);
    } catch (const InputError& error) {
      throw InputError(args.input + ": " + error.what());
    }
  }();
  if (std::optional<Eigen::VectorXd> lambda = vertex_lambdas(args, mesh)) stylizer.set_lambda(*lambda);
  if (!args.pin_file.empty()) {
    std::vector<int> pins;
    Vertices targets;
    read_pins(args.pin_file, mesh.V, pins, targets);
    stylizer.set_pins(pins, targets);
    report.user_pins = static_cast<int>(pins.size());
  }
  report.seconds.setup = seconds_since(start);

  start = Clock::now();
  Progress progress(!args.quiet && isatty(fileno(stdout)), report.options);
  while (!stylizer.finished()) progress.show(stylizer.step(), stylizer.elapsed_s());
  progress.clear();
  report.seconds.iterate = seconds_since(start);
  report.converged = stylizer.converged();
  report.stop_reason = to_string(stylizer.stop_reason());
  report.iterations = stylizer.iterations();
  report.final_reldV = stylizer.iterations() > 0 ? stylizer.history().back().reldV : 0.0;

  start = Clock::now();
  const Vertices U = stylizer.positions();
  write_mesh(args.output, mesh, U);
  report.seconds.write = seconds_since(start);

  // Measured after the output is safe, and outside the timings above.
  report.energy = stylizer.energy();
  // Against the cube the run aimed at (the rotated one under --orientation).
  report.rest_cubeness = cubeness(mesh.V, mesh.F, report.options.cube.axes);
  report.result_cubeness = cubeness(U, mesh.F, report.options.cube.axes);
  if (!args.stats.empty())
    write_file_atomically(args.stats, stats_json(report, stylizer).dump(1) + "\n");
  if (!args.log.empty()) write_file_atomically(args.log, history_csv(stylizer));
  // The note comes once the run succeeded, so that a failing run prints its one error line only.
  if (!backend.note.empty() && !args.quiet) std::fprintf(stderr, "cubist: note: %s\n", backend.note.c_str());
  if (!args.quiet) std::fputs(summary_text(report, stylizer).c_str(), stdout);
  if (const int errors = backend.validation_errors(); errors > 0)
    throw InternalError(std::to_string(errors) + " Vulkan validation errors (see above)");
  return 0;
}

int run_energy(const EnergyArgs& args) {
  if (!std::isfinite(args.lambda) || args.lambda < 0.0)
    throw InputError("lambda must be a finite number >= 0");
  const MeshFile rest = read_mesh(args.rest);
  const MeshFile deformed = read_mesh(args.deformed);
  if (rest.V.rows() != deformed.V.rows() || rest.F.rows() != deformed.F.rows())
    throw InputError(args.deformed + ": has " + std::to_string(deformed.V.rows()) +
                     " vertices and " + std::to_string(deformed.F.rows()) + " triangles, " +
                     args.rest + " has " + std::to_string(rest.V.rows()) + " and " +
                     std::to_string(rest.F.rows()));
  if (rest.F != deformed.F)
    throw InputError(args.deformed + ": its faces differ from those of " + args.rest);
  const Frame frame = normalising_frame(rest.V, rest.F);
  const Vertices V = frame.to_normalised(rest.V);
  const Vertices as_input = frame.to_normalised(deformed.V);
  std::string chosen = args.frame;
  if (chosen == "auto") {
    // A result stays close to its rest shape vertex by vertex: take the reading of DEFORMED's
    // coordinates that puts it nearer to the normalised rest mesh.
    const double normalized_gap = (deformed.V - V).squaredNorm();
    const double input_gap = (as_input - V).squaredNorm();
    chosen = normalized_gap < input_gap ? "normalized" : "input";
    if (std::max(normalized_gap, input_gap) < 4.0 * std::min(normalized_gap, input_gap))
      std::fprintf(stderr, "cubist: note: %s could be in either frame, read as %s; pass --frame "
                           "to choose\n", args.deformed.c_str(), chosen.c_str());
  }
  const Vertices& U = chosen == "input" ? as_input : deformed.V;
  const EnergyEvaluation e = evaluate_energy(V, rest.F, U, args.lambda);
  const nlohmann::json out = {{"rest", args.rest},         {"deformed", args.deformed},
                              {"frame", chosen},           {"vertices", rest.V.rows()},
                              {"faces", rest.F.rows()},    {"lambda", args.lambda},
                              {"energy", e.energy()},      {"arap", e.arap},
                              {"l1", e.l1},                {"cubeness", e.cubeness}};
  std::puts(out.dump(1).c_str());
  return 0;
}

int run_generate(const GenerateArgs& args) {
  check_writable_mesh_path(args.output);
  const TriangleMesh m = sample_mesh(args.shape, args.detail);
  write_mesh(args.output, make_mesh_file(m.V, m.F), m.V);
  std::printf("wrote %s (%s, %lld vertices, %lld faces)\n", args.output.c_str(), args.shape.c_str(),
              static_cast<long long>(m.V.rows()), static_cast<long long>(m.F.rows()));
  return 0;
}

int run_subdivide(const SubdivideArgs& args) {
  check_writable_mesh_path(args.output);
  const MeshFile mesh = read_mesh(args.input);
  TriangleMesh m{mesh.V, mesh.F};
  for (int level = 0; level < args.levels; ++level) m = subdivide_midpoint(m.V, m.F);
  write_mesh(args.output, make_mesh_file(m.V, m.F), m.V);
  std::printf("wrote %s (%lld vertices, %lld faces)\n", args.output.c_str(),
              static_cast<long long>(m.V.rows()), static_cast<long long>(m.F.rows()));
  return 0;
}

}  // namespace cubist::cli
