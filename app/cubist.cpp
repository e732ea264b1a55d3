// The `cubist` command line: cubic stylization of triangle meshes.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "io/atomic_file.h"
#include "commands.h"
#include "cubist/error.h"
#include "solver_options.h"
#include "start_environment.h"
#include "stylize_inputs.h"

namespace {

using cubist::cli::add_solver_options;
using cubist::cli::finite_nonnegative;
using cubist::cli::whole_nonnegative;
void add_quiet(CLI::App* command, bool& quiet) {
  command->add_flag("-q,--quiet", quiet, "Print nothing but errors");
}

void add_view_options(CLI::App* command, cubist::cli::ViewArgs& look) {
  command->add_option("--size", look.size, "Image size WxH (per mesh; preview: the window's)")
      ->capture_default_str();
  command->add_option("--view", look.view, "front, side, top, iso, or AZIMUTH,ELEVATION in degrees (z up)")
      ->capture_default_str();
  command->add_option("--shading", look.shading, "flat (facets) or smooth (vertex normals)")
      ->check(CLI::IsMember({"flat", "smooth"}))
      ->capture_default_str();
  command->add_option("--camera", look.camera, "orthographic or perspective (30 degree lens)")
      ->check(CLI::IsMember({"orthographic", "perspective"}))
      ->capture_default_str();
  command->add_flag("--edges", look.edges, "Draw the triangles' edges");
}


// The registry names the extensions (cubist/mesh_io.h); called, not a global, since the
// registry is another file's static data.
std::string mesh_formats() { return "(" + cubist::file_format_list() + ")"; }

CLI::App* add_stylize(CLI::App& app, cubist::cli::StylizeArgs& stylize) {
  auto* s = app.add_subcommand(
      "stylize", "Cubify a mesh (in: " + cubist::file_format_list() + "; out: the format of OUT's extension)");
  s->add_option("input", stylize.input, "Input mesh " + mesh_formats())->required();
  s->add_option("-o,--output", stylize.output, "Output mesh; format from its extension")->required();
  add_solver_options(s, stylize);
  s->add_option("--stats", stylize.stats,
                "Write run statistics and per-iteration records as JSON (-: to stdout)");
  s->add_option("--log", stylize.log, "Write the per-iteration records as CSV (-: to stdout)");
  s->add_option("--render", stylize.render,
                "Also draw the input and the result side by side into this PNG (Vulkan), as --size, --view, "
                "--shading, --camera and --edges say");
  add_quiet(s, stylize.quiet);
  cubist::cli::add_backend_options(s, stylize.backend);
  add_view_options(s, stylize.render_look);
  return s;
}

CLI::App* add_energy(CLI::App& app, cubist::cli::EnergyArgs& energy) {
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
      ->check(CLI::IsMember(cubist::choice_names(cubist::weights_choices())))
      ->capture_default_str();
  e->add_option("--frame", energy.frame,
                "Frame of DEFORMED: input (as REST), normalized (as the authors write it), or auto")
      ->check(CLI::IsMember({"auto", "input", "normalized"}))
      ->capture_default_str();
  add_quiet(e, energy.quiet);
  return e;
}

CLI::App* add_generate(CLI::App& app, cubist::cli::GenerateArgs& generate) {
  auto* g = app.add_subcommand("generate", "Write one of cubist's own sample meshes");
  g->add_option("shape", generate.shape, "blob, sphere, torus, bumpy (bumps at seven scales) or grid")
      ->capture_default_str();
  g->add_option("-o,--output", generate.output,
                "Output mesh " + mesh_formats() + ", format from its extension")
      ->required();
  g->add_option("--detail", generate.detail, "Subdivision level (blob and sphere: 10*4^N+2 vertices)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  g->add_option("--vertices", generate.vertices, "bumpy: about this many vertices (instead of --detail)")
      ->check(CLI::Range(10L, 50'000'000L));
  add_quiet(g, generate.quiet);
  return g;
}

CLI::App* add_subdivide(CLI::App& app, cubist::cli::SubdivideArgs& subdivide) {
  auto* d = app.add_subcommand("subdivide", "Midpoint-subdivide a triangle mesh (4x the faces per level)");
  d->add_option("input", subdivide.input, "Input mesh " + mesh_formats())->required();
  d->add_option("-o,--output", subdivide.output, "Output mesh, format from its extension")->required();
  d->add_option("--levels", subdivide.levels, "Subdivision steps")
      ->check(CLI::Range(1, 6))
      ->capture_default_str();
  add_quiet(d, subdivide.quiet);
  return d;
}

CLI::App* add_bench(CLI::App& app, cubist::cli::BenchArgs& bench) {
  auto* b = app.add_subcommand("bench", "Time the stylizer on the shared meshes and on subdivided ones");
  b->add_option(
      "--shared", bench.shared_dir,
      "Folder with meshes/ and reference/ (default: ../shared beside the source tree cubist was built from)");
  b->add_option("--meshes", bench.meshes, "Shared meshes to run (default: all)")
      ->delimiter(',')
      ->allow_extra_args(false);
  b->add_option("--scaling-mesh", bench.scaling_mesh, "Shared mesh to subdivide")->capture_default_str();
  b->add_option("--scaling-levels", bench.scaling_levels,
                "Midpoint subdivision steps (default 1,2,3; add 4 for about 2.5M vertices)")
      ->delimiter(',');
  b->add_option("--scaling-max-iters", bench.scaling_max_iterations, "Iteration cap on subdivided meshes")
      ->capture_default_str();
  b->add_option(
       "--large", bench.large_levels,
       "Whole runs to convergence on rockerArm subdivided these many times (e.g. 2,3), each in its own "
       "process with its peak memory")
      ->delimiter(',');
  b->add_option("--large-plain", bench.large_plain_levels,
                "Of those, the levels to run with --plain too, side by side")
      ->delimiter(',');
  b->add_option("--bumpy", bench.bumpy_vertices,
                "Also a whole run on `cubist generate bumpy` with about this many vertices (e.g. 1000000)")
      ->check(CLI::Range(0L, 50'000'000L));
  b->add_flag("--weights-study", bench.weights_study,
              "Only the edge weight schemes (--weights) against each other on the shared meshes as they are, "
              "simplified to a tenth and jittered in their tangent planes");
  b->add_flag(
      "--solve-study", bench.solve_study,
      "Only the global step (set-up, factor, solve) on the --scaling-mesh subdivided --scaling-levels times");
  b->add_flag("--load", bench.load,
              "Run the shared meshes again beside one busy loop per core (sh -c 'while :; do :; done'), "
              "started and stopped by the bench, and show loaded / idle");
  b->add_option("--threads", bench.threads, "Threads (0: all cores)")->check(whole_nonnegative);
  b->add_option("--json", bench.json, "Also write the table as JSON");
  cubist::cli::add_backend_options(b, bench.backend);
  return b;
}

CLI::App* add_render(CLI::App& app, cubist::cli::RenderArgs& render) {
  auto* r = app.add_subcommand("render",
                               "Draw meshes offscreen with Vulkan into a PNG, side by side with one camera");
  r->add_option("mesh", render.inputs, "Meshes " + mesh_formats())->required();
  r->add_option("-o,--output", render.output, "PNG to write")->required();
  r->add_option("--up", render.up, "The meshes' up axis: x, y or z (default: z for STL, y otherwise)")
      ->check(CLI::IsMember(cubist::choice_names(cubist::up_axis_choices())));
  add_view_options(r, render.look);
  r->add_option("--device", render.device, "Vulkan device index (see cubist devices)")
      ->check(CLI::NonNegativeNumber);
  add_quiet(r, render.quiet);
  return r;
}

CLI::App* add_preview(CLI::App& app, cubist::cli::PreviewArgs& preview) {
  auto* p = app.add_subcommand("preview", "Watch a mesh cubify in a window and steer it (GLFW, Vulkan)");
  p->add_option("input", preview.stylize.input, "Input mesh " + mesh_formats())->required();
  p->add_option("-o,--output", preview.stylize.output,
                "Where the S key saves the current mesh (default: INPUT_preview.EXT)");
  add_solver_options(p, preview.stylize);
  cubist::cli::add_backend_options(p, preview.stylize.backend);
  add_view_options(p, preview.look);
  p->add_option("--frames", preview.frames, "Close after this many frames (0: when the window is closed)")
      ->check(whole_nonnegative)
      ->capture_default_str();
  p->add_option(
      "--keys", preview.keys,
      "Press keys, one per frame from the first, for scripted runs: space n r w f c s h q, + - (lambda), "
      "< > (turn), . (none)");
  p->add_option("--script", preview.script,
                "Input events from a file, one a line (move, down, up, drag, wheel, key, wait, screenshot, "
                "save-controls, save; see cubist preview's H key), then close");
  p->add_option("--timing", preview.timing,
                "On closing, write when each control change was sent, solved and shown and each frame drawn "
                "(JSON lines, for tools/preview_bench.py)");
  p->add_option("--screenshot", preview.screenshot,
                "On closing, copy one last frame out of the window into this PNG");
  add_quiet(p, preview.stylize.quiet);
  return p;
}

// `cubist help [COMMAND]`: the same text as `cubist [COMMAND] --help`.
int run_help(const CLI::App& app, const std::string& topic) {
  // App::help() would follow the parsed subcommand, which is `help` itself.
  const auto formatter = app.get_formatter();
  if (topic.empty()) {
    std::fputs(formatter->make_help(&app, "cubist", CLI::AppFormatMode::Normal).c_str(), stdout);
    return 0;
  }
  for (const CLI::App* command : app.get_subcommands({}))
    if (command->get_name() == topic) {
      std::fputs(formatter->make_help(command, "cubist " + topic, CLI::AppFormatMode::Normal).c_str(),
                 stdout);
      return 0;
    }
  throw cubist::cli::UsageError("help: no command '" + topic + "'");
}

// The first word that is not an option names the command; one that names none is answered with
// the list, instead of CLI11's "a subcommand is required".
std::string unknown_command(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return {};
  std::string names;
  for (const CLI::App* command : app.get_subcommands({})) {
    if (command->get_name() == argv[1]) return {};
    names += (names.empty() ? "" : ", ") + command->get_name();
  }
  return std::string("unknown command '") + argv[1] + "' (commands: " + names + ")";
}

struct Commands {
  cubist::cli::StylizeArgs stylize;
  cubist::cli::EnergyArgs energy;
  cubist::cli::GenerateArgs generate;
  cubist::cli::SubdivideArgs subdivide;
  cubist::cli::BenchArgs bench;
  cubist::cli::RenderArgs render;
  cubist::cli::PreviewArgs preview;
  std::string help_topic;
};

int run_command(const CLI::App& app, Commands& args) {
  using namespace cubist::cli;
  const std::string name = app.get_subcommands().front()->get_name();
  if (name == "stylize") return run_stylize(args.stylize);
  if (name == "energy") return run_energy(args.energy);
  if (name == "generate") return run_generate(args.generate);
  if (name == "subdivide") return run_subdivide(args.subdivide);
  if (name == "bench") return run_bench(args.bench);
  if (name == "devices") return run_devices();
  if (name == "render") return run_render(args.render);
  if (name == "preview") {
    const CLI::App* preview = app.get_subcommand("preview");
    args.preview.iteration_cap_given = preview->get_option("--max-iters")->count() > 0;
    args.preview.stylize_options = stylize_arguments(*preview, *app.get_subcommand("stylize"), false);
    args.preview.orientation_options = stylize_arguments(*preview, *app.get_subcommand("stylize"), true);
    return run_preview(args.preview);
  }
  return run_help(app, args.help_topic);
}

// A message as the terminal should show it: control characters and bytes that are not UTF-8
// (from a hostile file's names and tokens) as \xNN, so that what is quoted can neither garble
// the terminal nor split the one line; a name in UTF-8 stays readable.
std::string printable(std::string_view message) {
  std::string out;
  const auto escape = [&](unsigned char byte) {
    char escaped[8];
    std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
    out += escaped;
  };
  for (size_t i = 0; i < message.size();) {
    const auto byte = static_cast<unsigned char>(message[i]);
    const size_t length = byte < 0x80 ? 1 : (byte >> 5) == 0x6 ? 2 : (byte >> 4) == 0xe ? 3 : (byte >> 3) == 0x1e ? 4 : 0;
    bool valid = length > 0 && i + length <= message.size() && (byte >= 0x20 || length > 1) && byte != 0x7f;
    for (size_t k = 1; valid && k < length; ++k) valid = (static_cast<unsigned char>(message[i + k]) >> 6) == 0x2;
    if (!valid) {
      escape(byte);
      ++i;
      continue;
    }
    out.append(message.substr(i, length));
    i += length;
  }
  return out;
}

extern "C" void remove_pending_output_and_exit(int signal_number) {
  cubist::remove_pending_output();
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

// The program's own signal handling (the library installs none): an interrupted write leaves no
// temporary file, and a file size limit (ulimit -f) makes a write fail with "file too large"
// instead of killing the process. A signal inherited as ignored (nohup's SIGHUP, a background
// SIGINT) stays ignored.
void install_signal_handlers() {
  for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    struct sigaction current {};
    if (sigaction(s, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
    std::signal(s, remove_pending_output_and_exit);
  }
  std::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace

int main(int argc, char** argv) {
  // Settings that are read before main. The `cubist` command (app/launcher.c) sets them before
  // it starts this program; started directly, it sets them here and starts itself again,
  // unless the user chose them:
  // - OpenMP threads that wait by spinning stall whenever one of them is preempted: with one
  //   busy process per core beside it, a bunny run took 0.76-5.2 s against 0.3 s idle
  //   (0.45-0.75 s waiting passively, idle unchanged).
  // - glibc's malloc asks for transparent huge pages for its large blocks (glibc 2.35 on; older
  //   ones ignore the tunable): a mesh's arrays are first written in 2 MiB pages instead of
  //   4 KiB ones. At 643k vertices reading the OBJ took 1.3-1.7 s instead of 3.8-4.7 s and the
  //   set-up 6.1-6.5 s instead of 8.7-8.9 s, for 15 MB more resident at the peak.
  // - one malloc arena for every thread: the factorisation and the ordering run on threads of
  //   their own, and what each frees in its own arena no other thread can reuse, so it was given
  //   back to the system and faulted in again elsewhere. Bumpy at a million vertices: 68k page
  //   faults instead of 175k, 1.9 s of system time instead of 2.4-3.7, peak 1759-1771 MB instead
  //   of 1885-1890; rockerArm x3 1084 MB instead of 1153. Outputs are the same. (Nothing
  //   allocates in the hot loops, so the threads do not wait on the one arena's lock.)
  // - the heap grows 16 MiB at a time and keeps blocks under 32 MiB (mmap_threshold), so that a
  //   small mesh's arrays, and the vectors that double while a file is read, land in memory the
  //   heap already has, in huge pages, instead of each being mapped fresh and faulted in one
  //   4 KiB page at a time (glibc starts at 128 KiB and raises its threshold only as blocks are
  //   freed). Spot with --max-iters 0: 19-21 ms instead of 26-27, 250-650 page faults instead
  //   of 930-960; a million vertices unchanged (18.1-18.7 s, 1497-1510 MiB).
  if (set_start_environment()) execv("/proc/self/exe", argv);  // returns only on failure: then run as we are
  install_signal_handlers();
  CLI::App app{"cubist: cubic stylization of triangle meshes (Liu & Jacobson 2019)", "cubist"};
  app.set_version_flag("--version", std::string("cubist ") + CUBIST_VERSION);
  app.require_subcommand(1);
  Commands args;
  add_stylize(app, args.stylize);
  add_energy(app, args.energy);
  add_generate(app, args.generate);
  add_subdivide(app, args.subdivide);
  add_bench(app, args.bench);
  app.add_subcommand("devices", "List the Vulkan devices with type, driver and limits");
  add_render(app, args.render);
  add_preview(app, args.preview);
  app.add_subcommand("help", "Print the help of cubist or of one command")
      ->add_option("command", args.help_topic, "The command");

  if (const std::string unknown = unknown_command(app, argc, argv); !unknown.empty()) {
    std::fprintf(stderr, "cubist: error: %s\n", unknown.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForVersion& version) {
    return app.exit(version);
  } catch (const CLI::ParseError& error) {
    const std::string help = argc > 1 && argv[1][0] != '-' ? std::string("cubist ") + argv[1] : "cubist";
    std::fprintf(stderr, "cubist: error: %s (see %s --help)\n", error.what(), help.c_str());
    return 2;
  }

  try {
    return run_command(app, args);
  } catch (const cubist::cli::UsageError& error) {
    std::fprintf(stderr, "cubist: error: %s (see cubist %s --help)\n", printable(error.what()).c_str(),
                 app.get_subcommands().front()->get_name().c_str());
    return 2;
  } catch (const cubist::InputError& error) {
    std::fprintf(stderr, "cubist: error: %s\n", printable(error.what()).c_str());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "cubist: error: out of memory\n");
    return 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cubist: internal error: %s\n", printable(error.what()).c_str());
    return 3;
  }
}
