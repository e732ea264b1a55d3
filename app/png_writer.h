// PNG files with libpng, written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cubist::cli {

// Throws InputError "PATH: WHAT" unless `path` names a .png file (checked before any work).
void require_png_path(const std::string& path, const std::string& what);

// Writes RGBA8 pixels (rows top to bottom) as an 8-bit RGB PNG; throws InputError on failure.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace cubist::cli
