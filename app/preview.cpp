// `cubist preview`: the Stylizer running on its own thread (preview_solver.h), one iteration
// after another, and a window on the main thread drawing whatever positions are newest. Neither
// waits for the other: a large mesh keeps the window responsive (it redraws the last shape,
// orbiting and zooming at the display's rate) and a fast display does not hold the solver back
// (frames are capped, unchanged ones skipped, FIFO presentation waits on the window's thread).
#include "commands.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <cstdio>
#include <thread>

#include <Eigen/Geometry>

#include "backend_choice.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "stylize_inputs.h"

#ifdef CUBIST_HAVE_PREVIEW
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "png_writer.h"
#include "preview_input.h"
#include "preview_script.h"
#include "preview_shown.h"
#include "preview_solver.h"
#include "render_command.h"
#include "vulkan_error.h"
#include "vulkan_window.h"
#endif

namespace cubist::cli {

#ifdef CUBIST_HAVE_PREVIEW
namespace {

// Keys of --keys, one per frame; '.' is a frame without a key.
int scripted_key(char c) {
  switch (c) {
    case ' ':
      return GLFW_KEY_SPACE;
    case 'n':
      return GLFW_KEY_N;
    case 'r':
      return GLFW_KEY_R;
    case 'w':
      return GLFW_KEY_W;
    case 'f':
      return GLFW_KEY_F;
    case 'c':
      return GLFW_KEY_C;
    case 's':
      return GLFW_KEY_S;
    case 'h':
      return GLFW_KEY_H;
    case 'q':
      return GLFW_KEY_Q;
    case '+':
      return GLFW_KEY_UP;
    case '-':
      return GLFW_KEY_DOWN;
    case '<':
      return GLFW_KEY_LEFT;
    case '>':
      return GLFW_KEY_RIGHT;
    case '.':
      return GLFW_KEY_UNKNOWN;
    default:
      return -2;
  }
}

std::string default_save_path(const std::string& input) {
  const size_t dot = input.find_last_of('.');
  const size_t slash = input.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return input + "_preview.obj";
  return input.substr(0, dot) + "_preview" + input.substr(dot);
}

using Clock = std::chrono::steady_clock;

void show_status(vk::PreviewWindow& window, const PreviewStatus& status, const PreviewInput& input,
                 const std::string& path, std::string& title) {
  const char* state = status.finished ? "converged" : status.paused ? "paused" : "running";
  char text[512];
  std::snprintf(text, sizeof text, "cubist preview: %s | %s | iteration %d | reldV %.2e | %s | H: keys",
                path.c_str(), input.state().c_str(), status.iteration, status.reldV, state);
  if (title != text) window.set_title(title = text);
}

void screenshot(Shown& shown, const vk::PreviewWindow& window, const vk::RenderOptions& view,
                const std::string& path, bool quiet) {
  std::vector<uint8_t> pixels;
  shown.draw(view, &pixels);
  if (pixels.empty()) throw InputError("screenshot: the window has no size to take a picture of");
  write_png(path, window.width(), window.height(), pixels);
  if (!quiet) std::printf("wrote %s\n", path.c_str());
}

// --script's events, one a frame; `wait` holds its frame until the solver has converged on the
// controls sent last (or is paused).
class ScriptPlayer {
public:
  ScriptPlayer(std::vector<ScriptEvent> events, std::string path) : events_(std::move(events)), path_(std::move(path)) {}
  bool done() const { return next_ >= events_.size(); }

