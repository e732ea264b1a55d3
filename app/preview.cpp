// `cubist preview`: the Stylizer running on its own thread (preview_solver.h), one iteration
// after another, and a window on the main thread drawing whatever positions are newest. Neither
// waits for the other: a large mesh keeps the window responsive (it redraws the last shape,
// orbiting and zooming at the display's rate) and a fast display does not hold the solver back
// (frames are capped, unchanged ones skipped, FIFO presentation waits on the window's thread).
#include "commands.h"

#include <algorithm>
#include <chrono>
#include <climits>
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
#include "preview_solver.h"
#include "render_command.h"
#include "vulkan_error.h"
#include "vulkan_window.h"
#endif

namespace cubist::cli {

#ifdef CUBIST_HAVE_PREVIEW
namespace {

constexpr const char* kKeyHelp =
    "cubist preview keys: space pause/run, N one iteration while paused, R restart from the input, "
    "Up/Down lambda x1.25 or /1.25, Left/Right turn the cube 15 degrees about z, W edges, F flat/smooth, "
    "C orthographic/perspective, S save the mesh, H this help, Q or Esc close; drag to orbit, scroll to zoom";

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

// The window's keys: the solver's controls go to it, the look changes `view`, S saves the shape
// shown, Q and Esc close.
// The window exists before the solver and the shown positions (opening it is what fails
// usually), so those two are set once they exist, before the first frame polls for keys.
struct KeyHandler {
  vk::RenderOptions& view;
  const MeshFile& mesh;
  const std::string& save_path;
  bool quiet;
  PreviewSolver* solver = nullptr;
  const Vertices* shown = nullptr;
  bool closing = false;

  void operator()(int key) {
    switch (key) {
      case GLFW_KEY_SPACE:
        return solver->send(PreviewCommand::toggle_pause);
      case GLFW_KEY_N:
        return solver->send(PreviewCommand::step);
      case GLFW_KEY_R:
        return solver->send(PreviewCommand::reset);
      case GLFW_KEY_UP:
        return solver->send(PreviewCommand::lambda_up);
      case GLFW_KEY_DOWN:
        return solver->send(PreviewCommand::lambda_down);
      case GLFW_KEY_LEFT:
        return solver->send(PreviewCommand::turn_left);
      case GLFW_KEY_RIGHT:
        return solver->send(PreviewCommand::turn_right);
      case GLFW_KEY_W:
        view.edges = !view.edges;
        break;
      case GLFW_KEY_F:
        view.shading = view.shading == vk::Shading::flat ? vk::Shading::smooth : vk::Shading::flat;
        break;
      case GLFW_KEY_C:
        view.projection = view.projection == vk::Projection::orthographic ? vk::Projection::perspective
                                                                          : vk::Projection::orthographic;
        break;
      case GLFW_KEY_S:
        save();
        break;
      case GLFW_KEY_H:
        std::puts(kKeyHelp);
        break;
      case GLFW_KEY_Q:
      case GLFW_KEY_ESCAPE:
        closing = true;
        break;
      default:
        break;
    }
  }

  // Called from inside GLFW's C event loop, which an exception must not cross.
  void save() const {
    try {
      write_mesh(save_path, mesh, *shown);
      if (!quiet) std::printf("saved %s\n", save_path.c_str());
    } catch (const std::exception& error) {
      std::fprintf(stderr, "cubist: error: %s (the preview goes on)\n", error.what());
    }
  }
};

using Clock = std::chrono::steady_clock;

// What the window shows: the newest positions as triangle corners, framed on the input (so that
// the shape's changes show against it). New positions become new corners at most every four
// times what that took, so a mesh of millions of faces keeps the window turning smoothly with a
// shape a little behind.
class Shown {
public:
  Shown(vk::PreviewWindow& window, const MeshFile& mesh)
      : window_(window), mesh_(mesh), U_(mesh.V), framing_(vk::bounds_of(mesh.V)) {
    upload();
  }
  const Vertices& positions() const { return U_; }  // the newest taken from the solver
  void take(PreviewSolver& solver) { unshown_ |= solver.take_latest(U_); }
  // True when it uploaded new corners.
  bool update() {
    if (!unshown_ || Clock::now() - uploaded_ < 4 * upload_cost_) return false;
    upload();
    return true;
  }
  void draw(const vk::RenderOptions& view, std::vector<uint8_t>* screenshot = nullptr) {
    if (screenshot && unshown_) upload();
    window_.draw(framing_, view, screenshot);
  }

private:
  void upload() {
    const Clock::time_point start = Clock::now();
    window_.set_mesh(vk::mesh_corners(U_, mesh_.F));
    uploaded_ = Clock::now();
    upload_cost_ = uploaded_ - start;
    unshown_ = false;
  }

