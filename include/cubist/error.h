// Errors that carry where they were raised. Library code throws; the command line turns them into
// one line on stderr and a non-zero exit, so nothing in the solver path ever aborts the process.
#pragma once

#include <source_location>
#include <stdexcept>
#include <string>

namespace cubist {

// A problem with what the user gave us (a file, a number, an option). `what()` is the message a
// user should see, already naming the file and line where there is one.
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A failure inside cubist that is not the input's fault (a factorisation that fails, an internal
// invariant). Carries the source location so a bug report points at the line.
class InternalError : public std::runtime_error {
public:
  explicit InternalError(const std::string& message,
                         std::source_location where = std::source_location::current());
};

// Throws InternalError when `condition` is false. Unlike assert it stays in release builds.
inline void check(bool condition, const char* message,
                  std::source_location where = std::source_location::current()) {
  if (!condition) throw InternalError(message, where);
}

}  // namespace cubist
