// What `cubist stylize` reads besides the mesh: per-vertex lambda, pins, the cube's orientation.
#include "stylize_inputs.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <Eigen/Geometry>

#include "cubist/error.h"
#include "cubist/lambda_field.h"
#include "text_reader.h"

namespace cubist::cli {

namespace {

// Calls `line(tokens, where)` for each line of `path` that holds anything once its # comment is
// cut, with `where` = "path:line: " for messages.
template <class Line>
void for_each_data_line(const std::string& path, Line line) {
  const std::string file = read_whole_file(path);
  int number = 0;
  for (const std::string_view view : line_views(file)) {
    ++number;
    std::string text(view);
    if (const size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream fields(text);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    if (!tokens.empty()) line(tokens, path + ":" + std::to_string(number) + ": ");
  }
}

// A finite number, or an InputError at `where` naming `what` was expected.
double finite_number(const std::string& token, const std::string& where, const char* what) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value))
    throw InputError(where + "cannot read " + what + " from '" + token + "'");
  return value;
}

// The library's region reader, its errors naming the option.
LambdaRegion lambda_region_argument(const std::string& text) {
  try {
    return parse_lambda_region(text);
  } catch (const InputError& error) {
    throw UsageError(std::string("--lambda-region ") + error.what());
  }
}

Region orientation_region_argument(const std::string& text, std::vector<double>& angles) {
  try {
    return parse_region(text, 3, angles);
  } catch (const InputError& error) {
    throw UsageError(std::string("--orientation-region ") + error.what());
  }
}

}  // namespace

StylizeOptions stylize_options(const StylizeArgs& args) {
  // The regions are read again with the mesh; checked here so that a typo fails before the read.
  std::vector<double> angles;
  for (const std::string& text : args.lambda_regions) lambda_region_argument(text);
  for (const std::string& text : args.orientation_regions) orientation_region_argument(text, angles);
  if (args.mu <= 1.0) throw UsageError("--mu must be > 1, got " + std::to_string(args.mu));
  if (args.rho0 < 0.0) throw UsageError("--rho0 must be > 0");
  StylizeOptions options = args.plain ? StylizeOptions::plain() : StylizeOptions{};
  options.lambda = args.lambda;
  options.tolerance = args.tolerance;
  options.max_iterations = args.max_iterations;
  options.energy_tolerance = args.energy_tolerance;
  options.time_budget_s = args.time_budget_s;
  options.warm_start = !args.no_warm_start;
  if (!args.weights.empty()) options.weights = weights_option(args.weights);
  if (!args.plain || args.anchor != "auto") options.anchor = anchor_option(args.anchor);
  options.up_axis = up_axis(args.up, args.input);
  if (!args.plain) {
    options.anderson_history = args.anderson;
    options.hierarchy_levels = hierarchy_levels(args.hierarchy);
  }
  if (args.rho0 > 0.0) {  // an absolute penalty, as the authors' constants are
    options.admm = AdmmParameters{};
    options.admm_per_vertex_area = false;
    options.admm.rho0 = args.rho0;
  }
  options.admm.mu = args.mu;
  options.style.axes = cube_axes(args);
  if (!args.axis_weights.empty())
    options.style.weights = Eigen::Vector3d(args.axis_weights[0], args.axis_weights[1], args.axis_weights[2]);
  options.style.polyhedron = style_polyhedron(args.style);
  if (options.style.polyhedron && !args.axis_weights.empty())
    throw UsageError(
        "--axis-weights applies to the cube style; give a style file's faces their own distances");
  options.validate();
  return options;
}

StylizeOptions::Anchor anchor_option(const std::string& text) {
  try {
    return anchor_from_string(text);
  } catch (const InputError& error) {
    throw UsageError(std::string("--") + error.what());
  }
}

