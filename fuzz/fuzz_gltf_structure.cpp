// The glTF reader fed glTF that is well-formed JSON by construction: the fuzzer's bytes choose
// the accessors, views, buffers, nodes, extensions, URIs and the GLB container's fields from
// values that matter (counts and offsets near the limits of int, size_t and the buffer, negative
// offsets, projective matrices, deep extras, URIs that leave the folder), so that mutations reach
// the checks behind the JSON parse instead of breaking its syntax. Besides the promises of
// fuzz_mesh.cpp (read or InputError, nothing else), a file whose buffer lies outside its folder
// must never be read.
#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cubist/mesh_io.h"
#include "fuzz_common.h"

using namespace cubist;
using nlohmann::json;

namespace {

namespace fs = std::filesystem;

// A folder of this process's: in/ holds the file, outside.bin (the same bytes as a valid buffer)
// lies beside in/, and in/link.bin leads to it.
struct Folder {
  fs::path root, in;
  Folder() {
    root = fs::temp_directory_path() / ("cubist-fuzz-structure-" + std::to_string(getpid()));
    in = root / "in";
    fs::create_directories(in);
  }
};

const Folder& folder() {
  static const Folder f;
  return f;
}

// Numbers that reach edges: of the buffer (set by the caller), of int, of 2^32 and of size_t,
// negatives, or any small one.
double interesting(FuzzedDataProvider& in, std::uint64_t buffer_bytes) {
  static constexpr std::array<double, 14> edges = {
      0, 1, 2, 3, 4, 12, 252, 2147483647.0, 2147483648.0, 4294967296.0, 7.3e16, 1.5e18, 1.8446744073709552e19,
      -8};
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0:
      return edges[in.ConsumeIntegralInRange<size_t>(0, edges.size() - 1)];
    case 1:
      return static_cast<double>(buffer_bytes) + in.ConsumeIntegralInRange(-16, 16);
    case 2:
      return static_cast<double>(in.ConsumeIntegralInRange<std::uint32_t>(0, 4096));
    default:
      return static_cast<double>(buffer_bytes / 12 * in.ConsumeIntegralInRange(0, 2));
  }
}

// As glTF writes numbers: whole ones without a fraction (tinygltf takes only those as sizes).
json number(double value) {
  if (value != std::floor(value)) return value;
  if (value > -9.2e18 && value < 9.2e18) return static_cast<std::int64_t>(value);
  if (value >= 0 && value < 1.8e19) return static_cast<std::uint64_t>(value);
  return value;
}

// Extras nested `depth` deep, as text (a JSON library would recurse as deep to write them).
std::string nested(FuzzedDataProvider& in, int depth) {
  std::string open, close;
  for (int d = 0; d < depth; ++d) {
    const bool object = in.ConsumeBool();
    open += object ? "{\"k\":[" : "[";
    close += object ? "]}" : "]";
  }
  return open + std::string(close.rbegin(), close.rend());
}

// The buffer: a tetrahedron's float positions and its 16-bit indices, then bytes of the fuzzer's.
std::vector<unsigned char> buffer_bytes(FuzzedDataProvider& in) {
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::vector<unsigned char> bytes(sizeof positions + sizeof indices);
  std::memcpy(bytes.data(), positions, sizeof positions);
  std::memcpy(bytes.data() + sizeof positions, indices, sizeof indices);
  const std::vector<unsigned char> extra = in.ConsumeBytes<unsigned char>(in.ConsumeIntegralInRange(0, 64));
  bytes.insert(bytes.end(), extra.begin(), extra.end());
  bytes.resize((bytes.size() + 3) / 4 * 4);
  return bytes;
}

std::string data_uri(const std::vector<unsigned char>& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out = "data:application/octet-stream;base64,";
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = bytes[i] << 16 | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += digits[n >> 18 & 63];
    out += digits[n >> 12 & 63];
    out += i + 1 < bytes.size() ? digits[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? digits[n & 63] : '=';
  }
  return out;
}

struct Built {
  std::string file;            // the bytes of the .gltf or .glb
  bool glb = false;
  bool reads_outside = false;  // a buffer's file lies outside the folder
  const char* must_refuse = nullptr;  // why no reader may accept the file, when it is so by construction
};

