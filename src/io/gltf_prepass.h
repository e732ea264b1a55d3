// What cubist checks of a glTF's bytes before tinygltf parses them: tinygltf trusts the GLB
// container's lengths, parses JSON of any depth recursively, silently reads a negative byte offset
// as 0, and opens whatever file a URI names. Internal to the library (gltf_read.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace cubist {

// Deeper JSON is refused: real glTF nests about 8 levels; tinygltf's recursion overflows the
// stack at some tens of thousands.
inline constexpr int kMaxGltfJsonDepth = 64;

// The JSON chunk of a .glb, and how many of the file's bytes the container says it has.
struct GlbContainer {
  std::string_view json;
  std::uint32_t length = 0;
};

// The GLB container (glTF 2.0 spec, "Binary glTF Layout") checked in full: magic, version 2,
// a length within the file, chunks whose lengths stay inside it and keep 4-byte alignment, the
// JSON chunk first and at most one BIN chunk, second. Throws InputError naming `path`.
GlbContainer check_glb_container(std::string_view bytes, const std::string& path);

// The external buffer files a glTF may read: the full path tinygltf will ask for (the folder
// joined with the percent-decoded URI, as tinygltf joins them) and the most bytes it may have
// (the largest byteLength of the buffers naming it).
struct GltfBufferFiles {
  std::filesystem::path folder;                    // the glTF's own folder, absolute
  std::map<std::string, std::uint64_t> max_bytes;  // by the path tinygltf asks for
};

// The JSON text checked without building it (a streaming parse): nesting at most
// kMaxGltfJsonDepth, a number of values bounded by the text's size (so that the parsed model's
// memory is a bounded multiple of the file's), no negative offset, length, stride or count;
// every required extension one that cubist can pass through (compressed geometry refused with
// the extension's name); every buffer URI either data or a relative path that stays inside
// `folder` (absolute paths, schemes such as file://, and `..` that leaves it refused), every
// image URI data or relative (images are never opened; a rebased one may lead out of `folder`).
// Throws InputError naming `path`.
GltfBufferFiles check_gltf_json(std::string_view json, const std::string& path,
                                const std::filesystem::path& folder);

}  // namespace cubist
