// Errors in the command's arguments, told apart from errors in its input files by the exit code.
#pragma once

#include "cubist/error.h"

namespace cubist::cli {

// A bad argument: a value outside its option's rule, an output format cubist does not write, a
// device that is not there. Reported as an InputError is, with exit code 2 (1: bad input files).
class UsageError : public InputError {
public:
  using InputError::InputError;
};

}  // namespace cubist::cli
