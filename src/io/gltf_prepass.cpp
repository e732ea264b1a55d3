#include "io/gltf_prepass.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/confined_path.h"
#include "cubist/error.h"

namespace cubist {

namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

std::uint32_t little_endian_u32(std::string_view bytes, size_t at) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at);
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

constexpr std::uint32_t kJsonChunk = 0x4E4F534A, kBinChunk = 0x004E4942;

}  // namespace

GlbContainer check_glb_container(std::string_view bytes, const std::string& path) {
  if (bytes.size() < 12 || bytes.substr(0, 4) != "glTF") refuse(path, "not a binary glTF (no 'glTF' magic)");
  const std::uint32_t version = little_endian_u32(bytes, 4), length = little_endian_u32(bytes, 8);
  if (version != 2)
    refuse(path, "binary glTF version " + std::to_string(version) + " (cubist reads version 2)");
  if (length > bytes.size())
    refuse(path, "the GLB header says " + std::to_string(length) + " bytes, the file has " +
                     std::to_string(bytes.size()));
  if (length % 4 != 0) refuse(path, "the GLB length " + std::to_string(length) + " is not a multiple of 4");
  GlbContainer container;
  container.length = length;
  bool seen_bin = false;
  int chunk = 0;
  for (std::uint64_t at = 12; at < length; ++chunk) {
    if (length - at < 8) refuse(path, "GLB chunk " + std::to_string(chunk) + " has no room for its header");
    const std::uint32_t chunk_length = little_endian_u32(bytes, at), type = little_endian_u32(bytes, at + 4);
    const std::uint64_t data = at + 8;
    if (chunk_length > length - data)
      refuse(path, "GLB chunk " + std::to_string(chunk) + " claims " + std::to_string(chunk_length) +
                       " bytes, " + std::to_string(length - data) + " remain in the file");
    if (chunk_length % 4 != 0)
      refuse(path, "GLB chunk " + std::to_string(chunk) + " is " + std::to_string(chunk_length) +
                       " bytes, not a multiple of 4 (chunks keep 4-byte alignment)");
    if (chunk == 0) {
      if (type != kJsonChunk) refuse(path, "the first GLB chunk is not JSON");
      if (chunk_length == 0) refuse(path, "the GLB's JSON chunk is empty");
      container.json = bytes.substr(data, chunk_length);
    } else if (type == kJsonChunk) {
      refuse(path, "a second JSON chunk in the GLB");
    } else if (type == kBinChunk) {
      if (seen_bin || chunk != 1) refuse(path, "a BIN chunk that is not the GLB's second chunk");
      seen_bin = true;
    }  // any other chunk type is skipped, as the spec says
    at = data + chunk_length;
  }
  if (chunk == 0) refuse(path, "the GLB has no JSON chunk");
  return container;
}