Built build(FuzzedDataProvider& in) {
  Built out;
  out.glb = in.ConsumeBool();
  const std::vector<unsigned char> bin = buffer_bytes(in);
  json gltf = {{"asset", {{"version", "2.0"}}}};
  // Buffers: the GLB's own, inline data, a file beside, or files the URI leads out to.
  const int buffers = in.ConsumeIntegralInRange(1, 2);
  for (int b = 0; b < buffers; ++b) {
    json buffer = {{"byteLength", in.ConsumeBool() ? number(interesting(in, bin.size())) : number(static_cast<double>(bin.size()))}};
    static constexpr std::array<const char*, 9> uris = {
        "", "data", "beside.bin", "./beside.bin", "../outside.bin", "%2e%2e/outside.bin", "link.bin",
        "file:///etc/passwd", "/etc/passwd"};
    const std::string uri = uris[in.ConsumeIntegralInRange<size_t>(0, uris.size() - 1)];
    if (uri == "data") {
      buffer["uri"] = data_uri(bin);
    } else if (!uri.empty()) {
      buffer["uri"] = uri;
      out.reads_outside = out.reads_outside || uri.find("outside") != std::string::npos || uri == "link.bin" ||
                          uri.find("etc") != std::string::npos;
    } else if (!out.glb || b > 0) {
      buffer["uri"] = "beside.bin";
    }
    gltf["buffers"].push_back(buffer);
  }
  const int views = 2 + in.ConsumeIntegralInRange(0, 2);
  for (int v = 0; v < views; ++v) {
    json view = {{"buffer", in.ConsumeBool() ? in.ConsumeIntegralInRange(-1, buffers) : 0},
                 {"byteOffset", in.ConsumeBool() ? number(interesting(in, bin.size())) : number(v == 1 ? 48 : 0)},
                 {"byteLength", in.ConsumeBool() ? number(interesting(in, bin.size())) : number(v == 1 ? 24 : 48)}};
    if (in.ConsumeBool()) view["byteStride"] = number(interesting(in, bin.size()));
    gltf["bufferViews"].push_back(view);
  }
  static constexpr std::array<int, 6> component_types = {5126, 5123, 5125, 5121, 5120, 1};
  static constexpr std::array<const char*, 5> types = {"VEC3", "SCALAR", "VEC2", "VEC4", "MAT4"};
  const int accessors = 2 + in.ConsumeIntegralInRange(0, 3);
  for (int a = 0; a < accessors; ++a) {
    json accessor = {
        {"bufferView", in.ConsumeBool() ? in.ConsumeIntegralInRange(-1, views) : (a == 1 ? 1 : 0)},
        {"componentType", a == 0   ? 5126
                          : a == 1 ? 5123
                                   : component_types[in.ConsumeIntegralInRange<size_t>(0, component_types.size() - 1)]},
        {"type", a == 0 ? "VEC3" : a == 1 ? "SCALAR" : types[in.ConsumeIntegralInRange<size_t>(0, types.size() - 1)]},
        {"count", in.ConsumeBool() ? number(interesting(in, bin.size())) : number(a == 1 ? 12 : 4)}};
    if (in.ConsumeBool()) accessor["byteOffset"] = number(interesting(in, bin.size()));
    if (in.ConsumeIntegralInRange(0, 7) == 7) accessor["sparse"] = {{"count", 1}};
    gltf["accessors"].push_back(accessor);
  }
  json primitive = {{"attributes", {{"POSITION", in.ConsumeBool() ? in.ConsumeIntegralInRange(-1, accessors) : 0}}}};
  if (!in.ConsumeBool()) primitive["indices"] = in.ConsumeBool() ? in.ConsumeIntegralInRange(0, accessors) : 1;
  if (in.ConsumeBool()) primitive["attributes"]["NORMAL"] = in.ConsumeIntegralInRange(0, accessors);
  if (in.ConsumeBool()) primitive["attributes"]["TEXCOORD_0"] = in.ConsumeIntegralInRange(0, accessors);
  if (in.ConsumeBool()) primitive["attributes"]["COLOR_0"] = in.ConsumeIntegralInRange(0, accessors);
  if (in.ConsumeIntegralInRange(0, 7) == 7) primitive["mode"] = in.ConsumeIntegralInRange(0, 7);
  gltf["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
  json node = {{"mesh", 0}};
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 1: {
      std::vector<double> m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      const size_t k = in.ConsumeIntegralInRange<size_t>(0, 15);
      m[k] = interesting(in, 4);  // a projective row, say
      if ((k % 4 == 3 && m[k] != (k == 15 ? 1.0 : 0.0))) out.must_refuse = "a projective node matrix is refused";
      node["matrix"] = m;
      break;
    }
    case 2:
      node["scale"] = {interesting(in, 4), 1.0, in.ConsumeBool() ? 0.0254 : 1.0};
      node["rotation"] = {0.0, 0.0, in.ConsumeBool() ? 0.0 : 1.0, in.ConsumeBool() ? 0.0 : 1.0};
      break;
    case 3:
      node["children"] = {in.ConsumeIntegralInRange(0, 2)};
      break;
    default:
      break;
  }
  gltf["nodes"] = json::array({node});
  gltf["scenes"] = json::array({{{"nodes", {0}}}});
  gltf["scene"] = 0;
  static constexpr std::array<const char*, 5> extensions = {
      "KHR_draco_mesh_compression", "EXT_mesh_gpu_instancing", "KHR_mesh_quantization",
      "KHR_materials_unlit", "EXT_meshopt_compression"};
  if (in.ConsumeIntegralInRange(0, 5) == 5) {
    const std::string required = extensions[in.ConsumeIntegralInRange<size_t>(0, extensions.size() - 1)];
    gltf["extensionsRequired"] = {required};
    if (required != "KHR_materials_unlit") out.must_refuse = "a file requiring an extension cubist lacks is refused";
  }
  std::string deep_extras;
  if (in.ConsumeIntegralInRange(0, 5) == 5) {
    const int depth = in.ConsumeBool() ? in.ConsumeIntegralInRange(1, 100) : in.ConsumeIntegralInRange(1, 200000);
    deep_extras = nested(in, depth);
    gltf["extras"] = "@deep@";
  }
  if (in.ConsumeIntegralInRange(0, 5) == 5)
    gltf["images"] = json::array({{{"uri", in.ConsumeBool() ? "../t.png" : "file:///etc/passwd"}}});

  std::ofstream(folder().in / "beside.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  std::ofstream(folder().root / "outside.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  std::error_code ignored;
  fs::remove(folder().in / "link.bin", ignored);
  fs::create_symlink("../outside.bin", folder().in / "link.bin", ignored);

  for (const char* array : {"accessors", "bufferViews", "buffers"})
    for (const json& item : gltf[array])
      for (const char* key : {"byteOffset", "byteLength", "byteStride", "count"})
        if (item.contains(key) && item[key].is_number() && item[key].get<double>() < 0)
          out.must_refuse = "a negative offset, length, stride or count is refused";
  std::string text = gltf.dump();
  if (const size_t at = text.find("\"@deep@\""); at != std::string::npos) text.replace(at, 8, deep_extras);
  if (!out.glb) {
    out.file = text;
    return out;
  }
  text.resize((text.size() + 3) / 4 * 4, ' ');
  const bool with_bin = buffers > 0 && !gltf["buffers"][0].contains("uri");
  const auto u32 = [](std::string& s, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>(v >> (8 * k) & 0xff));
  };
  std::uint32_t length = static_cast<std::uint32_t>(12 + 8 + text.size() + (with_bin ? 8 + bin.size() : 0));
  std::uint32_t version = 2, bin_length = static_cast<std::uint32_t>(bin.size());
  switch (in.ConsumeIntegralInRange(0, 7)) {  // the container's own fields off by a little
    case 1: version = in.ConsumeBool() ? 1 : 99; break;
    case 2: length += 8; break;
    case 3: bin_length += 8; break;
    case 4: bin_length -= 2; break;
    default: break;
  }
  if (version != 2) out.must_refuse = "a GLB of another version than 2 is refused";
  if (length != 12 + 8 + text.size() + (with_bin ? 8 + bin.size() : 0) || (with_bin && bin_length != bin.size()))
    out.must_refuse = "a GLB whose lengths do not match its bytes is refused";
  out.file = "glTF";
  u32(out.file, version);
  u32(out.file, length);
  u32(out.file, static_cast<std::uint32_t>(text.size()));
  u32(out.file, 0x4E4F534A);
  out.file += text;
  if (with_bin) {
    u32(out.file, bin_length);
    u32(out.file, 0x004E4942);
    out.file.append(bin.begin(), bin.end());
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const Built built = build(in);
  const fs::path path = folder().in / (built.glb ? "model.glb" : "model.gltf");
  std::ofstream(path, std::ios::binary | std::ios::trunc) << built.file;
  fuzz::expect_read_or_input_error([&] {
    const MeshFile mesh = read_mesh(path.string());
    fuzz::require(mesh.V.allFinite() && mesh.F.rows() > 0, "a mesh of finite positions and faces");
    fuzz::require(mesh.F.minCoeff() >= 0 && mesh.F.maxCoeff() < mesh.V.rows(), "triangles index vertices");
    fuzz::require(!built.reads_outside, "a buffer outside the file's folder is never read");
    if (built.must_refuse) fuzz::broken_promise(built.must_refuse);
  });
  return 0;
}
