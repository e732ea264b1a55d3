// The command line's shared option rules and the solver options of stylize and preview.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"

namespace cubist::cli {

extern const CLI::Validator finite_nonnegative, finite_above_one, whole_nonnegative;

// --backend, --device and --validation (backend_choice.h).
void add_backend_options(CLI::App* command, BackendRequest& request);

// The options that set up the solver, shared by stylize and preview.
void add_solver_options(CLI::App* s, StylizeArgs& stylize);

// The options given to `preview` that `stylize` takes too, as `cubist stylize` arguments (for
// the command the preview's E key saves): with `orientation`, only the orientation's.
std::vector<std::string> stylize_arguments(const CLI::App& preview, const CLI::App& stylize, bool orientation);

}  // namespace cubist::cli
