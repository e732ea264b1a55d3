// Checks shared by the command-line suites (test_cli, test_cli_controls).
#pragma once

#include <filesystem>
#include <string>

#include <doctest/doctest.h>

#include "test_files.h"

namespace cubist::testing {

inline int line_count(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

// A failed run: non-zero exit, one line naming the problem, no output written.
inline void check_refused(const std::string& arguments, const std::string& expected,
                          const std::string& output_path) {
  const Run run = run_cubist(arguments);
  CAPTURE(arguments);
  CAPTURE(run.output);
  CHECK(run.exit_code != 0);
  CHECK(line_count(run.output) == 1);
  CHECK(run.output.find(expected) != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(output_path));
}

// `cubist stylize sample` with `options` is refused with `expected`, and writes nothing.
inline void check_option_refused(const TempDir& dir, const std::string& sample, const std::string& options,
                                 const std::string& expected) {
  check_refused("stylize '" + sample + "' -o '" + dir.file("x.obj") + "' " + options, expected,
                dir.file("x.obj"));
}

// `option` given a file holding `contents` is refused with `expected` (the file is bad.txt).
inline void check_bad_control_file(const TempDir& dir, const std::string& sample, const std::string& option,
                                   const std::string& contents, const std::string& expected) {
  write_text(dir.file("bad.txt"), contents);
  check_refused(
      "stylize '" + sample + "' -o '" + dir.file("x.obj") + "' " + option + " '" + dir.file("bad.txt") + "'",
      expected, dir.file("x.obj"));
}

}  // namespace cubist::testing
