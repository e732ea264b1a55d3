#include "solver_options.h"

#include <cmath>
#include <exception>
#include <set>
#include <string>

#include "cubist/error.h"
#include "stylize_inputs.h"

namespace cubist::cli {

// CLI11's own validators accept "nan" and "inf"; the solver checks ranges again, but a clear
// message at parse time is friendlier.
const CLI::Validator finite_nonnegative = CLI::Validator(
    [](const std::string& text) -> std::string {
      try {
        size_t used = 0;
        const double value = std::stod(text, &used);
        if (used != text.size() || !std::isfinite(value) || value < 0.0)
          return "must be a finite number >= 0, got '" + text + "'";
      } catch (const std::exception&) {
        return "must be a finite number >= 0, got '" + text + "'";
      }
      return {};
    },
    "NUMBER>=0");

const CLI::Validator finite_above_one = CLI::Validator(
    [](const std::string& text) -> std::string {
      try {
        size_t used = 0;
        const double value = std::stod(text, &used);
        if (used == text.size() && std::isfinite(value) && value > 1.0) return {};
      } catch (const std::exception&) {}
      return "must be a finite number > 1, got '" + text + "'";
    },
    "NUMBER>1");

const CLI::Validator whole_nonnegative = CLI::Validator(
    [](const std::string& text) -> std::string {
      try {
        size_t used = 0;
        const long value = std::stol(text, &used);
        if (used == text.size() && value >= 0 && value <= 1'000'000'000) return {};
      } catch (const std::exception&) {}
      return "must be a whole number from 0 to 1000000000, got '" + text + "'";
    },
    "INTEGER>=0");

void add_backend_options(CLI::App* command, BackendRequest& request) {
  command
      ->add_option_function<std::string>(
          "--backend",
          [&request](const std::string& name) {
            request.backend = choice_named(backend_choices(), name, "--backend");
          },
          "Where the local step runs: cpu, vulkan, or auto: a real GPU for meshes of " +
              std::to_string(kAutoGpuMinVertices) +
              " vertices or more where the kernel shows one (/dev/dri/renderD*, /dev/nvidiactl, "
              "/dev/dxg), else the CPU without starting Vulkan (lavapipe only when asked for)")
      ->check(CLI::IsMember(choice_names(backend_choices())))
      ->default_str(choice_name(backend_choices(), request.backend));
  command->add_option("--device", request.device, "Vulkan device index (see cubist devices)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--validation", request.validation,
                    "Enable the Vulkan validation layer; fail on any error it reports");
}

void add_solver_options(CLI::App* s, StylizeArgs& stylize) {
  s->add_option("--mesh", stylize.gltf_mesh,
                "glTF: stylize only the mesh of this name (default: every mesh of the file, as one)");
  s->add_option("--lambda", stylize.lambda, "Cubeness (0: unchanged; authors' default 0.2)")
      ->check(finite_nonnegative)
      ->capture_default_str();
  s->add_option("--tol", stylize.tolerance, "Stop when max|U - U_prev| / max|U - V| < tol")
      ->check(finite_nonnegative)
      ->capture_default_str();
  s->add_option("--max-iters", stylize.max_iterations, "Most local-global iterations")
      ->check(whole_nonnegative)
      ->capture_default_str();
  s->add_option("--threads", stylize.threads, "Threads (0: all cores)")
      ->check(whole_nonnegative)
      ->capture_default_str();
  s->add_option("--energy-tol", stylize.energy_tolerance,
                "Also stop when the relative energy change of an iteration is below this (0: off)")
      ->check(finite_nonnegative)
      ->capture_default_str();
  s->add_option("--time-budget", stylize.time_budget_s,
                "Also stop once the iterations took this many seconds (0: off)")
      ->check(finite_nonnegative)
      ->capture_default_str();
  s->add_option("--lambda-file", stylize.lambda_file,
                "Per-vertex cubeness: one number per line, one line per vertex (replaces --lambda and "
                "--lambda-colour)");
  s->add_option("--lambda-colour", stylize.lambda_colour,
                "Per-vertex cubeness from OBJ vertex colours (v x y z r g b): lambda times the "
                "channel (0..1, or 0..255 if any value exceeds 1)")
      ->check(CLI::IsMember({"red", "green", "blue", "luminance"}));
  s->add_option("--lambda-attribute", stylize.lambda_attribute,
                "Per-vertex cubeness from a PLY vertex property (or OBJ colour channel) by name, "
                "taken as lambda");
  s->add_option("--lambda-region", stylize.lambda_regions,
                "Lambda inside a region, blended over what is outside: sphere:CX,CY,CZ,R,LAMBDA[,FALLOFF] "
                "or box:X0,Y0,Z0,X1,Y1,Z1,LAMBDA[,FALLOFF], input coordinates; repeatable, applied in "
                "order after --lambda, --lambda-colour and --lambda-file")
      ->expected(1)
      ->allow_extra_args(false)
      ->take_all();
  s->add_option("--orientation", stylize.orientation,
                "Rotate the cube's axes by Euler angles in degrees, RX,RY,RZ (R = Rz Ry Rx)")
      ->delimiter(',')
      ->expected(3)
      ->allow_extra_args(false);
  s->add_option("--orientation-axis", stylize.orientation_axis,
                "Rotate the cube's axes about an axis: AX,AY,AZ,DEGREES")
      ->delimiter(',')
      ->expected(4)
      ->allow_extra_args(false)
      ->excludes("--orientation");
  s->add_option("--orientation-file", stylize.orientation_file,
                "Local orientations: one line 'RX RY RZ' (degrees) per vertex, replacing --orientation");
  s->add_option("--orientation-region", stylize.orientation_regions,
                "Turn the cube inside a region: sphere:CX,CY,CZ,R,RX,RY,RZ[,FALLOFF] or "
                "box:X0,Y0,Z0,X1,Y1,Z1,RX,RY,RZ[,FALLOFF]; blended (slerp) over the falloff; repeatable")
      ->expected(1)
      ->allow_extra_args(false)
      ->take_all();
  s->add_option("--style", stylize.style,
                "The polyhedron the normals turn toward: " + style_name_list() +
                    ", or a file with one line 'x y z [distance]' per pair of opposite face normals")
      ->capture_default_str();
  s->add_option("--axis-weights", stylize.axis_weights,
                "Cubeness per cube axis WX,WY,WZ (multiplies lambda; default 1,1,1)")
      ->delimiter(',')
      ->expected(3)
      ->allow_extra_args(false);
  s->add_option("--pin", stylize.pin_file,
                "Pin vertices: lines 'index' (held at rest) or 'index x y z' (moved there); indices "
                "from 0, positions in the input's frame. Default: one pin per connected component");
  s->add_option("--rho0", stylize.rho0,
                "ADMM's initial penalty, absolute (the authors' 1e-3); makes ADMM's constants absolute "
                "as under --plain (default: 0.5 times each vertex's area)")
      ->check(finite_nonnegative);
  s->add_option("--mu", stylize.mu, "ADMM's residual ratio for a penalty change")
      ->check(finite_above_one)
      ->capture_default_str();
  s->add_option("--anderson", stylize.anderson,
                "Anderson acceleration of the outer iteration: past steps combined (0: off)")
      ->check(CLI::Range(0, 32))
      ->capture_default_str();
  s->add_option("--coarse-levels", stylize.coarse_levels,
                "Coarse-to-fine: stylize simplified meshes first; auto (by the mesh's size), off, or a "
                "number of coarse levels")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            try {
              cubist::cli::coarse_levels_option(text);
            } catch (const cubist::InputError& e) {
              return e.what();
            }
            return {};
          },
          "auto|off|N"))
      ->capture_default_str();
  // The old name, refused with the new one rather than with "not an option".
  s->add_option_function<std::string>("--hierarchy", [](const std::string&) {
     throw CLI::ValidationError("--hierarchy", "renamed --coarse-levels");
   })->group("");
  s->add_option(
       "--refine", stylize.refine,
       "Solve a coarse mesh on a midpoint refinement and write the file's own vertices back: auto "
       "(a mesh whose vertex normals say little of its faces: under 1000 vertices and 9.5 degrees off, or 19 "
       "degrees at any size; up to about 8000 faces), off, or a number of steps 0 .. 5 (--plain: off)")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            if (text == "auto" || text == "off" || (text.size() == 1 && text[0] >= '0' && text[0] <= '5'))
              return {};
            return "auto, off or a number of midpoint steps 0 .. 5, got '" + text + "'";
          },
          "auto|off|N"))
      ->capture_default_str();
  s->add_option("--weld-tolerance", stylize.weld_tolerance,
                "Vertices closer than this fraction of the bounding-box diagonal are one vertex for the "
                "solve (seams, STL soups); every copy gets the solved position, the file keeps its layout")
      ->check(finite_nonnegative)
      ->capture_default_str();
  s->add_flag("--no-weld", stylize.no_weld,
              "Solve every vertex of the file on its own, copies at one position too");
  s->add_option("--anchor", stylize.anchor,
                "Where the result is placed, each piece (connected part) on its own: centroid (each piece's "
                "area-weighted centroid where it was, so parts stay together), bottom (each piece over its "
                "centroid, its lowest point along --up where it was); a piece with a --pin stays where its "
                "pins hold it under both. whole (the whole model's centroid, pieces may drift), pin (where "
                "the pins hold every piece: one default pin per piece), or auto: centroid (--plain: pin)")
      ->check([](const std::string& text) -> std::string {
        try {
          anchor_from_string(text);
          return {};
        } catch (const InputError& error) {
          return error.what();
        }
      })
      ->capture_default_str();
  s->add_option("--up", stylize.up,
                "The up axis for --anchor bottom, --render and the preview camera: x, y or z (default: z for "
                "STL, y otherwise)")
      ->check(CLI::IsMember(choice_names(up_axis_choices())));
  s->add_option(
       "--weights", stylize.weights,
       "Edge weights: cotan, clamped (no face's share below 0), intrinsic (intrinsic Delaunay "
       "cotangents), or auto (cotan where none is negative, else clamped); default auto, cotan with --plain")
      ->check(CLI::IsMember(choice_names(weights_choices())));
  s->add_flag("--plain", stylize.plain,
              "DESIGN.md's iteration exactly, as the authors run it: no Anderson acceleration, no coarse "
              "levels, their absolute ADMM constants")
      ->excludes("--anderson")
      ->excludes("--coarse-levels");
  s->add_flag("--no-warm-start", stylize.no_warm_start,
              "Restart ADMM from z = n, u = 0, rho0 every iteration (for studies)");
}

