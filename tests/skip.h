// A test that cannot run here (no shared meshes, no Vulkan device, no Xvfb) says SKIPPED and why,
// and passes; a suite all of whose test cases skipped exits with kSkippedExitCode, which CTest
// (SKIP_RETURN_CODE) reports as skipped rather than passed. Under CI=true the callers fail instead.
#pragma once

#include <doctest/doctest.h>

namespace cubist::testing {

inline constexpr int kSkippedExitCode = 77;

// Marks the running test case as skipped (test_main.cpp counts them).
void mark_skipped();

}  // namespace cubist::testing

// CUBIST_SKIP("no device: " << why): the message, and the mark. The caller returns.
#define CUBIST_SKIP(reason)              \
  do {                                   \
    MESSAGE("SKIPPED: " << reason);      \
    ::cubist::testing::mark_skipped();   \
  } while (false)
