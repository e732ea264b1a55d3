// Reading a glTF's accessors with every index, offset and stride checked against its buffers:
// a file can claim anything, and a claim past its bytes must be an error naming the file.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/gltf_io.h"

namespace cubist {

class GltfReader {
public:
  GltfReader(const std::string& path, tinygltf::Model& model) : path_(path), model_(model) {}

  const tinygltf::Model& model() const { return model_; }
  [[noreturn]] void fail(const std::string& what) const;

  // The accessor's elements as the bytes of one element each, checked to lie inside its buffer.
  struct Elements {
    const unsigned char* first = nullptr;
    size_t stride = 0;
    int count = 0;
    int component_type = 0;
    int buffer = -1;
    size_t begin = 0, element = 0;  // where the first element starts in the buffer, its size
  };
  Elements elements(int index, int type, const std::string& what) const;

  Eigen::Vector3d float3(const Elements& e, int i) const;
  // Component c of element i as a number: floats as they are, normalized integers in [0, 1].
  double component(const Elements& e, int i, int c) const;
  // The primitive's triangle corners (0 .. vertices - 1 without indices), each checked.
  std::vector<int> indices(const tinygltf::Primitive& p, int vertices, const std::string& what) const;

private:
  const std::string& path_;
  tinygltf::Model& model_;
};

// Writing back overwrites the position and normal accessors: none may share bytes with another
// accessor or an image, or writing would change that too.
void refuse_shared_bytes(const GltfData& data, const GltfReader& reader);

}  // namespace cubist
