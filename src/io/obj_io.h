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
// took twice the file's size again.
class TextLines {
public:
  void push_back(std::string_view line) {
    text_.append(line);
    ends_.push_back(text_.size());
  }
  std::size_t size() const { return ends_.size(); }
  std::size_t characters() const { return text_.size(); }
  bool empty() const { return ends_.empty(); }
  std::string_view operator[](std::size_t i) const {
    const std::size_t begin = i == 0 ? 0 : ends_[i - 1];
    return std::string_view(text_).substr(begin, ends_[i] - begin);
  }
  void reserve(std::size_t lines, std::size_t characters) {
    ends_.reserve(lines);
    text_.reserve(characters);
  }

private:
  std::string text_;
  std::vector<std::size_t> ends_;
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
