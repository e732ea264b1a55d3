#include "io/gltf_accessors.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "cubist/error.h"

namespace cubist {

void GltfReader::fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

GltfReader::Elements GltfReader::elements(int index, int type, const std::string& what) const {
  if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
    fail(what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = model_.accessors[index];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  if (a.type != type) fail(name + " has the wrong type");
  if (a.sparse.isSparse) fail(name + " is sparse, which cubist does not read");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model_.bufferViews.size()))
    fail(name + " has no buffer view (a compressed mesh?)");
  const tinygltf::BufferView& view = model_.bufferViews[a.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
    fail(name + ": buffer view " + std::to_string(a.bufferView) + " names no buffer");
  const size_t buffer_size = model_.buffers[view.buffer].data.size();
  const int component = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  const int components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  if (component <= 0 || components <= 0) fail(name + " has an unknown component type");
  const size_t element = static_cast<size_t>(component) * static_cast<size_t>(components);
  const size_t stride = view.byteStride > 0 ? view.byteStride : element;
  if (a.count == 0) fail(name + " is empty");
  // Counts beyond int are refused before anything is sized by them; every offset below is
  // computed with overflow checked (a count of 1e18 times a stride wraps round in size_t).
  if (a.count > static_cast<size_t>(std::numeric_limits<int>::max()))
    fail(name + " has " + std::to_string(a.count) + " elements, more than cubist reads (2^31 - 1)");
  if (stride < element) fail(name + "'s stride " + std::to_string(stride) + " is smaller than its elements");
  size_t span = 0, end = 0;  // end: one past its last element, from the view's start
  const bool overflows = __builtin_mul_overflow(a.count - 1, stride, &span) ||
                         __builtin_add_overflow(span, element, &span) ||
                         __builtin_add_overflow(span, a.byteOffset, &end);
  if (overflows || view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset ||
      a.byteOffset > view.byteLength || end > view.byteLength)
    fail(name + " reaches past the end of its buffer (" + std::to_string(buffer_size) + " bytes)");
  const unsigned char* base = model_.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset;
  return {base,
          stride,
          static_cast<int>(a.count),
          a.componentType,
          view.buffer,
          static_cast<size_t>(base - model_.buffers[view.buffer].data.data()),
          element};
}

Eigen::Vector3d GltfReader::float3(const Elements& e, int i) const {
  float xyz[3];
  std::memcpy(xyz, e.first + i * e.stride, sizeof xyz);
  return {xyz[0], xyz[1], xyz[2]};
}

double GltfReader::component(const Elements& e, int i, int c) const {
  const unsigned char* at = e.first + i * e.stride;
  switch (e.component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float value;
      std::memcpy(&value, at + 4 * c, 4);
      return value;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return at[c] / 255.0;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t value;
      std::memcpy(&value, at + 2 * c, 2);
      return value / 65535.0;
    }
  }
  return std::nan("");
}

std::vector<int> GltfReader::indices(const tinygltf::Primitive& p, int vertices,
                                     const std::string& what) const {
  std::vector<int> out;
  if (p.indices < 0) {
    for (int i = 0; i < vertices; ++i) out.push_back(i);
    return out;
  }
  const Elements e = elements(p.indices, TINYGLTF_TYPE_SCALAR, what + " indices");
  out.resize(e.count);
  for (int i = 0; i < e.count; ++i) {
    const unsigned char* at = e.first + i * e.stride;
    uint32_t value = 0;
    if (e.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE)
      value = *at;
    else if (e.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      uint16_t v16;
      std::memcpy(&v16, at, 2);
      value = v16;
    } else if (e.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      std::memcpy(&value, at, 4);
    else
      fail(what + ": indices must be unsigned bytes, shorts or ints");
    if (value >= static_cast<uint32_t>(vertices))
      fail(what + ": index " + std::to_string(value) + " is out of range (" + std::to_string(vertices) +
           " vertices)");
    out[i] = static_cast<int>(value);
  }
  return out;
}

namespace {

// Two accessors' bytes meet: their spans cross, unless they interleave in one stride.
bool share_bytes(const GltfReader::Elements& a, const GltfReader::Elements& b) {
  const size_t a_end = a.begin + (a.count - 1) * a.stride + a.element,
               b_end = b.begin + (b.count - 1) * b.stride + b.element;
  if (a.buffer != b.buffer || a_end <= b.begin || b_end <= a.begin) return false;
  if (a.stride != b.stride) return true;
  const size_t s = a.stride,
               gap = (b.begin % s + s - a.begin % s) % s;  // b's element after a's, within a stride
  return gap < a.element || s - gap < b.element;
}

}  // namespace

void refuse_shared_bytes(const GltfData& data, const GltfReader& reader) {
  for (const GltfSpan& span : data.spans)
    for (const GltfSpan& other : data.spans)
      for (const int normal : other.normal_accessors)
        if (normal == span.accessor)
          reader.fail("accessor " + std::to_string(normal) + " is both a POSITION and a NORMAL");
  std::vector<int> written;
  for (const GltfSpan& span : data.spans) {
    written.push_back(span.accessor);
    written.insert(written.end(), span.normal_accessors.begin(), span.normal_accessors.end());
  }
  std::sort(written.begin(), written.end());
  written.erase(std::unique(written.begin(), written.end()), written.end());
  const tinygltf::Model& model = reader.model();
  std::vector<GltfReader::Elements> all(model.accessors.size());  // count 0: not checked against
  for (size_t a = 0; a < all.size(); ++a) {
    try {
      all[a] = reader.elements(static_cast<int>(a), model.accessors[a].type, "accessor");
    } catch (const InputError&) {
      // an accessor no primitive reads need not be valid
    }
  }
  for (const int w : written) {
    const GltfReader::Elements& mine = all[w];
    for (int other = 0; other < static_cast<int>(all.size()); ++other) {
      if (other == w || all[other].count == 0) continue;
      if (share_bytes(mine, all[other]))
        reader.fail("accessor " + std::to_string(w) +
                    " (a position or normal, which cubist rewrites) shares bytes with accessor " +
                    std::to_string(other));
    }
    for (const tinygltf::Image& image : model.images) {
      if (image.bufferView < 0 || image.bufferView >= static_cast<int>(model.bufferViews.size())) continue;
      const tinygltf::BufferView& view = model.bufferViews[image.bufferView];
      const size_t end = mine.begin + (mine.count - 1) * mine.stride + mine.element;
      if (view.buffer == mine.buffer && view.byteOffset < end &&
          mine.begin < view.byteOffset + view.byteLength)
        reader.fail("accessor " + std::to_string(w) +
                    " (a position or normal, which cubist rewrites) shares bytes with an image");
    }
  }
}

}  // namespace cubist
