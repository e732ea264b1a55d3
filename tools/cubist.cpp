// The `cubist` command line: cubic stylization of triangle meshes.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "cubist/error.h"
#include "stylize_inputs.h"

namespace {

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

const CLI::Validator whole_nonnegative = CLI::Validator(
    [](const std::string& text) -> std::string {
      try {
        size_t used = 0;
        const long value = std::stol(text, &used);
        if (used == text.size() && value >= 0 && value <= 1'000'000'000) return {};
      } catch (const std::exception&) {
      }
      return "must be a whole number >= 0, got '" + text + "'";
    },
    "INTEGER>=0");

// The options that set up the solver, shared by stylize and preview.
void add_solver_options(CLI::App* s, cubist::cli::StylizeArgs& stylize) {
  s->add_option("--mesh", stylize.gltf_mesh,
                "glTF: stylize only the mesh of this name (default: every mesh of the file, as one)");
  s->add_option("--lambda", stylize.lambda, "Cubeness (0: unchanged; authors' default 0.2)")
      ->check(finite_nonnegative)->capture_default_str();
  s->add_option("--tol", stylize.tolerance, "Stop when max|U - U_prev| / max|U - V| < tol")
      ->check(finite_nonnegative)->capture_default_str();
  s->add_option("--max-iters", stylize.max_iterations, "Most local-global iterations")
      ->check(whole_nonnegative)->capture_default_str();
  s->add_option("--threads", stylize.threads, "Threads (0: all cores)")
      ->check(whole_nonnegative)->capture_default_str();
  s->add_option("--energy-tol", stylize.energy_tolerance,
                "Also stop when the relative energy change of an iteration is below this (0: off)")
      ->check(finite_nonnegative)->capture_default_str();
  s->add_option("--time-budget", stylize.time_budget_s,
                "Also stop once the iterations took this many seconds (0: off)")
      ->check(finite_nonnegative)->capture_default_str();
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
      ->expected(1)->allow_extra_args(false)->take_all();
  s->add_option("--orientation", stylize.orientation,
                "Rotate the cube's axes by Euler angles in degrees, RX,RY,RZ (R = Rz Ry Rx)")
      ->delimiter(',')->expected(3)->allow_extra_args(false);
  s->add_option("--orientation-axis", stylize.orientation_axis,
                "Rotate the cube's axes about an axis: AX,AY,AZ,DEGREES")
      ->delimiter(',')->expected(4)->allow_extra_args(false)->excludes("--orientation");
  s->add_option("--orientation-file", stylize.orientation_file,
                "Local orientations: one line 'RX RY RZ' (degrees) per vertex, replacing --orientation");
  s->add_option("--orientation-region", stylize.orientation_regions,
                "Turn the cube inside a region: sphere:CX,CY,CZ,R,RX,RY,RZ[,FALLOFF] or "
                "box:X0,Y0,Z0,X1,Y1,Z1,RX,RY,RZ[,FALLOFF]; blended (slerp) over the falloff; repeatable")
      ->expected(1)->allow_extra_args(false)->take_all();
  s->add_option("--style", stylize.style,
                "The polyhedron the normals turn toward: cube, octahedron, dodecahedron, or a file with "
                "one line 'x y z [distance]' per pair of opposite face normals")
      ->capture_default_str();
  s->add_option("--axis-weights", stylize.axis_weights,
                "Cubeness per cube axis WX,WY,WZ (multiplies lambda; default 1,1,1)")
      ->delimiter(',')->expected(3)->allow_extra_args(false);
  s->add_option("--pin", stylize.pin_file,
                "Pin vertices: lines 'index' (held at rest) or 'index x y z' (moved there); indices "
                "from 0, positions in the input's frame. Default: one pin per connected component");
  s->add_option("--rho0", stylize.rho0,
                "ADMM's initial penalty, absolute (the authors' 1e-3); makes ADMM's constants absolute "
                "as under --plain (default: 0.5 times each vertex's area)")
      ->check(finite_nonnegative);
  s->add_option("--mu", stylize.mu, "ADMM's residual ratio for a penalty change (> 1)")
      ->check(finite_nonnegative)->capture_default_str();
  s->add_option("--anderson", stylize.anderson,
                "Anderson acceleration of the outer iteration: past steps combined (0: off)")
      ->check(CLI::Range(0, 32))->capture_default_str();
  s->add_option("--hierarchy", stylize.hierarchy,
                "Coarse-to-fine: stylize simplified meshes first; auto (by the mesh's size), off, or a "
                "number of coarse levels")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            try {
              cubist::cli::hierarchy_levels(text);
            } catch (const cubist::InputError& e) {
              return e.what();
            }
            return {};
          },
          "auto|off|N"))
      ->capture_default_str();
  s->add_option("--weld-tolerance", stylize.weld_tolerance,
                "Vertices closer than this fraction of the bounding-box diagonal are one vertex for the "
                "solve (seams, STL soups); every copy gets the solved position, the file keeps its layout")
      ->check(finite_nonnegative)->capture_default_str();
  s->add_flag("--no-weld", stylize.no_weld, "Solve every vertex of the file on its own, copies at one position too");
  s->add_option("--anchor", stylize.anchor,
                "Where the result is placed: centroid (its area-weighted centroid where the input's was), "
                "bottom (centroid over the input's, lowest point along --up on the input's lowest), pin "
                "(where the pins hold it), or auto: pin when --pin is given, else centroid (--plain: pin)")
      ->check(CLI::IsMember({"auto", "pin", "centroid", "bottom"}))->capture_default_str();
  s->add_option("--up", stylize.up, "The up axis for --anchor bottom, --render and the preview camera: x, y or z (default: z for STL, y otherwise)")
      ->check(CLI::IsMember({"x", "y", "z"}));
  s->add_option("--weights", stylize.weights,
                "Edge weights: cotan, clamped (no face's share below 0), intrinsic (intrinsic Delaunay "
                "cotangents), or auto (cotan where none is negative, else clamped); default auto, cotan with --plain")
      ->check(CLI::IsMember({"cotan", "clamped", "intrinsic", "auto"}));
  s->add_flag("--plain", stylize.plain,
              "DESIGN.md's iteration exactly, as the authors run it: no Anderson acceleration, no coarse "
              "levels, their absolute ADMM constants")->excludes("--anderson")->excludes("--hierarchy");
  s->add_flag("--no-warm-start", stylize.no_warm_start,
              "Restart ADMM from z = n, u = 0, rho0 every iteration (for studies)");
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads that wait by spinning stall whenever one of them is preempted: with one busy
  // process per core beside it, a bunny run took 0.76-5.2 s against 0.3 s idle (0.45-0.75 s
  // waiting passively, idle unchanged). libgomp reads the policy before main, so it is set here
  // and the program started again, unless the user chose a policy.
  if (!std::getenv("OMP_WAIT_POLICY") && !std::getenv("GOMP_SPINCOUNT")) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then run as we are
  }
  using namespace cubist::cli;
  CLI::App app{"cubist: cubic stylization of triangle meshes (Liu & Jacobson 2019)", "cubist"};
  app.set_version_flag("--version", std::string("cubist ") + CUBIST_VERSION);
  app.require_subcommand(1);

  auto add_view_options = [](CLI::App* command, cubist::cli::ViewArgs& look) {
    command->add_option("--size", look.size, "Image size WxH (per mesh; preview: the window's)")->capture_default_str();
    command->add_option("--view", look.view, "front, side, top, iso, or AZIMUTH,ELEVATION in degrees (z up)")
        ->capture_default_str();
    command->add_option("--shading", look.shading, "flat (facets) or smooth (vertex normals)")
        ->check(CLI::IsMember({"flat", "smooth"}))->capture_default_str();
    command->add_option("--camera", look.camera, "orthographic or perspective (30 degree lens)")
        ->check(CLI::IsMember({"orthographic", "perspective"}))->capture_default_str();
    command->add_flag("--edges", look.edges, "Draw the triangles' edges");
  };
  StylizeArgs stylize;
  auto* s = app.add_subcommand("stylize", "Cubify a mesh (OBJ, OFF, PLY, STL or glTF in; the format of OUT's extension out)");
  s->add_option("input", stylize.input, "Input mesh (.obj, .off, .ply, .stl, .gltf or .glb)")->required();
  s->add_option("-o,--output", stylize.output, "Output mesh; format from its extension")->required();
  add_solver_options(s, stylize);
  s->add_option("--stats", stylize.stats, "Write run statistics and per-iteration records as JSON");
  s->add_option("--log", stylize.log, "Write the per-iteration records as CSV");
  s->add_option("--render", stylize.render, "Also draw the input and the result side by side into this PNG (Vulkan), as --size, --view, "
                "--shading, --camera and --edges say");
  s->add_flag("-q,--quiet", stylize.quiet, "Print nothing but errors");
  auto add_backend_options = [](CLI::App* command, cubist::cli::BackendRequest& request) {
    command->add_option("--backend", request.backend,
                        "Where the local step runs: auto (a GPU if there is one), cpu or vulkan")
        ->check(CLI::IsMember({"auto", "cpu", "vulkan"}))->capture_default_str();
    command->add_option("--device", request.device, "Vulkan device index (see cubist devices)")
        ->check(CLI::NonNegativeNumber);
    command->add_flag("--validation", request.validation,
                      "Enable the Vulkan validation layer; fail on any error it reports");
  };
  add_backend_options(s, stylize.backend);
  add_view_options(s, stylize.render_look);

  EnergyArgs energy;
  auto* e = app.add_subcommand(
      "energy", "Energy of DEFORMED against REST with rotations refitted, as JSON (normalised frame)");
  e->add_option("rest", energy.rest, "Rest mesh")->required();
  e->add_option("deformed", energy.deformed, "Deformed mesh with the same vertices")->required();
  e->add_option("--lambda", energy.lambda, "Cubeness")->check(finite_nonnegative)->capture_default_str();
  e->add_option("--style", energy.style, "The style the L1 term measures against (as stylize's --style)")
      ->capture_default_str();
  e->add_option("--weights", energy.weights,
                "Edge weights, as stylize's --weights (default cotan: the paper's energy, as the authors "
                "evaluate it; pass the run's own for the energy it minimised)")
      ->check(CLI::IsMember({"cotan", "clamped", "intrinsic", "auto"}))->capture_default_str();
  e->add_option("--frame", energy.frame,
                "Frame of DEFORMED: input (as REST), normalized (as the authors write it), or auto")
      ->check(CLI::IsMember({"auto", "input", "normalized"}))->capture_default_str();

  GenerateArgs generate;
  auto* g = app.add_subcommand("generate", "Write one of cubist's own sample meshes");
  g->add_option("shape", generate.shape, "blob, sphere, torus, bumpy (bumps at seven scales) or grid")
      ->capture_default_str();
  g->add_option("-o,--output", generate.output, "Output mesh (.obj or .off)")->required();
  g->add_option("--detail", generate.detail, "Subdivision level (blob and sphere: 10*4^N+2 vertices)")
      ->check(CLI::Range(0, 8))->capture_default_str();
  g->add_option("--vertices", generate.vertices, "bumpy: about this many vertices (instead of --detail)")
      ->check(CLI::Range(10L, 50'000'000L));

  SubdivideArgs subdivide;
  auto* d = app.add_subcommand("subdivide", "Midpoint-subdivide a triangle mesh (4x the faces per level)");
  d->add_option("input", subdivide.input, "Input mesh")->required();
  d->add_option("-o,--output", subdivide.output, "Output mesh")->required();
  d->add_option("--levels", subdivide.levels, "Subdivision steps")->check(CLI::Range(1, 6))
      ->capture_default_str();

  BenchArgs bench;
  auto* b = app.add_subcommand("bench", "Time the stylizer on the shared meshes and on subdivided ones");
  b->add_option("--shared", bench.shared_dir, "Folder with meshes/ and reference/ (default: ../shared)");
  b->add_option("--meshes", bench.meshes, "Shared meshes to run (default: all)")
      ->delimiter(',')->allow_extra_args(false);
  b->add_option("--scaling-mesh", bench.scaling_mesh, "Shared mesh to subdivide")->capture_default_str();
  b->add_option("--scaling-levels", bench.scaling_levels,
                "Midpoint subdivision steps (default 1,2,3; add 4 for about 2.5M vertices)")
      ->delimiter(',');
  b->add_option("--scaling-max-iters", bench.scaling_max_iterations,
                "Iteration cap on subdivided meshes")->capture_default_str();
  b->add_option("--large", bench.large_levels,
                "Whole runs to convergence on rockerArm subdivided these many times (e.g. 2,3), each in its own "
                "process with its peak memory")->delimiter(',');
  b->add_option("--large-plain", bench.large_plain_levels,
                "Of those, the levels to run with --plain too, side by side")->delimiter(',');
  b->add_option("--bumpy", bench.bumpy_vertices,
                "Also a whole run on `cubist generate bumpy` with about this many vertices (e.g. 1000000)")
      ->check(CLI::Range(0L, 50'000'000L));
  b->add_flag("--weights-study", bench.weights_study,
              "Only the edge weight schemes (--weights) against each other on the shared meshes as they are, "
              "simplified to a tenth and jittered in their tangent planes");
  b->add_flag("--solve-study", bench.solve_study,
              "Only the global step (set-up, factor, solve) on the --scaling-mesh subdivided --scaling-levels times");
  b->add_flag("--load", bench.load,
              "Run the shared meshes again beside one busy loop per core (sh -c 'while :; do :; done'), "
              "started and stopped by the bench, and show loaded / idle");
  b->add_option("--threads", bench.threads, "Threads (0: all cores)")->check(whole_nonnegative);
  b->add_option("--json", bench.json, "Also write the table as JSON");
  add_backend_options(b, bench.backend);

  auto* v = app.add_subcommand("devices", "List the Vulkan devices with type, driver and limits");

  RenderArgs render;
  auto* r = app.add_subcommand("render", "Draw meshes offscreen with Vulkan into a PNG, side by side with one camera");
  r->add_option("mesh", render.inputs, "Meshes (.obj, .off, .ply, .stl, .gltf or .glb)")->required();
  r->add_option("-o,--output", render.output, "PNG to write")->required();
  r->add_option("--up", render.up, "The meshes' up axis: x, y or z (default: z for STL, y otherwise)")
      ->check(CLI::IsMember({"x", "y", "z"}));
  add_view_options(r, render.look);
  r->add_option("--device", render.device, "Vulkan device index (see cubist devices)")->check(CLI::NonNegativeNumber);

  PreviewArgs preview;
  auto* p = app.add_subcommand("preview", "Watch a mesh cubify in a window and steer it (GLFW, Vulkan)");
  p->add_option("input", preview.stylize.input, "Input mesh (.obj, .off, .ply, .stl, .gltf or .glb)")->required();
  p->add_option("-o,--output", preview.stylize.output, "Where the S key saves the current mesh (default: INPUT_preview.EXT)");
  add_solver_options(p, preview.stylize);
  add_backend_options(p, preview.stylize.backend);
  add_view_options(p, preview.look);
  p->add_option("--frames", preview.frames, "Close after this many frames (0: when the window is closed)")
      ->check(whole_nonnegative)->capture_default_str();
  p->add_option("--keys", preview.keys,
                "Press keys, one per frame from the first, for scripted runs: space n r w f c s h q, + - (lambda), "
                "< > (turn), . (none)");
  p->add_option("--screenshot", preview.screenshot, "On closing, copy one last frame out of the window into this PNG");


  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForVersion& version) {
    return app.exit(version);
  } catch (const CLI::ParseError& error) {
    std::fprintf(stderr, "cubist: error: %s (see cubist --help)\n", error.what());
    return 2;
  }

  try {
    if (*s) return run_stylize(stylize);
    if (*e) return run_energy(energy);
    if (*g) return run_generate(generate);
    if (*d) return run_subdivide(subdivide);
    if (*b) return run_bench(bench);
    if (*v) return run_devices();
    if (*r) return run_render(render);
    if (*p) {
      preview.iteration_cap_given = p->get_option("--max-iters")->count() > 0;
      return run_preview(preview);
    }
  } catch (const cubist::InputError& error) {
    std::fprintf(stderr, "cubist: error: %s\n", error.what());
    return 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cubist: internal error: %s\n", error.what());
    return 3;
  }
  return 2;
}