  void play(PreviewInput& input, PreviewSolver& solver, Shown& shown, vk::PreviewWindow& window,
            const vk::RenderOptions& view, bool quiet, PreviewTimeline* timeline) {
    if (done()) return;
    const ScriptEvent& event = events_[next_];
    const auto failed = [&](const char* what) {
      throw InputError(path_ + ":" + std::to_string(event.line) + ": " + what + " failed (see above)");
    };
    switch (event.kind) {
      case ScriptEvent::Kind::move:
        input.move(event.x, event.y);
        break;
      case ScriptEvent::Kind::down:
      case ScriptEvent::Kind::up:
        input.button(event.code, event.kind == ScriptEvent::Kind::down, event.mods, x_, y_);
        break;
      case ScriptEvent::Kind::wheel:
        input.scroll(event.notches, event.mods);
        break;
      case ScriptEvent::Kind::key:
        input.key(event.code, event.mods);
        break;
      case ScriptEvent::Kind::wait: {
        const PreviewStatus status = solver.status();
        // Settled on everything sent: the controls, and commands such as R (before the solver has
        // taken R, its status still speaks of the shape before).
        if (status.controls != input.controls_sent() || status.commands != solver.commands_sent() ||
            !(status.finished || status.paused))
          return;
        shown.take(solver);  // what it published last
        break;
      }
      case ScriptEvent::Kind::screenshot:
        screenshot(shown, window, view, event.path, quiet);
        break;
      case ScriptEvent::Kind::save_controls:
        if (!input.save_controls(event.path)) failed("save-controls");
        break;
      case ScriptEvent::Kind::save:
        if (!input.save_mesh(event.path)) failed("save");
        break;
    }
    if (event.kind == ScriptEvent::Kind::move) x_ = event.x, y_ = event.y;
    if (timeline) timeline->record("script", input.controls_sent(), event.line);  // done
    ++next_;
  }

private:
  std::vector<ScriptEvent> events_;
  std::string path_;
  size_t next_ = 0;
  double x_ = 0.0, y_ = 0.0;  // the scripted cursor
};

// Frames until the window closes (or --frames, or the script's end): a CPU implementation
// (lavapipe) draws on the cores the solver needs, so 20 frames a second there, 60 on a GPU. A
// frame whose picture would not change is not drawn at all (but one is, at least every half
// second, in case the window was uncovered). Returns the frames run.
int run_frames(const PreviewArgs& args, vk::PreviewWindow& window, PreviewSolver& solver, Shown& shown,
               vk::RenderOptions& view, PreviewInput& input, ScriptPlayer* script, PreviewTimeline* timeline) {
  const int rate = window.context().info().real_gpu ? 60 : 20;
  const auto frame_time = std::chrono::microseconds(1000000 / rate);
  vk::RenderOptions drawn = view;
  Clock::time_point last_draw = Clock::now(), next_frame = Clock::now();
  bool drawn_once = false;
  std::string title;
  int frames = 0;
  while (!input.closing() && !window.should_close() && (args.frames == 0 || frames < args.frames) &&
         !(script && script->done())) {
    if (timeline) timeline->record("frame", input.controls_sent());
    input.set_window_size(window.width(), window.height());
    window.poll();
    if (frames < static_cast<int>(args.keys.size()))
      if (const int key = scripted_key(args.keys[frames]); key != GLFW_KEY_UNKNOWN) input.key(key, 0);
    shown.take(solver);
    if (script) script->play(input, solver, shown, window, view, args.stylize.quiet, timeline);
    const PreviewStatus status = solver.status();
    show_status(window, status, input, args.stylize.input, title);
    if (!status.error.empty()) throw InputError("cubist preview: the solver stopped: " + status.error);
    // Anything moving: the drawn shape may be the display level's (preview_shown.h).
    const bool moving = input.dragging() || !(drawn == view) || (!status.finished && !status.paused);
    const bool reshaped = shown.update(moving);
    if (reshaped || !(drawn == view) || !drawn_once ||
        Clock::now() - last_draw > std::chrono::milliseconds(500)) {
      shown.draw(view);
      drawn = view;
      drawn_once = true;
      last_draw = Clock::now();
    }
    ++frames;
    next_frame += frame_time;
    std::this_thread::sleep_until(next_frame);
    if (Clock::now() > next_frame + 4 * frame_time) next_frame = Clock::now();
  }
  return frames;
}

std::unique_ptr<vk::PreviewWindow> open_window(const PreviewArgs& args, const vk::RenderOptions& view,
                                               PreviewInput& input) {
  vk::WindowInput events;
  events.key = [&input](int key, int mods) { input.key(key, mods); };
  events.button = [&input](int button, bool pressed, int mods, double x, double y) {
    input.button(button, pressed, mods, x, y);
  };
  events.move = [&input](double x, double y) { input.move(x, y); };
  events.scroll = [&input](double notches, int mods) { input.scroll(notches, mods); };
  try {
    return std::make_unique<vk::PreviewWindow>(
        view.width, view.height, "cubist preview",
        vk::ContextOptions{args.stylize.backend.device, args.stylize.backend.validation}, events);
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(std::string("cubist preview: ") + why.what());
  }
}

std::string stem_of(const std::string& path) {
  const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path;
  return path.substr(0, dot);
}

}  // namespace
#endif

int run_preview(const PreviewArgs& args) {
#ifndef CUBIST_HAVE_PREVIEW
  (void)args;
  throw InputError(
      "this cubist was built without GLFW (Debian: libglfw3-dev), so it has no preview window; "
      "cubist render draws PNGs without one");
#else
  StylizeOptions options = stylize_options(args.stylize);
  // The preview runs until reldV says done, and on again after every change: no iteration cap
  // unless one was asked for (but the most --max-iters takes, so the saved command can say it).
  constexpr int kNoCap = 1'000'000'000;
  if (!args.iteration_cap_given) options.max_iterations = kNoCap;
  ViewArgs look = args.look;
  look.up_axis = options.up_axis;
  vk::RenderOptions view = render_options(look);
  const std::string save_path =
      args.stylize.output.empty() ? default_save_path(args.stylize.input) : args.stylize.output;
  format_from_extension(save_path);
  if (!args.screenshot.empty()) require_png_path(args.screenshot, "--screenshot writes a .png file");
  for (char c : args.keys)
    if (scripted_key(c) == -2)
      throw InputError(std::string("--keys: unknown key '") + c + "' (use space n r w f c s h q + - < > .)");
  std::optional<ScriptPlayer> script;
  if (!args.script.empty()) script.emplace(read_script(args.script), args.script);
  apply_threads(args.stylize.threads);
  const MeshFile mesh = read_mesh(args.stylize.input, {.gltf_mesh = args.stylize.gltf_mesh});
  const BackendChoice backend = choose_backend(args.stylize.backend, mesh.V.rows());
  const VertexControls given = read_controls(args.stylize, mesh, options);
  const PreviewControls start = initial_controls(given, mesh.V.rows(), options.lambda);

  PreviewInputSettings settings{save_path,
                                stem_of(save_path) + "_controls",
                                args.stylize.quiet,
                                {args.stylize_options, args.orientation_options},
                                given.axes,
                                options.style.axes,
                                options.lambda};
  // The saved command solves as the preview does after R, to the same bits: with its iteration cap.
  if (!args.iteration_cap_given)
    settings.command_options.solver.insert(settings.command_options.solver.end(),
                                           {"--max-iters", std::to_string(kNoCap)});
  PreviewInput input(view, mesh, vk::bounds_of(mesh.V), std::move(settings), start);
  const std::unique_ptr<vk::PreviewWindow> window = open_window(args, view, input);
  if (!args.stylize.quiet) {
    if (!backend.note.empty()) std::fprintf(stderr, "cubist: note: %s\n", backend.note.c_str());
    std::printf("%s\n", kPreviewHelp);
  }
  std::optional<PreviewTimeline> timeline;
  if (!args.timing.empty()) timeline.emplace();
  PreviewTimeline* const timing = timeline ? &*timeline : nullptr;
  PreviewSolver solver(args, mesh, options, backend, given, start, timing);  // stopped and joined on every way out
  Shown shown(*window, mesh, input, timing);
  input.attach(solver, shown.positions());
  const int frames = run_frames(args, *window, solver, shown, view, input, script ? &*script : nullptr, timing);
  const int iterations = solver.status().iteration;
  if (!args.screenshot.empty()) screenshot(shown, *window, view, args.screenshot, args.stylize.quiet);
  if (!args.stylize.quiet) std::printf("closed after %d frames and %d iterations\n", frames, iterations);
  if (timeline) timeline->write(args.timing);
  if (const int errors = window->context().validation_errors() + backend.validation_errors(); errors > 0)
    throw InternalError(std::to_string(errors) + " Vulkan validation errors (see above)");
  return 0;
#endif
}

}  // namespace cubist::cli
