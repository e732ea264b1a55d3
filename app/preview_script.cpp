#include "preview_script.h"

#include <charconv>
#include <cmath>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "cubist/error.h"
#include "io/text_reader.h"

namespace cubist::cli {

namespace {

constexpr long kMaxScriptBytes = 16L << 20;
constexpr int kMaxDragSteps = 100000;

struct LineReader {
  const std::string& where;  // "FILE:LINE"
  const std::vector<std::string_view>& tokens;

  // The message's parts appended one by one (GCC 12 warns falsely on chains of + here).
  template <class... Parts>
  [[noreturn]] void fail(const Parts&... parts) const {
    std::string message = where;
    message.append(": ");
    (message.append(std::string_view(parts)), ...);
    throw InputError(message);
  }

  double number(size_t k) const {
    double value = 0.0;
    const std::string_view t = tokens[k];
    const auto [end, error] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (error != std::errc() || end != t.data() + t.size() || !std::isfinite(value))
      fail("'", t, "' is not a finite number");
    return value;
  }
  void count(size_t least, size_t most, const char* usage) const {
    if (tokens.size() < least || tokens.size() > most) fail("expected '", usage, "'");
  }
  int button(size_t k) const {
    if (tokens[k] == "left") return GLFW_MOUSE_BUTTON_LEFT;
    if (tokens[k] == "middle") return GLFW_MOUSE_BUTTON_MIDDLE;
    if (tokens[k] == "right") return GLFW_MOUSE_BUTTON_RIGHT;
    fail("no button '", tokens[k], "' (left, middle or right)");
  }
  int mods(size_t k) const {
    if (k >= tokens.size()) return 0;
    int bits = 0;
    std::string_view rest = tokens[k];
    while (!rest.empty()) {
      const size_t plus = rest.find('+');
      const std::string_view name = rest.substr(0, plus);
      if (name == "shift")
        bits |= GLFW_MOD_SHIFT;
      else if (name == "ctrl")
        bits |= GLFW_MOD_CONTROL;
      else if (name == "alt")
        bits |= GLFW_MOD_ALT;
      else
        fail("no modifier '", name, "' (shift, ctrl, alt, joined by +)");
      rest = plus == std::string_view::npos ? std::string_view() : rest.substr(plus + 1);
    }
    return bits;
  }
  int key(size_t k) const {
    const std::string_view t = tokens[k];
    if (t.size() == 1 && std::isalpha(static_cast<unsigned char>(t[0])))
      return GLFW_KEY_A + (std::toupper(static_cast<unsigned char>(t[0])) - 'A');
    if (t.size() == 1 && std::isdigit(static_cast<unsigned char>(t[0]))) return GLFW_KEY_0 + (t[0] - '0');
    static const std::pair<const char*, int> named[] = {
        {"space", GLFW_KEY_SPACE}, {"up", GLFW_KEY_UP},         {"down", GLFW_KEY_DOWN},
        {"left", GLFW_KEY_LEFT},   {"right", GLFW_KEY_RIGHT},   {"delete", GLFW_KEY_DELETE},
        {"escape", GLFW_KEY_ESCAPE}, {"backspace", GLFW_KEY_BACKSPACE}};
    for (const auto& [name, code] : named)
      if (t == name) return code;
    fail("no key '", t, "' (a letter, a digit, space, up, down, left, right, delete, escape)");
  }
};

}  // namespace

std::vector<ScriptEvent> read_script(const std::string& path) {
  const std::string text = read_whole_file(path, kMaxScriptBytes);
  std::vector<ScriptEvent> events;
  int number = 0;
  for (const std::string_view raw : line_views(text)) {
    ++number;
    const std::string_view line = raw.substr(0, raw.find('#'));
    const std::vector<std::string_view> tokens = tokens_of(line);
    if (tokens.empty()) continue;
    const std::string where = std::string(path).append(":").append(std::to_string(number));
    const LineReader in{where, tokens};
    ScriptEvent event;
    event.line = number;
    const std::string_view word = tokens[0];
    if (word == "move") {
      in.count(3, 3, "move X Y");
      event.x = in.number(1), event.y = in.number(2);
    } else if (word == "down" || word == "up") {
      in.count(2, word == "down" ? 3 : 2, word == "down" ? "down BUTTON [MODS]" : "up BUTTON");
      event.kind = word == "down" ? ScriptEvent::Kind::down : ScriptEvent::Kind::up;
      event.code = in.button(1);
      event.mods = in.mods(2);
    } else if (word == "drag") {
      in.count(5, 7, "drag X0 Y0 X1 Y1 [STEPS [MODS]]");
      const double x0 = in.number(1), y0 = in.number(2), x1 = in.number(3), y1 = in.number(4);
      const double steps = tokens.size() > 5 ? in.number(5) : 10.0;
      if (steps < 1 || steps > kMaxDragSteps || steps != std::floor(steps))
        in.fail("STEPS must be a whole number 1 .. ", std::to_string(kMaxDragSteps));
      const int mods = in.mods(6);
      events.push_back({ScriptEvent::Kind::move, x0, y0, 0, 0, 0.0, {}, number});
      events.push_back({ScriptEvent::Kind::down, 0, 0, GLFW_MOUSE_BUTTON_LEFT, mods, 0.0, {}, number});
      for (int k = 1; k <= static_cast<int>(steps); ++k) {
        const double t = k / steps;
        events.push_back({ScriptEvent::Kind::move, x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0, 0, 0.0, {}, number});
      }
      event.kind = ScriptEvent::Kind::up;
      event.code = GLFW_MOUSE_BUTTON_LEFT;
    } else if (word == "wheel") {
      in.count(2, 3, "wheel N [MODS]");
      event.kind = ScriptEvent::Kind::wheel;
      event.notches = in.number(1);
      event.mods = in.mods(2);
    } else if (word == "key") {
      in.count(2, 3, "key K [MODS]");
      event.kind = ScriptEvent::Kind::key;
      event.code = in.key(1);
      event.mods = in.mods(2);
    } else if (word == "wait") {
      in.count(1, 1, "wait");
      event.kind = ScriptEvent::Kind::wait;
    } else if (word == "screenshot" || word == "save-controls" || word == "save") {
      in.count(2, 2, word == "screenshot" ? "screenshot FILE" : word == "save" ? "save FILE" : "save-controls PREFIX");
      event.kind = word == "screenshot" ? ScriptEvent::Kind::screenshot
                   : word == "save"     ? ScriptEvent::Kind::save
                                        : ScriptEvent::Kind::save_controls;
      event.path = std::string(tokens[1]);
    } else {
      in.fail("no event '", word, "' (move, down, up, drag, wheel, key, wait, screenshot, save-controls, save)");
    }
    events.push_back(std::move(event));
  }
  return events;
}

}  // namespace cubist::cli
