// The window suites' display: xvfb-run, or empty after a visible skip (a failure under CI, where
// it must be installed).
#pragma once

#include <string>

#include <doctest/doctest.h>

#include "skip.h"
#include "test_files.h"

namespace cubist::testing {

inline std::string xvfb_run() {
  if (run_command("command -v xvfb-run").exit_code == 0) return "xvfb-run -a -s '-screen 0 1024x768x24' ";
  if (in_ci()) FAIL("xvfb-run is missing (Debian: xvfb); tools/setup.sh test installs it");
  CUBIST_SKIP("no xvfb-run (Debian: xvfb) to open the preview window under");
  return {};
}

}  // namespace cubist::testing
