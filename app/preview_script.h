// `cubist preview --script FILE`: input events one a line, fed to the window through the path the
// real mouse and keyboard take (preview_input.h), one event a frame:
//   move X Y                  the cursor to pixel (X, Y), from the top left
//   down BUTTON [MODS]        press left, middle or right at the cursor; MODS: shift, ctrl, alt,
//   up BUTTON                 joined by + (ctrl+shift)
//   drag X0 Y0 X1 Y1 [STEPS]  the left button pressed at (X0, Y0), STEPS moves (default 10) to
//                             (X1, Y1), one a frame, and released; MODS may follow STEPS
//   wheel N [MODS]            N notches (negative: toward the user)
//   key K [MODS]              a letter or digit, or space, up, down, left, right, delete, escape
//   wait                      until the solver has converged on the controls as they are
//   screenshot FILE           the window as a PNG
//   save-controls PREFIX      PREFIX.pins, PREFIX.lambda and PREFIX.cmd (as the E key)
//   save FILE                 the mesh as shown
// Blank lines and # comments are skipped. The window closes after the last event.
#pragma once

#include <string>
#include <vector>

namespace cubist::cli {

struct ScriptEvent {
  enum class Kind { move, down, up, wheel, key, wait, screenshot, save_controls, save };
  Kind kind = Kind::move;
  double x = 0.0, y = 0.0;  // move
  int code = 0;             // down, up: the GLFW button; key: the GLFW key
  int mods = 0;             // GLFW_MOD_* bits
  double notches = 0.0;     // wheel
  std::string path;         // screenshot, save-controls, save
  int line = 0;             // in the script, for messages
};

// Throws InputError naming the file, the line and what is wrong with it.
std::vector<ScriptEvent> read_script(const std::string& path);

}  // namespace cubist::cli
