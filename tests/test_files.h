// Small helpers shared by the suites that write files and run the `cubist` program.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <doctest/doctest.h>

#include "skip.h"

#include "cubist/error.h"
#include "cubist/mesh_io.h"

namespace cubist::testing {

// A fresh folder under the system's temporary folder, removed with its contents at scope exit.
class TempDir {
public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "cubist-test-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  int entry_count() const {
    int count = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(path_)) ++count;
    return count;
  }

private:
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `text` written to `path` and read as a mesh: the InputError's message, or "no error".
inline std::string reading_error(const std::string& path, const std::string& text) {
  write_text(path, text);
  try {
    read_mesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

struct Run {
  int exit_code;
  std::string output;  // stdout and stderr together
};

// Runs the cubist program with `arguments` (already shell-quoted where needed).
// Runs a shell command line, stdout and stderr together.
inline Run run_command(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string output;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), output};
}

inline Run run_cubist(const std::string& arguments) {
  return run_command(std::string("'") + CUBIST_EXE + "' " + arguments);
}

// Under CI (CI=true, as CI services set it) what a suite needs must be there: a missing device,
// tool or folder fails instead of skipping.
inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) != "" && std::string(ci) != "false" && std::string(ci) != "0";
}

// The shared folder of third-party meshes, or empty (with a visible message) when it is absent;
// under CI its absence fails the test.
inline std::filesystem::path shared_dir() {
  const char* override_dir = std::getenv("CUBIST_SHARED_DIR");
  const std::filesystem::path dir = override_dir ? override_dir : CUBIST_SHARED_DIR;
  if (!std::filesystem::exists(dir / "meshes") || !std::filesystem::exists(dir / "reference")) {
    if (in_ci()) FAIL("CI=true needs the shared meshes at " << dir.string() << " (or CUBIST_SHARED_DIR)");
    CUBIST_SKIP("no shared meshes at " << dir.string() << " (set CUBIST_SHARED_DIR to the folder)");
    return {};
  }
  return dir;
}

}  // namespace cubist::testing
