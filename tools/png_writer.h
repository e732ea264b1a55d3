// PNG files with libpng, written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cubist::cli {

// Writes RGBA8 pixels (rows top to bottom) as an 8-bit RGB PNG; throws InputError on failure.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace cubist::cli
