// What every harness shares: the input as a file (the readers take paths, as the command does),
// and the rule that a reader either reads or throws InputError; anything else is a bug.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "cubist/error.h"

namespace cubist::fuzz {

// A file of this process's own in the temporary folder, holding `size` bytes of `data`.
inline std::string input_file(const uint8_t* data, size_t size, const std::string& extension) {
  const std::string path = "/tmp/cubist-fuzz-" + std::to_string(getpid()) + extension;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

[[noreturn]] inline void broken_promise(const char* what) {
  std::fprintf(stderr, "cubist fuzz: broken promise: %s\n", what);
  std::abort();
}

inline void require(bool condition, const char* what) {
  if (!condition) broken_promise(what);
}

// Runs `read`; InputError is the expected way to refuse a file, any other exception aborts.
template <class Read>
void expect_read_or_input_error(Read read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cubist fuzz: %s\n", e.what());
    broken_promise("an exception other than InputError");
  }
}

}  // namespace cubist::fuzz
