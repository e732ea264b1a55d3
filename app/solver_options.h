// The command line's shared option rules and the solver options of stylize and preview.
#pragma once

#include <CLI/CLI.hpp>

#include "commands.h"

namespace cubist::cli {

extern const CLI::Validator finite_nonnegative, finite_above_one, whole_nonnegative;

// The options that set up the solver, shared by stylize and preview.
void add_solver_options(CLI::App* s, StylizeArgs& stylize);

}  // namespace cubist::cli