int up_axis(const std::string& up, const std::string& input) {
  if (up.empty()) {
    std::string ext = std::filesystem::path(input).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".stl" ? 2 : 1;
  }
  if (up == "x") return 0;
  if (up == "y") return 1;
  if (up == "z") return 2;
  throw UsageError("--up: x, y or z, got '" + up + "'");
}

Weights weights_option(const std::string& text) {
  if (text == "clamped") return Weights::clamped;
  if (text == "intrinsic") return Weights::intrinsic;
  if (text == "auto") return Weights::automatic;
  if (text == "cotan") return Weights::cotan;
  throw UsageError("--weights: cotan, clamped, intrinsic or auto, got '" + text + "'");
}

int hierarchy_levels(const std::string& text) {
  if (text == "auto") return StylizeOptions::automatic_levels;
  if (text == "off") return 0;
  int levels = -1;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), levels);
  if (error != std::errc() || end != text.data() + text.size() || levels < 0 || levels > 8)
    throw UsageError("auto, off or a number of coarse levels 0 .. 8, got '" + text + "'");
  return levels;
}

InputOptions input_options(const StylizeArgs& args) {
  if (!std::isfinite(args.weld_tolerance) || args.weld_tolerance < 0.0 || args.weld_tolerance > 0.1)
    throw UsageError("--weld-tolerance: a fraction of the bounding-box diagonal, 0 .. 0.1");
  InputOptions options;
  options.weld = !args.no_weld;
  options.weld_fraction = args.weld_tolerance;
  if (args.refine == "off" || (args.refine == "auto" && args.plain))
    options.refine = 0;
  else if (args.refine != "auto")
    options.refine = args.refine[0] - '0';  // one digit, as the option's check lets through
  return options;
}

namespace {
// Runs `make`, its InputError prefixed with the input's name.
template <class Make>
auto naming_input(const std::string& input, Make make) {
  try {
    return make();
  } catch (const InputError& error) {
    throw InputError(input + ": " + error.what());
  }
}
}  // namespace

PreparedMesh prepare_input(const StylizeArgs& args, const MeshFile& mesh) {
  const InputOptions options = input_options(args);
  return naming_input(args.input, [&] { return PreparedMesh(mesh.V, mesh.F, options); });
}

MeshStylizer input_stylizer(const StylizeArgs& args, PreparedMesh prepared, const StylizeOptions& options,
                            const StylizeControls& controls, const BackendFactory& backend) {
  return naming_input(args.input,
                      [&] { return MeshStylizer(std::move(prepared), options, controls, backend); });
}

StylizeControls read_controls(const StylizeArgs& args, const MeshFile& mesh, const StylizeOptions& options) {
  StylizeControls controls;
  controls.lambda = vertex_lambdas(args, mesh);
  controls.axes = vertex_axes(args, mesh, options.style.axes);
  if (!args.pin_file.empty()) read_pins(args.pin_file, mesh.V, controls.pins, controls.targets);
  return controls;
}

Eigen::VectorXd read_vertex_values(const std::string& path, int vertex_count) {
  std::vector<double> values;
  for_each_data_line(path, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 1) throw InputError(where + "expected one lambda per line");
    const double value = finite_number(tokens[0], where, "a lambda");
    if (value < 0.0) throw InputError(where + "lambda must be finite and >= 0, got " + tokens[0]);
    values.push_back(value);
  });
  if (static_cast<int>(values.size()) != vertex_count)
    throw InputError(path + ": " + std::to_string(values.size()) + " values for " +
                     std::to_string(vertex_count) + " vertices");
  return Eigen::Map<const Eigen::VectorXd>(values.data(), vertex_count);
}

