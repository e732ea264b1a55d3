#include "material_files.h"

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "io/atomic_file.h"
#include "io/confined_path.h"
#include "io/obj_io.h"
#include "io/text_reader.h"

namespace cubist::cli {

namespace {

namespace fs = std::filesystem;

// Real libraries are kilobytes; a larger "library" is not one to copy.
constexpr std::uint64_t kMaxMaterialLibraryBytes = std::uint64_t{16} << 20;

// The statements of an .mtl whose last word is a file (texture maps and their kin).
bool names_a_file(std::string_view keyword) {
  return keyword.rfind("map_", 0) == 0 || keyword == "bump" || keyword == "disp" || keyword == "decal" ||
         keyword == "refl" || keyword == "norm";
}

// The library's text with each relative texture path that exists beside `from` rewritten to be
// relative to `to_folder`.
std::string rebased_library(const fs::path& from, const fs::path& to_folder) {
  std::string out;
  for (const std::string& line : split_lines(read_whole_file(from.string(), kMaxMaterialLibraryBytes))) {
    const auto tokens = tokens_of(line);
    if (tokens.size() >= 2 && names_a_file(tokens[0])) {
      const fs::path texture(std::string(tokens.back()));
      std::error_code ec;
      if (texture.is_relative() && fs::exists(from.parent_path() / texture, ec)) {
        const fs::path moved =
            fs::relative(fs::absolute(from.parent_path() / texture), fs::absolute(to_folder), ec);
        if (!ec && !moved.empty()) {
          out += line.substr(0, static_cast<size_t>(tokens.back().data() - line.data())) +
                 moved.generic_string() + '\n';
          continue;
        }
      }
    }
    out += line + '\n';
  }
  return out;
}

}  // namespace

std::vector<std::string> carry_material_libraries(const MeshFile& source, const std::string& output) {
  std::vector<std::string> messages;
  if (!source.obj || format_from_extension(output) != MeshFormat::obj) return messages;
  const fs::path from_folder = fs::path(source.path).parent_path(),
                 to_folder = fs::path(output).parent_path();
  std::error_code ec;
  if (fs::equivalent(from_folder.empty() ? "." : from_folder, to_folder.empty() ? "." : to_folder, ec))
    return messages;
  for (const std::string& name : obj_material_libraries(*source.obj)) {
    const fs::path from = from_folder / name, to = to_folder / name;
    // Only a library inside the input's folder is read, and only into the output's folder or
    // a folder already in it: a name is never a way to read or create files elsewhere.
    if (const std::string why = outside_folder_reason(name); !why.empty()) {
      if (fs::path(name).is_absolute()) continue;  // still found where it is
      messages.push_back("not copied: material library '" + name + "' " + why);
    } else if (!fs::is_regular_file(from, ec)) {
      messages.push_back(output + " names material library " + name + ", which " + source.path +
                         "'s folder does not have");
    } else if (!resolves_inside(from, from_folder)) {
      messages.push_back("not copied: material library " + from.string() +
                         " leads out of its folder (through a symbolic link)");
    } else if (fs::exists(to, ec) || fs::is_symlink(to, ec)) {
      messages.push_back(output + " uses the " + name + " already in its folder");
    } else if (!fs::is_directory(to.parent_path().empty() ? "." : to.parent_path(), ec)) {
      messages.push_back("not copied: material library " + name + " (" + to.parent_path().string() +
                         " does not exist, and cubist creates no folders)");
    } else {
      try {
        write_file_atomically(to.string(), rebased_library(from, to.parent_path()));
        messages.push_back("copied " + from.string() + " to " + to.string() + " (texture paths rebased)");
      } catch (const std::exception& e) {
        messages.push_back("could not copy " + from.string() + ": " + e.what());
      }
    }
  }
  return messages;
}

}  // namespace cubist::cli
