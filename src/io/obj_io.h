// The OBJ reader and writer behind read_mesh and write_mesh, and what an OBJ keeps for writing
// it back line for line. Internal to the library.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cubist/mesh_io.h"

namespace cubist {

// The lines of a text file in one buffer: a file of millions of lines held as as many strings
// took twice the file's size again. Each line's end is kept in 32 bits (half of what a size_t
// takes: at 2.5M vertices 40 MB less), with the lines where the ends pass each multiple of 2^32
// noted beside them, so that a text of any length is held. `low_bits` below 32 is for the tests.
class TextLines {
public:
  explicit TextLines(int low_bits = 32) : low_bits_(low_bits) {}
  void push_back(std::string_view line) {
    text_.append(line);
    const std::size_t end = text_.size();
    while ((end >> low_bits_) > passes_.size()) passes_.push_back(ends_.size());
    ends_.push_back(static_cast<std::uint32_t>(end & ((std::size_t{1} << low_bits_) - 1)));
  }
  std::size_t size() const { return ends_.size(); }
  std::size_t characters() const { return text_.size(); }
  bool empty() const { return ends_.empty(); }
  std::string_view operator[](std::size_t i) const {
    const std::size_t begin = i == 0 ? 0 : end_of(i - 1);
    return std::string_view(text_).substr(begin, end_of(i) - begin);
  }
  void reserve(std::size_t lines, std::size_t characters) {
    ends_.reserve(lines);
    text_.reserve(characters);
  }

private:
  std::size_t end_of(std::size_t i) const {
    // The high part of line i's end: how many multiples of 2^low_bits lie at or before it.
    std::size_t high = 0;
    while (high < passes_.size() && passes_[high] <= i) ++high;
    return high << low_bits_ | ends_[i];
  }
  int low_bits_;
  std::string text_;
  std::vector<std::uint32_t> ends_;
  std::vector<std::size_t> passes_;  // [k]: the first line whose end is at least (k + 1) << low_bits
};

// The file's lines, and for each line what it holds. The text of a `v` line is not kept, nor
// that of a `vn` line some corner names: both are written again from the positions (and
// vertex_tail). Nor is that of an `f` line written exactly as `f 1 2 3` or `f 1//1 2//2 3//3`
// (absolute indices, one blank apart): a `face` line with empty text is written again from its
// polygon's corners. The k-th `v` line holds vertex k, the k-th `vn` line normal k, the k-th
// `f` line polygon k.
struct ObjData {
  enum class Line : std::uint8_t { other, vertex, normal, face };
  TextLines lines;
  std::vector<Line> line_kind;  // per line of `lines`
  TextLines vertex_tail;        // per vertex, what follows x y z on its `v` line (w, or r g b)
  // Per polygon corner, the 0-based normal index or -1; empty where no corner names a normal
  // (most large meshes have none: at a million vertices it would hold 24 MB of -1).
  std::vector<int> corner_normal;
  int normal_count = 0;  // `vn` lines
};

// The `mtllib` files an OBJ names, as written (relative to the OBJ's folder, or absolute).
std::vector<std::string> obj_material_libraries(const ObjData& data);

}  // namespace cubist