std::shared_ptr<const PolyhedralStyle> style_polyhedron(const std::string& style) {
  if (is_named_style(style)) return named_style(style);
  std::error_code error;  // asked of the name, never by opening it (a FIFO would block the open)
  if (!std::filesystem::exists(style, error))
    throw UsageError("--style " + style + ": neither cube, octahedron, dodecahedron nor a file");
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> distances;
  std::vector<std::string> labels;
  for_each_data_line(style, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 3 && tokens.size() != 4)
      throw InputError(where + "expected 'x y z' or 'x y z distance', got " + std::to_string(tokens.size()) +
                       " fields");
    Eigen::Vector3d d;
    for (int c = 0; c < 3; ++c) d(c) = finite_number(tokens[c], where, "a direction component");
    directions.push_back(d);
    distances.push_back(tokens.size() == 4 ? finite_number(tokens[3], where, "a face distance") : 1.0);
    labels.push_back(where.substr(0, where.size() - 2));  // "path:line"
  });
  try {
    return std::make_shared<PolyhedralStyle>(style, directions, distances, labels);
  } catch (const InputError& e) {
    throw InputError(style + ": " + e.what());
  }
}

void read_pins(const std::string& path, const Vertices& V, std::vector<int>& vertices, Vertices& targets) {
  std::vector<Eigen::RowVector3d> positions;
  for_each_data_line(path, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 1 && tokens.size() != 4)
      throw InputError(where + "expected 'index' or 'index x y z', got " + std::to_string(tokens.size()) +
                       " fields");
    long index = -1;
    const auto [end, error] = std::from_chars(tokens[0].data(), tokens[0].data() + tokens[0].size(), index);
    if (error != std::errc() || end != tokens[0].data() + tokens[0].size())
      throw InputError(where + "cannot read a vertex index from '" + tokens[0] + "'");
    if (index < 0 || index >= V.rows())
      throw InputError(where + "vertex " + tokens[0] + " out of range (the mesh has " +
                       std::to_string(V.rows()) + " vertices, numbered from 0)");
    Eigen::RowVector3d p = V.row(index);
    for (size_t c = 1; c < tokens.size(); ++c)
      p(c - 1) = finite_number(tokens[c], where, "a finite coordinate");
    if (std::find(vertices.begin(), vertices.end(), static_cast<int>(index)) != vertices.end())
      throw InputError(where + "vertex " + tokens[0] + " is pinned twice");
    vertices.push_back(static_cast<int>(index));
    positions.push_back(p);
  });
  targets.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (size_t k = 0; k < positions.size(); ++k) targets.row(static_cast<Eigen::Index>(k)) = positions[k];
}

// Per-vertex lambda, where any of its options is given. Precedence: --lambda everywhere, then
// --lambda-colour (lambda times a colour channel), --lambda-attribute (a vertex property taken as
// lambda) and --lambda-file replace it, each over the one before, then each --lambda-region
// blends over the result in command-line order.
std::optional<Eigen::VectorXd> vertex_lambdas(const StylizeArgs& args, const MeshFile& mesh) {
  if (args.lambda_colour.empty() && args.lambda_attribute.empty() && args.lambda_file.empty() &&
      args.lambda_regions.empty())
    return {};
  const int n = static_cast<int>(mesh.V.rows());
  Eigen::VectorXd lambda = Eigen::VectorXd::Constant(n, args.lambda);
  auto attribute = [&](const std::string& name) -> const Eigen::VectorXd& {
    const auto found = mesh.vertex_attributes.find(name);
    if (found == mesh.vertex_attributes.end() || found->second.size() != n)
      throw InputError(args.input + ": no vertex attribute '" + name +
                       "' (OBJ: colours as v x y z r g b; PLY: a vertex property)");
    return found->second;
  };
  if (!args.lambda_colour.empty()) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> rgb(n, 3);
    if (mesh.vertex_attributes.count("red") == 0)
      throw InputError(args.input +
                       ": --lambda-colour needs a colour on every vertex (OBJ v x y z r g b, "
                       "or PLY red/green/blue)");
    rgb << attribute("red"), attribute("green"), attribute("blue");
    const double scale = rgb.maxCoeff() > 1.0 ? 1.0 / 255.0 : 1.0;
    const Eigen::Vector3d mix = args.lambda_colour == "red"     ? Eigen::Vector3d(1, 0, 0)
                                : args.lambda_colour == "green" ? Eigen::Vector3d(0, 1, 0)
                                : args.lambda_colour == "blue"  ? Eigen::Vector3d(0, 0, 1)
                                                                : Eigen::Vector3d(0.2126, 0.7152, 0.0722);
    lambda = args.lambda * scale * (rgb * mix);
    if (!(lambda.minCoeff() >= 0.0)) throw InputError(args.input + ": a vertex colour is negative");
  }
  if (!args.lambda_attribute.empty()) {
    lambda = attribute(args.lambda_attribute);
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(lambda(i)) || lambda(i) < 0.0)
        throw InputError(args.input + ": vertex " + std::to_string(i) + " has " + args.lambda_attribute +
                         " = " + std::to_string(lambda(i)) + ", not a lambda (finite, >= 0)");
  }
  if (!args.lambda_file.empty()) lambda = read_vertex_values(args.lambda_file, n);
  std::vector<LambdaRegion> regions;
  for (const std::string& text : args.lambda_regions) regions.push_back(lambda_region_argument(text));
  apply_regions(mesh.V, regions, lambda);
  return lambda;
}

