#include "png_writer.h"

#include <png.h>

#include "io/atomic_file.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "usage_error.h"

namespace cubist::cli {

namespace {
void append(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}
void flush(png_structp) {}
}  // namespace

void require_png_path(const std::string& path, const std::string& what) {
  if (path.size() < 5 || path.substr(path.size() - 4) != ".png") throw UsageError(path + ": " + what);
}

void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
  if (rgba.size() != 4 * static_cast<size_t>(width) * static_cast<size_t>(height))
    throw InternalError("write_png: pixel count does not match the size");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, nullptr);
    throw InternalError("libpng could not start");
  }
  std::string bytes;
  std::vector<uint8_t> row(3 * static_cast<size_t>(width));
  if (setjmp(png_jmpbuf(png))) {  // libpng reports errors by longjmp
    png_destroy_write_struct(&png, &info);
    throw InternalError("libpng failed to encode " + path);
  }
  png_set_write_fn(png, &bytes, append, flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) row[3 * x + c] = rgba[4 * (static_cast<size_t>(y) * width + x) + c];
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  write_file_atomically(path, bytes);
}

}  // namespace cubist::cli
