// `cubist preview`: the Stylizer running on its own thread, one iteration after another, and a
// window on the main thread drawing whatever positions are newest. Neither waits for the other:
// the solver publishes each iteration's positions into a slot under a mutex held only for a copy,
// and the window takes the slot when it is fresh, so a large mesh keeps the window responsive
// (it redraws the last shape, orbiting and zooming at the display's rate) and a fast display
// does not hold the solver back (frames are capped, unchanged ones skipped, FIFO presentation
// waits on the window's thread). Controls go the other way as commands the solver applies
// between iterations.
#include "commands.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <numbers>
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

enum class Command { toggle_pause, step, reset, lambda_up, lambda_down, turn_left, turn_right };

// What the solver thread and the window share, all under `mutex`.
struct Shared {
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<Command> commands;  // window -> solver
  bool quit = false;
  Vertices latest;  // solver -> window
  bool fresh = false;
  int iteration = 0;
  double reldV = 0.0, lambda = 0.0, turn_deg = 0.0;
  bool paused = false, finished = false;
  std::string error;
};

// The solver thread: steps while running, applies commands in between, sleeps when paused or
// converged until a command comes.
void solve(const PreviewArgs& args, const MeshFile& mesh, const StylizeOptions& options,
           const BackendChoice& backend, Shared& shared) {
  try {
    const Weld weld = weld_input(args.stylize, mesh);
    const StylizeControls controls = welded_controls(read_controls(args.stylize, mesh, options), weld,
                                                     args.stylize.input);  // files read once
    double scale = 1.0, turn_deg = 0.0;
    bool paused = false;
    int steps = 0;
    auto fresh_stylizer = [&] {
      auto s = std::make_unique<Stylizer>(weld.V, weld.F, options, backend.factory);
      apply_controls(controls, *s);
      return s;
    };
    std::unique_ptr<Stylizer> stylizer = fresh_stylizer();
    auto apply_lambda = [&] {
      if (controls.lambda)
        stylizer->set_lambda(Eigen::VectorXd(scale * *controls.lambda));
      else
        stylizer->set_lambda(scale * options.lambda);
    };
    auto apply_turn = [&] {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(turn_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      std::vector<Eigen::Matrix3d> axes =
          controls.axes.empty() ? std::vector<Eigen::Matrix3d>(weld.V.rows(), options.style.axes)
                                : controls.axes;
      for (Eigen::Matrix3d& A : axes) A = turn * A;
      stylizer->set_vertex_axes(axes);
    };
    for (;;) {
      std::deque<Command> todo;
      {
        std::unique_lock lock(shared.mutex);
        shared.paused = paused;
        shared.finished = stylizer->finished();
        shared.wake.wait(lock, [&] {
          return shared.quit || !shared.commands.empty() || (!stylizer->finished() && (!paused || steps > 0));
        });
        if (shared.quit) return;
        todo.swap(shared.commands);
      }
      for (Command c : todo) {
        switch (c) {
          case Command::toggle_pause:
            paused = !paused;
            break;
          case Command::step:
            ++steps;
            break;
          case Command::reset:
            stylizer = fresh_stylizer();
            if (scale != 1.0) apply_lambda();
            if (turn_deg != 0.0) apply_turn();
            break;
          case Command::lambda_up:
            scale *= 1.25, apply_lambda();
            break;
          case Command::lambda_down:
            scale /= 1.25, apply_lambda();
            break;
          case Command::turn_left:
            turn_deg -= 15.0, apply_turn();
            break;
          case Command::turn_right:
            turn_deg += 15.0, apply_turn();
            break;
        }
      }
      {
        std::lock_guard lock(shared.mutex);
        shared.lambda = scale * options.lambda;
        shared.turn_deg = turn_deg;
        if (!todo.empty() && stylizer->iterations() == 0) {  // a restart shows at once
          shared.latest = weld.scatter(stylizer->positions());
          shared.fresh = true;
          shared.iteration = 0;
        }
      }
      if (stylizer->finished() || (paused && steps == 0)) continue;
      if (paused) --steps;
      const double reldV = stylizer->step().reldV;
      Vertices U = weld.scatter(stylizer->positions());
      std::lock_guard lock(shared.mutex);
      shared.latest = std::move(U);
      shared.fresh = true;
      shared.iteration = stylizer->iterations();
      shared.reldV = reldV;
    }
  } catch (const std::exception& error) {
    std::lock_guard lock(shared.mutex);
    shared.error = error.what();
    shared.finished = true;
  }
}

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
  const BackendChoice backend = choose_backend(args.stylize.backend);

  Shared shared;
  Vertices U = mesh.V;
  int frames = 0;
  bool closing = false;
  std::unique_ptr<vk::PreviewWindow> window;
  auto send = [&](Command c) {
    {
      std::lock_guard lock(shared.mutex);
      shared.commands.push_back(c);
    }
    shared.wake.notify_one();
  };
  auto on_key = [&](int key, int) {
    switch (key) {
      case GLFW_KEY_SPACE:
        send(Command::toggle_pause);
        break;
      case GLFW_KEY_N:
        send(Command::step);
        break;
      case GLFW_KEY_R:
        send(Command::reset);
        break;
      case GLFW_KEY_UP:
        send(Command::lambda_up);
        break;
      case GLFW_KEY_DOWN:
        send(Command::lambda_down);
        break;
      case GLFW_KEY_LEFT:
        send(Command::turn_left);
        break;
      case GLFW_KEY_RIGHT:
        send(Command::turn_right);
        break;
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
        // Called from inside GLFW's C event loop, which an exception must not cross.
        try {
          write_mesh(save_path, mesh, U);
          if (!args.stylize.quiet) std::printf("saved %s\n", save_path.c_str());
        } catch (const std::exception& error) {
          std::fprintf(stderr, "cubist: error: %s (the preview goes on)\n", error.what());
        }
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
  };
  vk::WindowInput input;
  input.key = on_key;
  input.drag = [&](double dx, double dy) {
    view.azimuth_deg -= 0.4 * dx;
    view.elevation_deg = std::clamp(view.elevation_deg + 0.4 * dy, -89.0, 89.0);
  };
  input.scroll = [&](double notches) {
    view.zoom = std::clamp(view.zoom * std::pow(1.1, notches), 0.1, 20.0);
  };
  try {
    window = std::make_unique<vk::PreviewWindow>(
        view.width, view.height, "cubist preview",
        vk::ContextOptions{args.stylize.backend.device, args.stylize.backend.validation}, input);
  } catch (const vk::VulkanUnavailable& why) {
    throw InputError(std::string("cubist preview: ") + why.what());
  }
  if (!args.stylize.quiet) {
    if (!backend.note.empty()) std::fprintf(stderr, "cubist: note: %s\n", backend.note.c_str());
    std::printf("%s\n", kKeyHelp);
  }

  std::thread solver(solve, std::cref(args), std::cref(mesh), std::cref(options), std::cref(backend),
                     std::ref(shared));
  struct Join {  // the solver stops and is joined on every way out of here
    Shared& shared;
    std::thread& thread;
    ~Join() {
      {
        std::lock_guard lock(shared.mutex);
        shared.quit = true;
      }
      shared.wake.notify_one();
      thread.join();
    }
  } join{shared, solver};

  using Clock = std::chrono::steady_clock;
  // The camera stays framed on the input, so that the shape's changes show against it.
  const Eigen::AlignedBox3d framing = vk::bounds_of(mesh.V);
  window->set_mesh(vk::mesh_corners(U, mesh.F));
  // New positions become new triangle corners at most every four times what that took, so a
  // mesh of millions of faces keeps the window turning smoothly with a shape a little behind.
  Clock::duration geometry_cost{};
  Clock::time_point geometry_time = Clock::now();
  bool unshown = false;  // positions newer than the corners the window has
  auto show_positions = [&] {
    const Clock::time_point start = Clock::now();
    window->set_mesh(vk::mesh_corners(U, mesh.F));
    geometry_time = Clock::now();
    geometry_cost = geometry_time - start;
    unshown = false;
  };
  std::string title, error;
  // A CPU implementation (lavapipe) draws on the cores the solver needs: 20 frames a second
  // there, 60 on a GPU. A frame whose picture would not change is not drawn at all (but one is,
  // at least every half second, in case the window was uncovered).
  const int rate = window->context().info().real_gpu ? 60 : 20;
  const auto frame_time = std::chrono::microseconds(1000000 / rate);
  vk::RenderOptions drawn = view;
  Clock::time_point last_draw = Clock::now(), next_frame = Clock::now();
  bool drawn_once = false;
  while (!closing && !window->should_close() && (args.frames == 0 || frames < args.frames)) {
    window->poll();
    if (frames < static_cast<int>(args.keys.size()))
      if (const int key = scripted_key(args.keys[frames]); key != GLFW_KEY_UNKNOWN) on_key(key, 0);
    {
      std::lock_guard lock(shared.mutex);
      if (shared.fresh) {
        std::swap(U, shared.latest);  // no copy under the lock; the solver overwrites the slot next
        shared.fresh = false;
        unshown = true;
      }
      error = shared.error;
      const char* state = shared.finished ? "converged" : shared.paused ? "paused" : "running";
      char text[256];
      std::snprintf(
          text, sizeof text,
          "cubist preview: %s | lambda %.3g | turn %+.0f deg | iteration %d | reldV %.2e | %s | H: keys",
          args.stylize.input.c_str(), shared.lambda, shared.turn_deg, shared.iteration, shared.reldV, state);
      if (title != text) window->set_title(title = text);
    }
    if (!error.empty()) throw InputError("cubist preview: the solver stopped: " + error);
    const bool reshaped = unshown && Clock::now() - geometry_time >= 4 * geometry_cost;
    if (reshaped) show_positions();
    if (reshaped || !(drawn == view) || !drawn_once ||
        Clock::now() - last_draw > std::chrono::milliseconds(500)) {
      window->draw(framing, view);
      drawn = view;
      drawn_once = true;
      last_draw = Clock::now();
    }
    ++frames;
    next_frame += frame_time;
    std::this_thread::sleep_until(next_frame);
    if (Clock::now() > next_frame + 4 * frame_time) next_frame = Clock::now();
  }
  int iterations = 0;
  {
    std::lock_guard lock(shared.mutex);
    iterations = shared.iteration;
  }
  if (!args.screenshot.empty()) {
    // One more frame, copied out of the swapchain image on its way to the screen.
    std::vector<uint8_t> pixels;
    if (unshown) show_positions();
    window->draw(framing, view, &pixels);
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