namespace {
constexpr double degree = 3.14159265358979323846 / 180.0;
}  // namespace

// The cube's axes from --orientation (Euler, degrees) or --orientation-axis.
Eigen::Matrix3d cube_axes(const StylizeArgs& args) {
  if (!args.orientation.empty()) {
    for (double a : args.orientation)
      if (!std::isfinite(a)) throw UsageError("--orientation: angles must be finite");
    return euler_degrees(args.orientation[0], args.orientation[1], args.orientation[2]);
  }
  if (!args.orientation_axis.empty()) {
    const Eigen::Vector3d axis(args.orientation_axis[0], args.orientation_axis[1], args.orientation_axis[2]);
    if (!axis.allFinite() || !(axis.norm() > 1e-12) || !std::isfinite(args.orientation_axis[3]))
      throw UsageError("--orientation-axis: the axis must be a finite, non-zero direction");
    return Eigen::AngleAxisd(args.orientation_axis[3] * degree, axis.normalized()).toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

std::vector<Eigen::Matrix3d> vertex_axes(const StylizeArgs& args, const MeshFile& mesh,
                                         const Eigen::Matrix3d& global) {
  if (args.orientation_file.empty() && args.orientation_regions.empty()) return {};
  const int n = static_cast<int>(mesh.V.rows());
  std::vector<Eigen::Matrix3d> axes(n, global);
  if (!args.orientation_file.empty()) {
    int count = 0;
    for_each_data_line(
        args.orientation_file, [&](const std::vector<std::string>& tokens, const std::string& where) {
          if (tokens.size() != 3) throw InputError(where + "expected 'RX RY RZ' in degrees");
          double angle[3];
          for (int c = 0; c < 3; ++c) angle[c] = finite_number(tokens[c], where, "a finite angle");
          if (count >= n)
            throw InputError(where + "more lines than the mesh's " + std::to_string(n) + " vertices");
          axes[count++] = euler_degrees(angle[0], angle[1], angle[2]);
        });
    if (count != n)
      throw InputError(args.orientation_file + ": " + std::to_string(count) + " orientations for " +
                       std::to_string(n) + " vertices");
  }
  for (const std::string& text : args.orientation_regions) {
    std::vector<double> angles;
    const Region region = orientation_region_argument(text, angles);
    const Eigen::Quaterniond target(euler_degrees(angles[0], angles[1], angles[2]));
    for (int i = 0; i < n; ++i) {
      const double w = region_weight(region, mesh.V.row(i).transpose());
      if (w > 0.0) axes[i] = Eigen::Quaterniond(axes[i]).slerp(w, target).toRotationMatrix();
    }
  }
  return axes;
}

}  // namespace cubist::cli
