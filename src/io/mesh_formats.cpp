#include "io/mesh_formats.h"

#include <algorithm>
#include <filesystem>

#include "cubist/error.h"
#include "cubist/options.h"

namespace cubist {

// Each defined in its format's own file.
extern const MeshFormatCodec obj_format, off_format, ply_format, stl_format, gltf_format, glb_format;

namespace {

const MeshFormatCodec generated_format{
    .info = {MeshFormat::generated, "generated", {}, "a mesh made by a generator or a caller",
     MeshFormat::generated, false, false, true}};

// In MeshFormat's order, so that a format's codec is its value's entry.
const MeshFormatCodec* const registry[] = {&obj_format,  &off_format, &ply_format,      &stl_format,
                                           &gltf_format, &glb_format, &generated_format};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

const MeshFormatCodec& codec_of(MeshFormat format) {
  const auto index = static_cast<std::size_t>(format);
  if (index >= std::size(registry) || registry[index]->info.format != format)
    throw InternalError("mesh format registry out of MeshFormat's order");
  return *registry[index];
}

const MeshFormatCodec& codec_for_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  for (const MeshFormatCodec* codec : registry)
    for (const std::string& known : codec->info.extensions)
      if (ext == known) return *codec;
  std::string message = path;
  message.append(": unknown mesh format '").append(ext).append("' (cubist reads and writes ");
  message.append(file_format_list()).append(")");
  throw InputError(message);
}

const MeshFormatInfo& format_info(MeshFormat format) { return codec_of(format).info; }

std::vector<MeshFormat> file_formats() {
  std::vector<MeshFormat> formats;
  for (const MeshFormatCodec* codec : registry)
    if (!codec->info.extensions.empty()) formats.push_back(codec->info.format);
  return formats;
}

std::string file_format_list() {
  std::vector<std::string> extensions;
  for (const MeshFormat format : file_formats())
    for (const std::string& ext : format_info(format).extensions) extensions.push_back(ext);
  return or_list(extensions);
}

MeshFormat format_from_extension(const std::string& path) { return codec_for_path(path).info.format; }

}  // namespace cubist
