// Running `cubist` on a hostile file and checking the properties every refusal must have, not
// its words: exit 1, no signal, one line that names the file, memory bounded by a small multiple
// of the file, done in bounded time, nothing written.
#pragma once

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <doctest/doctest.h>

namespace cubist::testing {

struct BoundedRun {
  int exit_code = -1;  // 128 + signal when killed
  std::string output;  // stdout and stderr
  long max_rss_kib = 0;
  double seconds = 0;
};

// `command` through sh, killed after 60 s (timeout(1)); the peak memory of the command from wait4.
inline BoundedRun run_bounded(const std::string& command) {
  BoundedRun run;
  const std::string output_file =
      (std::filesystem::temp_directory_path() / ("cubist-hostile-" + std::to_string(getpid()) + ".txt")).string();
  const auto start = std::chrono::steady_clock::now();
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const int out = open(output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (out < 0 || dup2(out, 1) < 0 || dup2(out, 2) < 0) _exit(127);
    execlp("timeout", "timeout", "-s", "KILL", "60", "/bin/sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  struct rusage usage {};
  REQUIRE(wait4(child, &status, 0, &usage) == child);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.max_rss_kib = usage.ru_maxrss;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  FILE* f = std::fopen(output_file.c_str(), "rb");
  REQUIRE(f != nullptr);
  char buffer[4096];
  while (size_t n = std::fread(buffer, 1, sizeof buffer, f)) run.output.append(buffer, n);
  std::fclose(f);
  std::filesystem::remove(output_file);
  return run;
}

// The sanitizers' shadow memory and quarantine make a process larger and slower.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr long kBaseRssKib = 400 * 1024;
inline constexpr double kSecondsAllowed = 20;
#else
inline constexpr long kBaseRssKib = 80 * 1024;
inline constexpr double kSecondsAllowed = 5;
#endif

// The properties of a refusal of `input` by `run`: exit 1, one line naming the file, memory at
// most a base plus 8 times the file, bounded time.
inline void check_refusal(const BoundedRun& run, const std::string& input) {
  CAPTURE(input);
  CAPTURE(run.output);
  CHECK(run.exit_code == 1);
  CHECK(run.output.find(input) != std::string::npos);
  CHECK(run.output.rfind("cubist: error: ", 0) == 0);
  CHECK(run.output.find('\n') == run.output.size() - 1);  // one line
  std::error_code error;
  const auto bytes = static_cast<long>(std::filesystem::file_size(input, error));
  CHECK(run.max_rss_kib <= kBaseRssKib + 8 * (error ? 0 : bytes) / 1024);
  CHECK(run.seconds < kSecondsAllowed);
}

}  // namespace cubist::testing