// The options given to `preview` that `stylize` takes too, as arguments: with `orientation`,
// only those of the orientation, else all but them, those the saved controls replace (pins,
// lambda), the output and the look of --render.
std::vector<std::string> stylize_arguments(const CLI::App& preview, const CLI::App& stylize,
                                           bool orientation) {
  static const std::set<std::string> replaced = {
      "--pin",   "--lambda-file", "--lambda-colour", "--lambda-attribute", "--lambda-region", "--output",
      "--quiet", "--size",        "--view",          "--shading",          "--camera",        "--edges",
      "--help"};
  static const std::set<std::string> orienting = {"--orientation", "--orientation-axis", "--orientation-file",
                                                  "--orientation-region"};
  std::vector<std::string> arguments;
  for (const CLI::Option* option : preview.get_options()) {
    const std::string name = option->get_name();
    if (option->count() == 0 || option->get_positional() || replaced.count(name) ||
        orienting.count(name) != (orientation ? 1 : 0) || !stylize.get_option_no_throw(name))
      continue;
    if (option->get_items_expected_max() == 0) {  // a flag
      arguments.push_back(name);
      continue;
    }
    // A list option (--orientation X,Y,Z) as one argument; a repeatable one (the regions) once
    // per value.
    const char delimiter = option->get_delimiter();
    std::string joined;
    for (const std::string& part : option->results()) {
      if (delimiter != '\0') {
        joined.append(joined.empty() ? "" : std::string(1, delimiter)).append(part);
      } else {
        arguments.push_back(name);
        arguments.push_back(part);
      }
    }
    if (delimiter != '\0') arguments.push_back(name), arguments.push_back(joined);
  }
  return arguments;
}

}  // namespace cubist::cli