namespace {

// tinygltf's own percent-decoding of a URI before it opens the file (dlib's urldecode: '+' is a
// space, "%XY" needs two characters after the '%', a non-hex digit counts as 0), so that the
// paths checked here are the ones it will ask for.
std::string decoded_as_tinygltf_does(std::string_view uri) {
  const auto hex = [](unsigned char c) -> unsigned char {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      out += static_cast<char>(hex(static_cast<unsigned char>(uri[i + 1])) << 4 |
                               hex(static_cast<unsigned char>(uri[i + 2])));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// Why a buffer or image URI that is not data may not be read.
std::string uri_refusal(std::string_view uri) {
  const std::string why = outside_folder_reason(decoded_as_tinygltf_does(uri));
  if (why == kClimbsOutOfFolder) return "leaves the glTF's folder";
  return why;
}

bool is_data_uri(std::string_view uri) { return uri.rfind("data:", 0) == 0; }

// Extensions a file may require that change nothing cubist reads or writes of the geometry:
// cubist keeps them as they are.
constexpr std::array kPassThroughExtensions = {
    "KHR_materials_clearcoat", "KHR_materials_emissive_strength", "KHR_materials_ior",
    "KHR_materials_iridescence", "KHR_materials_sheen", "KHR_materials_specular",
    "KHR_materials_transmission", "KHR_materials_unlit", "KHR_materials_variants",
    "KHR_materials_volume", "KHR_materials_pbrSpecularGlossiness", "KHR_materials_anisotropy",
    "KHR_lights_punctual", "KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif"};
constexpr std::array kCompressionExtensions = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                               "KHR_mesh_quantization"};

// A streaming parse (nlohmann's SAX interface: no document is built) that keeps the nesting
// depth, counts the values that tinygltf would copy into its generic Value trees (extras and
// extensions, some hundred bytes each), and gathers the few facts checked above.
class Prepass {
public:
  explicit Prepass(size_t json_bytes) : extras_budget_(65536 + json_bytes / 64) {}

  bool null() { return scalar(); }
  bool boolean(bool) { return scalar(); }
  bool number_integer(std::int64_t value) {
    if (value < 0 && is_size_field())
      return stop("'" + frames_.back().key + "' of " + where() + " is negative (" + std::to_string(value) + ")");
    return number(static_cast<double>(value));
  }
  bool number_unsigned(std::uint64_t value) { return number(static_cast<double>(value)); }
  bool number_float(double value, const std::string&) {
    if (value < 0 && is_size_field())
      return stop("'" + frames_.back().key + "' of " + where() + " is negative");
    return number(value);
  }
  bool string(std::string& value) {
    if (in_item_of("buffers") && frames_.back().key == "uri") buffer(item_index()).uri = value;
    if (in_item_of("images") && frames_.back().key == "uri") image_uris_.push_back(value);
    if (frames_.size() == 2 && frames_[0].key == "extensionsRequired" && frames_[1].array)
      required_.push_back(value);
    return scalar();
  }
  bool binary(nlohmann::json::binary_t&) { return scalar(); }
  bool start_object(std::size_t) { return open(false); }
  bool key(std::string& name) {
    frames_.back().key = name;
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(true); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& error) {
    if (why_.empty()) {
      const std::string what = error.what();
      why_ = "not valid JSON at byte " + std::to_string(position) + " (" + what.substr(what.find(']') + 2) + ")";
    }
    return false;
  }

  const std::string& why() const { return why_; }

  struct Buffer {
    std::optional<std::string> uri;
    std::uint64_t byte_length = 0;
  };
  std::vector<Buffer> buffers;
  const std::vector<std::string>& image_uris() const { return image_uris_; }
  const std::vector<std::string>& required() const { return required_; }

private:
  struct Frame {
    bool array = false;
    bool counted = false;  // inside extras or extensions
    std::string key;       // the key being read, in an object
    size_t index = 0;      // the element being read, in an array
  };

  bool stop(const std::string& why) {
    if (why_.empty()) why_ = why;
    return false;
  }
  bool counted_here() const {
    if (frames_.empty()) return false;
    const Frame& top = frames_.back();
    return top.counted || (!top.array && (top.key == "extras" || top.key == "extensions"));
  }
  bool value() {
    if (counted_here() && ++extras_values_ > extras_budget_)
      return stop("its extras and extensions hold more than " + std::to_string(extras_budget_) +
                  " JSON values (cubist's bound for a file of this size)");
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  bool scalar() { return value(); }
  bool number(double value) {
    if (in_item_of("buffers") && frames_.back().key == "byteLength")
      buffer(item_index()).byte_length = value > 0 ? static_cast<std::uint64_t>(std::min(value, 1.8e19)) : 0;
    return scalar();
  }
  bool open(bool array) {
    if (frames_.size() >= static_cast<size_t>(kMaxGltfJsonDepth))
      return stop("its JSON nests deeper than " + std::to_string(kMaxGltfJsonDepth) + " levels");
    const bool counted = counted_here();
    if (!value()) return false;
    frames_.push_back({array, counted, {}, 0});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }
  // Inside the object that is an element of the top-level array `name` (buffers[3], say).
  bool in_item_of(const char* name) const {
    return frames_.size() == 3 && frames_[0].key == name && frames_[1].array && !frames_[2].array;
  }
  size_t item_index() const { return frames_[1].index - 1; }
  Buffer& buffer(size_t index) {
    if (buffers.size() <= index) buffers.resize(index + 1);
    return buffers[index];
  }
  // An offset, length, stride or count of the glTF schema (not a key of the same name in extras).
  bool is_size_field() const {
    if (frames_.empty() || frames_.back().array) return false;
    const std::string& key = frames_.back().key;
    if (key != "byteOffset" && key != "byteLength" && key != "byteStride" && key != "count") return false;
    if (frames_.size() < 3 || !frames_[1].array) return false;
    const std::string& top = frames_[0].key;
    return top == "accessors" || top == "bufferViews" || top == "buffers";
  }
  std::string where() const {
    return frames_.size() >= 2 ? frames_[0].key + "[" + std::to_string(frames_[1].index - 1) + "]" : "the file";
  }

  size_t extras_budget_;
  size_t extras_values_ = 0;
  std::vector<Frame> frames_;
  std::string why_;
  std::vector<std::string> image_uris_, required_;
};

}  // namespace

GltfBufferFiles check_gltf_json(std::string_view json, const std::string& path,
                                const std::filesystem::path& folder) {
  Prepass prepass(json.size());
  const bool parsed = nlohmann::json::sax_parse(json.begin(), json.end(), &prepass);
  if (!parsed) refuse(path, prepass.why().empty() ? "not valid JSON" : prepass.why());
  for (const std::string& extension : prepass.required()) {
    if (std::find(kCompressionExtensions.begin(), kCompressionExtensions.end(), extension) !=
        kCompressionExtensions.end())
      refuse(path, "needs " + extension + ", which cubist does not read (decompress the file first)");
    if (std::find(kPassThroughExtensions.begin(), kPassThroughExtensions.end(), extension) ==
        kPassThroughExtensions.end())
      refuse(path, "requires the extension " + extension + ", which cubist does not implement");
  }
  GltfBufferFiles files;
  files.folder = folder;
  for (size_t b = 0; b < prepass.buffers.size(); ++b) {
    // The schema's minimum, which tinygltf assumes (an empty GLB buffer had it index byte 0).
    if (prepass.buffers[b].byte_length == 0)
      refuse(path, "buffer " + std::to_string(b) + " has no byteLength of 1 or more");
    const auto& uri = prepass.buffers[b].uri;
    if (!uri || is_data_uri(*uri)) continue;
    if (const std::string why = uri_refusal(*uri); !why.empty())
      refuse(path, "buffer " + std::to_string(b) + "'s URI '" + *uri + "' " + why);
    // As tinygltf joins them (its JoinPath), so that the lookup matches what it asks for.
    std::string asked = folder.string();
    if (asked.empty() || asked.back() != '/') asked += '/';
    asked += decoded_as_tinygltf_does(*uri);
    std::uint64_t& most = files.max_bytes[asked];
    most = std::max(most, prepass.buffers[b].byte_length);
  }
  // Images are never opened (they are written back by reference, rebased when the output is
  // elsewhere, which is how a texture in a folder beside the glTF's comes to be named with `..`),
  // so only what no relative reference can be is refused.
  for (size_t i = 0; i < prepass.image_uris().size(); ++i) {
    const std::string& uri = prepass.image_uris()[i];
    if (is_data_uri(uri)) continue;
    if (const std::string why = outside_folder_reason(decoded_as_tinygltf_does(uri));
        !why.empty() && why != kClimbsOutOfFolder)
      refuse(path, "an image's URI '" + uri + "' " + why);
  }
  return files;
}

}  // namespace cubist
