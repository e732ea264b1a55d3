// Files written whole or not at all.
#pragma once

#include <string>

namespace cubist {

// Writes `contents` to a temporary file in `path`'s folder and renames it over `path`, so that
// `path` is either untouched or complete (an interrupt or a full disk leaves no half file).
// Throws InputError naming the path when it cannot.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace cubist
