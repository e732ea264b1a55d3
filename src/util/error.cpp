#include "cubist/error.h"

namespace cubist {

InternalError::InternalError(const std::string& message, std::source_location where)
    : std::runtime_error(message + " (" + where.file_name() + ":" + std::to_string(where.line()) + ")") {}

}  // namespace cubist