  vk::PreviewWindow& window_;
  const MeshFile& mesh_;
  Vertices U_;
  Eigen::AlignedBox3d framing_;
  bool unshown_ = false;  // positions newer than the corners the window has
  Clock::time_point uploaded_;
  Clock::duration upload_cost_{};
};

void show_status(vk::PreviewWindow& window, const PreviewStatus& status, const std::string& input,
                 std::string& title) {
  const char* state = status.finished ? "converged" : status.paused ? "paused" : "running";
  char text[256];
  std::snprintf(
      text, sizeof text,
      "cubist preview: %s | lambda %.3g | turn %+.0f deg | iteration %d | reldV %.2e | %s | H: keys",
      input.c_str(), status.lambda, status.turn_deg, status.iteration, status.reldV, state);
  if (title != text) window.set_title(title = text);
}

// Frames until the window closes (or --frames): a CPU implementation (lavapipe) draws on the
// cores the solver needs, so 20 frames a second there, 60 on a GPU. A frame whose picture would
// not change is not drawn at all (but one is, at least every half second, in case the window
// was uncovered). Returns the frames run.
int run_frames(const PreviewArgs& args, vk::PreviewWindow& window, PreviewSolver& solver, Shown& shown,
               vk::RenderOptions& view, KeyHandler& keys) {
  const int rate = window.context().info().real_gpu ? 60 : 20;
  const auto frame_time = std::chrono::microseconds(1000000 / rate);
  vk::RenderOptions drawn = view;
  Clock::time_point last_draw = Clock::now(), next_frame = Clock::now();
  bool drawn_once = false;
  std::string title;
  int frames = 0;
  while (!keys.closing && !window.should_close() && (args.frames == 0 || frames < args.frames)) {
    window.poll();
    if (frames < static_cast<int>(args.keys.size()))
      if (const int key = scripted_key(args.keys[frames]); key != GLFW_KEY_UNKNOWN) keys(key);
    shown.take(solver);
    const PreviewStatus status = solver.status();
    show_status(window, status, args.stylize.input, title);
    if (!status.error.empty()) throw InputError("cubist preview: the solver stopped: " + status.error);
    const bool reshaped = shown.update();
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

std::unique_ptr<vk::PreviewWindow> open_window(const PreviewArgs& args, vk::RenderOptions& view,
                                               KeyHandler& keys) {
  vk::WindowInput input;
  input.key = [&keys](int key, int) { keys(key); };
  input.drag = [&view](double dx, double dy) {
    view.azimuth_deg -= 0.4 * dx;
    view.elevation_deg = std::clamp(view.elevation_deg + 0.4 * dy, -89.0, 89.0);
  };
  input.scroll = [&view](double notches) {
    view.zoom = std::clamp(view.zoom * std::pow(1.1, notches), 0.1, 20.0);
  };
  try {
    return std::make_unique<vk::PreviewWindow>(
        view.width, view.height, "cubist preview",
        vk::ContextOptions{args.stylize.backend.device, args.stylize.backend.validation}, input);
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(std::string("cubist preview: ") + why.what());
  }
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
  // unless one was asked for.
  if (!args.iteration_cap_given) options.max_iterations = INT_MAX;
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
  apply_threads(args.stylize.threads);
  const MeshFile mesh = read_mesh(args.stylize.input, {.gltf_mesh = args.stylize.gltf_mesh});
  const BackendChoice backend = choose_backend(args.stylize.backend, mesh.V.rows());

  KeyHandler keys{view, mesh, save_path, args.stylize.quiet};
  const std::unique_ptr<vk::PreviewWindow> window = open_window(args, view, keys);
  if (!args.stylize.quiet) {
    if (!backend.note.empty()) std::fprintf(stderr, "cubist: note: %s\n", backend.note.c_str());
    std::printf("%s\n", kKeyHelp);
  }
  Shown shown(*window, mesh);
  PreviewSolver solver(args, mesh, options, backend);  // stopped and joined on every way out
  keys.solver = &solver;
  keys.shown = &shown.positions();
  const int frames = run_frames(args, *window, solver, shown, view, keys);
  const int iterations = solver.status().iteration;
  if (!args.screenshot.empty()) {
    // One more frame, copied out of the swapchain image on its way to the screen.
    std::vector<uint8_t> pixels;
    shown.draw(view, &pixels);
    if (pixels.empty()) throw InputError("--screenshot: the window has no size to take a picture of");
    write_png(args.screenshot, window->width(), window->height(), pixels);
    if (!args.stylize.quiet) std::printf("wrote %s\n", args.screenshot.c_str());
  }
  if (!args.stylize.quiet) std::printf("closed after %d frames and %d iterations\n", frames, iterations);
  if (const int errors = window->context().validation_errors() + backend.validation_errors(); errors > 0)
    throw InternalError(std::to_string(errors) + " Vulkan validation errors (see above)");
  return 0;
#endif
}

}  // namespace cubist::cli
