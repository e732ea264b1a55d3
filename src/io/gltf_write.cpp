#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "io/gltf_io.h"
#include "io/gltf_prepass.h"
#include "io/text_reader.h"
#include "geometry/vertex_geometry.h"

namespace cubist {

namespace {

namespace fs = std::filesystem;

unsigned char* element(tinygltf::Model& model, int accessor, int i) {
  const tinygltf::Accessor& a = model.accessors[accessor];
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  const size_t stride = a.ByteStride(view) > 0 ? static_cast<size_t>(a.ByteStride(view)) : 12;
  return model.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset + i * stride;
}

void store(unsigned char* at, const Eigen::Vector3d& v, Eigen::Vector3d& low, Eigen::Vector3d& high) {
  const float xyz[3] = {static_cast<float>(v(0)), static_cast<float>(v(1)), static_cast<float>(v(2))};
  std::memcpy(at, xyz, sizeof xyz);
  for (int c = 0; c < 3; ++c) {
    low(c) = std::min(low(c), static_cast<double>(xyz[c]));
    high(c) = std::max(high(c), static_cast<double>(xyz[c]));
  }
}

// Positions back into each span's accessor in its own frame, normals recomputed there (a normal
// goes from world to local by the transpose of the linear part), min and max as glTF wants them.
void put_positions(GltfData& data, const MeshFile& source, const Vertices& U) {
  tinygltf::Model& model = data.model;
  const Vertices normals = area_weighted_vertex_normals(U, source.F);
  for (const GltfSpan& span : data.spans) {
    const Eigen::Matrix4d local = span.world.inverse();
    const Eigen::Matrix3d normal_to_local = span.world.topLeftCorner<3, 3>().transpose();
    Eigen::Vector3d low = Eigen::Vector3d::Constant(HUGE_VAL), high = -low;
    for (int i = 0; i < span.count; ++i) {
      const Eigen::Vector3d p = U.row(span.first_vertex + i).transpose();
      store(element(model, span.accessor, i), (local * p.homogeneous()).hnormalized(), low, high);
    }
    model.accessors[span.accessor].minValues = {low(0), low(1), low(2)};
    model.accessors[span.accessor].maxValues = {high(0), high(1), high(2)};
    for (const int accessor : span.normal_accessors) {
      Eigen::Vector3d nlow = Eigen::Vector3d::Constant(HUGE_VAL), nhigh = -nlow;
      for (int i = 0; i < span.count; ++i) {
        Eigen::Vector3d n = normal_to_local * normals.row(span.first_vertex + i).transpose();
        n = n.norm() > 0 ? n.normalized() : Eigen::Vector3d::UnitZ();
        store(element(model, accessor, i), n, nlow, nhigh);
      }
      if (!model.accessors[accessor].minValues.empty())
        model.accessors[accessor].minValues = {nlow(0), nlow(1), nlow(2)};
      if (!model.accessors[accessor].maxValues.empty())
        model.accessors[accessor].maxValues = {nhigh(0), nhigh(1), nhigh(2)};
    }
  }
  for (const int mesh : data.meshes)
    for (tinygltf::Primitive& primitive : model.meshes[mesh].primitives)
      primitive.attributes.erase("TANGENT");
}

int add_view(tinygltf::Model& model, const void* bytes, size_t size, int target) {
  std::vector<unsigned char>& buffer = model.buffers[0].data;
  buffer.resize((buffer.size() + 3) / 4 * 4);  // accessors of 4-byte components stay aligned
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.size();
  view.byteLength = size;
  if (target != 0) view.target = target;
  buffer.insert(buffer.end(), static_cast<const unsigned char*>(bytes),
                static_cast<const unsigned char*>(bytes) + size);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

// Rows of X as float VEC2, VEC3 (by its width), with their bounds.
int add_float_accessor(tinygltf::Model& model, const Eigen::MatrixXd& X) {
  std::vector<float> values(X.size());
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index c = 0; c < X.cols(); ++c) values[X.cols() * i + c] = static_cast<float>(X(i, c));
  tinygltf::Accessor a;
  a.bufferView = add_view(model, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = X.cols() == 2 ? TINYGLTF_TYPE_VEC2 : TINYGLTF_TYPE_VEC3;
  a.count = X.rows();
  const Eigen::MatrixXf Xf = X.cast<float>();
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    a.minValues.push_back(Xf.col(c).minCoeff());
    a.maxValues.push_back(Xf.col(c).maxCoeff());
  }
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

// A glTF of one mesh, for a source in another format.
tinygltf::Model new_model(const MeshFile& source, const Vertices& U) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "cubist";
  model.buffers.emplace_back();
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = add_float_accessor(model, U);
  primitive.attributes["NORMAL"] =
      add_float_accessor(model, area_weighted_vertex_normals(U, source.F, source.seam_copy_of));
  if (source.texcoords.rows() == U.rows())
    primitive.attributes["TEXCOORD_0"] = add_float_accessor(model, source.texcoords);
  if (source.colours.rows() == U.rows())
    primitive.attributes["COLOR_0"] = add_float_accessor(model, source.colours);
  const std::vector<uint32_t> indices(source.F.data(), source.F.data() + source.F.size());
  tinygltf::Accessor a;
  a.bufferView = add_view(model, indices.data(), indices.size() * sizeof(uint32_t),
                          TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = indices.size();
  model.accessors.push_back(a);
  primitive.indices = static_cast<int>(model.accessors.size()) - 1;
  tinygltf::Mesh mesh;
  mesh.name = fs::path(source.path).stem().string();
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  model.scenes.push_back(tinygltf::Scene{});
  model.scenes[0].nodes = {0};
  model.defaultScene = 0;
  return model;
}

// A .glb holds one binary buffer: every buffer of the model becomes a part of it.
void merge_buffers(tinygltf::Model& model) {
  if (model.buffers.size() == 1 && model.buffers[0].uri.empty()) return;
  std::vector<size_t> start;
  tinygltf::Buffer merged;
  for (const tinygltf::Buffer& buffer : model.buffers) {
    merged.data.resize((merged.data.size() + 7) / 8 * 8);  // keeps every view's alignment
    start.push_back(merged.data.size());
    merged.data.insert(merged.data.end(), buffer.data.begin(), buffer.data.end());
  }
  for (tinygltf::BufferView& view : model.bufferViews) {
    view.byteOffset += start[view.buffer];
    view.buffer = 0;
  }
  model.buffers = {merged};
}

// External images stay where they are: their URIs, relative to the source, are made relative to
// the new file.
void rebase_images(tinygltf::Model& model, const std::string& from, const std::string& to) {
  const fs::path from_dir = fs::absolute(from).parent_path(), to_dir = fs::absolute(to).parent_path();
  if (from_dir == to_dir) return;
  for (tinygltf::Image& image : model.images) {
    if (image.uri.empty() || image.uri.rfind("data:", 0) == 0 || image.uri.find("://") != std::string::npos ||
        fs::path(image.uri).is_absolute())
      continue;
    image.uri = fs::relative(from_dir / image.uri, to_dir).generic_string();
  }
}

// The image loader kept the encoded bytes of images held in data URIs: they go into a buffer
// view of their own, as a .glb holds images. Other images keep their URI or buffer view.
void embed_data_uri_images(tinygltf::Model& model) {
  for (tinygltf::Image& image : model.images) {
    if (!image.uri.empty() || image.image.empty() || image.bufferView >= 0) continue;
    if (model.buffers.empty()) model.buffers.emplace_back();
    image.bufferView = add_view(model, image.image.data(), image.image.size(), 0);
    if (image.mimeType.empty()) image.mimeType = "image/png";
    image.image.clear();
  }
}

// Images are written as the file had them: nothing to encode.
bool leave_image(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
  return false;
}

// tinygltf writes an object that ends up empty (a scene without nodes) as null, which no reader
// takes, tinygltf's included: back to an empty object. Extras, the user's own, stay as they are.
void restore_empty_objects(nlohmann::json& json) {
  if (json.is_array()) {
    for (nlohmann::json& item : json) {
      if (item.is_null()) item = nlohmann::json::object();
      restore_empty_objects(item);
    }
  } else if (json.is_object()) {
    for (auto item = json.begin(); item != json.end();) {
      if (item.key() == "extras") {
        ++item;
      } else if (item->is_null()) {
        item = json.erase(item);
      } else {
        restore_empty_objects(*item);
        ++item;
      }
    }
  }
}

// The model's JSON, its buffers' bytes left out (they are written as files or a GLB chunk).
nlohmann::json model_json(tinygltf::Model& model, std::vector<std::vector<unsigned char>>& buffers) {
  for (tinygltf::Buffer& buffer : model.buffers) {
    buffers.push_back(std::move(buffer.data));
    buffer.data.clear();
  }
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(leave_image, nullptr);
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, false, false))
    throw InternalError("tinygltf could not serialise the model");
  nlohmann::json json = nlohmann::json::parse(out.str());
  restore_empty_objects(json);
  for (size_t i = 0; i < buffers.size(); ++i) {
    json["buffers"][i].erase("uri");
    json["buffers"][i]["byteLength"] = buffers[i].size();
  }
  return json;
}

static_assert(std::endian::native == std::endian::little, "GLB words are written in the host's byte order");
void append_u32(std::string& out, uint32_t value) { out.append(reinterpret_cast<const char*>(&value), 4); }

// The GLB container: a header, the JSON chunk padded with spaces, the binary chunk with zeros.
std::string glb_bytes(const nlohmann::json& json, const std::vector<unsigned char>& binary) {
  std::string text = json.dump();
  text.resize((text.size() + 3) / 4 * 4, ' ');
  std::string bin(binary.begin(), binary.end());
  bin.resize((bin.size() + 3) / 4 * 4, '\0');
  const std::uint64_t length = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
  if (length > std::numeric_limits<std::uint32_t>::max())
    throw InputError("the model is " + std::to_string(length) + " bytes, more than a .glb holds (4 GiB); write a .gltf");
  std::string out;
  append_u32(out, 0x46546C67);  // "glTF"
  append_u32(out, 2);
  append_u32(out, static_cast<uint32_t>(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  append_u32(out, static_cast<uint32_t>(text.size()));
  append_u32(out, 0x4E4F534A);  // "JSON"
  out += text;
  if (!bin.empty()) {
    append_u32(out, static_cast<uint32_t>(bin.size()));
    append_u32(out, 0x004E4942);  // "BIN"
    out += bin;
  }
  return out;
}

// The buffer files (full paths) that the glTF now at `path` uses, or none when there is no
// readable glTF there.
std::vector<std::string> buffers_used_by(const std::string& path) {
  std::vector<std::string> used;
  try {
    const std::string text = read_whole_file(path, std::uint64_t{64} << 20);
    for (const auto& [file, bytes] : check_gltf_json(text, path, fs::absolute(path).parent_path()).max_bytes)
      used.push_back(file);
  } catch (const InputError&) {
    // nothing there, or nothing cubist wrote
  }
  return used;
}

}  // namespace

std::vector<std::string> gltf_buffer_names(const std::string& gltf_path) {
  const fs::path target(gltf_path);
  const std::string stem = (target.parent_path() / target.stem()).string();
  return {stem + ".bin", stem + ".1.bin"};
}

void write_gltf(const std::string& path, const MeshFile& source, const Vertices& U) {
  tinygltf::Model model;
  if (source.gltf) {
    GltfData data = *source.gltf;
    put_positions(data, source, U);
    model = std::move(data.model);
    rebase_images(model, source.path, path);
    embed_data_uri_images(model);
  } else {
    model = new_model(source, U);
  }
  std::vector<std::vector<unsigned char>> buffers;
  if (format_from_extension(path) == MeshFormat::glb) {
    merge_buffers(model);
    const nlohmann::json json = model_json(model, buffers);
    write_file_atomically(path, glb_bytes(json, buffers.empty() ? std::vector<unsigned char>{} : buffers[0]));
    return;
  }
  // A .gltf with its one buffer in a file beside it. The pair is one output: the new buffer goes
  // under the name the old .gltf does not use (OUT.bin or OUT.1.bin), the .gltf is put in place
  // last and the old buffer removed after, so that an interruption anywhere leaves the old pair
  // or the new one, each whole.
  merge_buffers(model);
  nlohmann::json json = model_json(model, buffers);
  const std::vector<std::string> names = gltf_buffer_names(path);
  const fs::path folder = fs::absolute(path).parent_path();
  const std::vector<std::string> old = buffers_used_by(path);
  const auto used_before = [&](const std::string& name) {
    return std::find(old.begin(), old.end(), (folder / fs::path(name).filename()).string()) != old.end();
  };
  const std::string& name = used_before(names[0]) ? names[1] : names[0];
  if (!buffers.empty()) {
    json["buffers"][0]["uri"] = fs::path(name).filename().string();
    write_file_atomically(name, std::string(buffers[0].begin(), buffers[0].end()));
  }
  write_file_atomically(path, json.dump(2) + "\n");
  for (const std::string& other : names) {
    std::error_code ignored;
    if (other != name && used_before(other)) fs::remove(other, ignored);
  }
}

}  // namespace cubist
