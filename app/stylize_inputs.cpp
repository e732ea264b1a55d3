// What `cubist stylize` reads besides the mesh, from its arguments: per-vertex lambda, pins, the
// cube's orientation (the files themselves are read by the library, cubist/control_files.h).
#include "stylize_inputs.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <Eigen/Geometry>

#include "cubist/control_files.h"
#include "cubist/error.h"
#include "cubist/lambda_field.h"

namespace cubist::cli {

namespace {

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
    options.coarse_levels = coarse_levels_option(args.coarse_levels);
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
  try {
    return choice_named(up_axis_choices(), up, "--up");
  } catch (const InputError& error) {
    throw UsageError(error.what());
  }
}

Weights weights_option(const std::string& text) {
  try {
    return choice_named(weights_choices(), text, "--weights");
  } catch (const InputError& error) {
    throw UsageError(error.what());
  }
}

int coarse_levels_option(const std::string& text) {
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
  if (!args.pin_file.empty()) {
    PinList pins = read_pins(args.pin_file, mesh.V);
    controls.pins = std::move(pins.vertices);
    controls.targets = std::move(pins.targets);
  }
  return controls;
}

std::shared_ptr<const PolyhedralStyle> style_polyhedron(const std::string& style) {
  if (is_named_style(style)) return named_style(style);
  std::error_code error;  // asked of the name, never by opening it (a FIFO would block the open)
  if (!std::filesystem::exists(style, error))
    throw UsageError("--style " + style + ": neither a named style (" + style_name_list() + ") nor a file");
  return read_style_file(style);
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
  if (!args.orientation_file.empty()) axes = read_orientations(args.orientation_file, n);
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
