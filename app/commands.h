// The subcommands of the `cubist` program. Each returns the process exit code; errors are thrown
// as cubist::InputError / InternalError and reported by main.
#pragma once

#include <string>
#include <vector>

#include "backend_choice.h"
#include "usage_error.h"
#include "cubist/stylizer.h"
#include "cubist/weld.h"

namespace cubist::cli {

// How a mesh is drawn, for `cubist render`, `cubist preview` and `stylize --render`.
struct ViewArgs {
  std::string size = "800x600";         // WxH
  std::string view = "iso";             // front | side | top | iso | AZIMUTH,ELEVATION
  std::string shading = "flat";         // flat | smooth
  std::string camera = "orthographic";  // orthographic | perspective
  bool edges = false;
  int up_axis = 2;  // not an option of its own: the command's --up (stylize_inputs.h: up_axis)
};

struct StylizeArgs {
  std::string input, output, stats, log, lambda_file, pin_file, lambda_colour, lambda_attribute, render;
  std::string gltf_mesh;  // --mesh: one glTF mesh by name
  std::vector<std::string> lambda_regions, orientation_regions;
  std::string orientation_file, style = "cube";
  std::vector<double> orientation, orientation_axis, axis_weights;
  double lambda = 0.2, tolerance = 1e-3, energy_tolerance = 0.0, time_budget_s = 0.0;
  double rho0 = 0.0, mu = 10.0;  // rho0 0: the options' default
  int max_iterations = 1000, threads = 0, anderson = StylizeOptions{}.anderson_history;
  std::string coarse_levels = "auto";
  std::string weights;                           // empty: auto, or cotan with --plain
  std::string refine = "auto";  // auto | off | midpoint steps 0 .. 5 (--plain: off)
  double weld_tolerance = kDefaultWeldFraction;  // of the bounding-box diagonal
  bool no_weld = false;
  std::string anchor = "auto";  // auto | pin | centroid | bottom
  std::string up;               // x | y | z; empty: z for an STL input (printers), else y
  bool plain = false;
  bool quiet = false, no_warm_start = false;
  BackendRequest backend;
  ViewArgs render_look = {.size = "600x600"};  // of --render, per panel
};
int run_stylize(const StylizeArgs& args);

struct EnergyArgs {
  std::string rest, deformed;
  double lambda = 0.2;
  std::string style = "cube";     // as stylize's --style
  std::string frame = "auto";     // auto | input | normalized
  std::string weights = "cotan";  // as stylize's --weights
  bool quiet = false;             // no notes (the JSON is the result, printed anyway)
};
int run_energy(const EnergyArgs& args);

struct GenerateArgs {
  std::string shape = "blob", output;
  int detail = 4;
  long vertices = 0;  // bumpy only: about this many (0: from detail)
  bool quiet = false;
};
int run_generate(const GenerateArgs& args);

struct SubdivideArgs {
  std::string input, output;
  int levels = 1;
  bool quiet = false;
};
int run_subdivide(const SubdivideArgs& args);

struct RenderArgs {
  std::vector<std::string> inputs;  // drawn side by side with one camera
  std::string output, up;
  ViewArgs look;
  int device = -1;
  bool quiet = false;
};
int run_render(const RenderArgs& args);

// --threads: 0 leaves OpenMP's default (all cores); returns the count in effect.
int apply_threads(int threads);

// `cubist preview`: a window that shows the solver at work and steers it.
struct PreviewArgs {
  StylizeArgs stylize;               // the mesh, the solver's options and backend; output: where S saves
  ViewArgs look;                     // size: the window's
  int frames = 0;                    // close after this many frames (0: when the user closes the window)
  std::string keys;                  // scripted keys, one per frame from the first (see preview.cpp)
  std::string script;                // input events, one a line (preview_script.h)
  std::string timing;                // where the control changes' and frames' times go (preview_timeline.h)
  // The options given, as `cubist stylize` arguments, for the command the E key saves: the
  // solver's but the controls it writes files for, and the orientation's.
  std::vector<std::string> stylize_options, orientation_options;
  std::string screenshot;            // the last frame as a PNG, on closing
  bool iteration_cap_given = false;  // --max-iters on the command line; else no cap
};
int run_preview(const PreviewArgs& args);

struct BenchArgs {
  std::string shared_dir;           // holds meshes/ and reference/
  std::vector<std::string> meshes;  // names in shared/meshes; empty: all in reference.json
  std::string scaling_mesh = "rockerArm";
  std::vector<int> scaling_levels = {1, 2, 3};  // midpoint steps of rockerArm: about 40k, 160k, 640k vertices
  int scaling_max_iterations = 50;
  // Whole runs to convergence on large meshes, each in a child process of its own so that its
  // peak memory is its own: rockerArm subdivided these many times, the default against --plain
  // where plain is listed too, and a `cubist generate bumpy` mesh of this many vertices (0: none).
  std::vector<int> large_levels;
  std::vector<int> large_plain_levels;
  long bumpy_vertices = 0;
  bool load = false;           // the shared meshes again beside one busy loop per core
  bool weights_study = false;  // only the edge weight schemes against each other (weights_study.h)
  bool solve_study = false;    // only the global step on the subdivided meshes (solve_study.h)
  int threads = 0;
  std::string json;        // optional: the table as JSON
  BackendRequest backend;  // cpu, or vulkan to add the Vulkan columns
};
int run_bench(const BenchArgs& args);

}  // namespace cubist::cli
